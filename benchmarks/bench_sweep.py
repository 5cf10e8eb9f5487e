"""Time sweeps of the real simulator: the ``phase-diagram model`` command, a 100-case sweep at
200 cells, and one 48-case sweep on each executor.

    python benchmarks/bench_sweep.py [--parts command,hundred,executors] [--repeat 1]
                                     [--cells 40] [--workers 1 2] [--scheduler local]

Parts (issue 9, section 3):

``command``    ``photoporo phase-diagram model --out TMP --quiet`` with its defaults (24 cases:
               3 oils x 8 rates over 5-220 mL/min, 60 cells) as a separate process: wall time
               and the CPU time of the process and its workers. Target: 2.5 s wall on 2 cores.
``hundred``    :func:`photoporo.sweep` of 100 cases at 200 cells (2 oils x 50 rates, the
               Fig. 9b cases), default workers (the sweep picks serial or a pool). Target: 15 s.
``executors``  the 48-case Fig. 9b sweep (3 oils x 16 rates, ``--cells``) on each of
               ``--workers`` and, with ``--scheduler``, a Dask cluster; checks the tables are
               identical.

Each sweep runs into a fresh temporary folder (no resumed cases). Every row gives the wall time,
the CPU time (this process and its children: ``resource.getrusage``), the summed steps and the
1-minute load average after it: on a shared machine the wall time measures the load as much as
the code, so compare CPU times, and read a speed-up together with the load.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import pandas as pd

from photoporo.parameters import Numerics, Parameters
from photoporo.sweeps import sweep

try:
    from photoporo import phase as pdg
except ImportError:  # the layout before photoporo/phase/
    from photoporo import phase_diagram as pdg


def _cpu() -> float:
    """CPU time [s] of this process and of its finished children (user + system)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _timed_sweep(label: str, cases, numerics: Numerics, **kw) -> tuple[dict, pd.DataFrame]:
    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c0, t0 = _cpu(), time.perf_counter()
        df = sweep(Parameters.paper(), cases, numerics=numerics, out_dir=tmp, quiet=True, **kw)
        wall, cpu = time.perf_counter() - t0, _cpu() - c0
    row = {"run": label, "cases": len(df), "ok": int((df["status"] == "ok").sum()),
           "steps": int(df["steps"].sum()), "wall_s": wall, "cpu_s": cpu,
           "sum_case_wall_s": float(df["wall_time_s"].sum()),
           "load_1min": os.getloadavg()[0],
           "executor": df.attrs.get("executor", "?")}
    return row, df


def part_command(repeat: int) -> list[dict]:
    rows = []
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(Path(__file__).resolve().parents[1] / "src"), os.environ.get("PYTHONPATH", "")])}
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            c0, t0 = _cpu(), time.perf_counter()
            subprocess.run([sys.executable, "-m", "photoporo.cli", "phase-diagram", "model",
                            "--out", str(Path(tmp) / "o"), "--quiet"], check=True, env=env,
                           stdout=subprocess.DEVNULL)
            wall, cpu = time.perf_counter() - t0, _cpu() - c0
            steps = int(pd.read_csv(Path(tmp) / "o" / "sweep" / "results.csv")["steps"].sum())
        rows.append({"run": "phase-diagram model (defaults)", "cases": 24, "ok": 24,
                     "steps": steps, "wall_s": wall, "cpu_s": cpu, "sum_case_wall_s": None,
                     "load_1min": os.getloadavg()[0], "executor": "default workers"})
    return rows


def part_hundred() -> list[dict]:
    cases = pdg.model_cases(q_points=50, eta_o_Pa_s=(29.13, 291.3))
    assert len(cases) == 100
    return [_timed_sweep("100 cases, 200 cells", cases, Numerics(cells=200))[0]]


def part_executors(cells: int, workers: list[int], scheduler: str | None) -> list[dict]:
    cases = pdg.model_cases(q_points=16)
    configs = [(f"48 cases, {cells} cells, workers={w}", {"workers": w}) for w in workers]
    if scheduler:
        configs.append((f"48 cases, {cells} cells, dask {scheduler} x2",
                        {"scheduler": scheduler, "workers": 2}))
    rows, tables = [], []
    for label, kw in configs:
        row, df = _timed_sweep(label, cases, Numerics(cells=cells), **kw)
        rows.append(row)
        tables.append(df.drop(columns=["wall_time_s", "from_cache"]))
    same = all(t.equals(tables[0]) for t in tables[1:])
    print(f"identical tables across executors: {same}")
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", default="command,hundred,executors")
    ap.add_argument("--repeat", type=int, default=1, help="runs of the command part")
    ap.add_argument("--cells", type=int, default=40, help="cells of the executors part")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--scheduler", default=None, help="also time a Dask cluster ('local')")
    args = ap.parse_args()
    parts = args.parts.split(",")
    rows = []
    if "command" in parts:
        rows += part_command(args.repeat)
    if "hundred" in parts:
        rows += part_hundred()
    if "executors" in parts:
        rows += part_executors(args.cells, args.workers, args.scheduler)
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    print(f"CPUs available: {cpus}; load average now: {os.getloadavg()[0]:.2f}")
    out = pd.DataFrame(rows)
    print(out.to_string(index=False, float_format=lambda v: f"{v:.2f}"))


if __name__ == "__main__":
    main()
