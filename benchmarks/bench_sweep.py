"""Time a 48-case sweep of the real simulator on 1 and 2 local worker processes.

    python benchmarks/bench_sweep.py [--cells 40] [--workers 1 2] [--scheduler local]

The cases are the Fig. 9b sweep (:func:`photoporo.phase.model_cases`): the three
oils x 16 log-spaced rates from 5 to 220 mL/min, each run to t_end = 2.5 (100 mL/min / Q) s.
Each configuration runs into a fresh temporary folder (no resumed cases). Prints wall time,
speed-up over the first configuration, the summed per-case simulation time, the 1-minute load
average after each configuration (other jobs on the machine distort a speed-up), and checks the
tables are identical.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
import warnings

import pandas as pd

from photoporo import phase as pdg
from photoporo.parameters import Numerics, Parameters
from photoporo.sweeps import sweep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=40)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--scheduler", default=None, help="also time a Dask cluster ('local')")
    args = ap.parse_args()
    cases = pdg.model_cases(q_points=16)
    assert len(cases) == 48
    numerics = Numerics(cells=args.cells)
    configs = [(f"processes x{w}" if w > 1 else "serial", {"workers": w}) for w in args.workers]
    if args.scheduler:
        configs.append((f"dask {args.scheduler} x2", {"scheduler": args.scheduler,
                                                      "workers": 2}))
    rows, tables = [], []
    for label, kw in configs:
        with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            df = sweep(Parameters.paper(), cases, numerics=numerics, out_dir=tmp, quiet=True,
                       **kw)
            wall = time.perf_counter() - t0
        tables.append(df.drop(columns=["wall_time_s", "from_cache"]))
        rows.append({"configuration": label, "cases": len(df),
                     "load_avg_1min": os.getloadavg()[0],
                     "ok": int((df["status"] == "ok").sum()), "wall_time_s": wall,
                     "sum_case_time_s": float(df["wall_time_s"].sum())})
    out = pd.DataFrame(rows)
    out["speed_up"] = out["wall_time_s"].iloc[0] / out["wall_time_s"]
    print(f"48-case sweep, cells = {args.cells}, CPUs available = "
          f"{len(os.sched_getaffinity(0))}")
    print(out.to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    same = all(t.equals(tables[0]) for t in tables[1:])
    print(f"identical tables across configurations: {same}")
    for (label, _), t in zip(configs[1:], tables[1:], strict=True):
        differ = [c for c in t.columns if not t[c].equals(tables[0][c])]
        if differ:
            print(f"  {label} differs from {configs[0][0]} in: {', '.join(differ)} (was the "
                  "simulator's source edited during the benchmark?)")


if __name__ == "__main__":
    main()
