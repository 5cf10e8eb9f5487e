"""Benchmark: the finite-strain option against the linear model's engines, CPU time.

The paper case to t = 6 s (Kozeny-Carman k: with constant k the finite-strain run stops at
the compaction limit near 2.3 s, docs/finite_strain.md) and the slow low-viscosity case
(eta_o = 29.13 Pa s, Q = 20 mL/min) to 20 s, at each grid. CPU time (time.process_time), so the
numbers mean something on a loaded machine. dS_max = 0.05 throughout; the ratio column is
against the linear model's numpy engine (the finite-strain step is numpy). Run:
    python benchmarks/bench_finite_strain.py [--cells 100 200 400]
"""

from __future__ import annotations

import argparse
import time
import warnings

from photoporo import ModelValidityWarning, Numerics, Parameters, simulate
from photoporo.parameters import ML_PER_MIN

CASES = {
    "paper": (Parameters.paper(), 6.0),
    "slow": (Parameters.paper(Q=20.0 * ML_PER_MIN, eta_o=29.13), 20.0),
}
MODELS = {
    "linear": dict(mechanics="linear", engine="numpy"),
    "linear, numba": dict(mechanics="linear", engine="numba"),
    "finite-strain, KC": dict(mechanics="finite-strain", permeability="kozeny-carman"),
    "finite-strain, k0": dict(mechanics="finite-strain", permeability="constant"),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, nargs="+", default=[100, 200, 400])
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    args = ap.parse_args()
    print("| case | model | cells | CPU [s] | steps | Newton it. | us/step/cell | t_bt [s] |"
          " CPU / linear |")
    print("|---|---|---|---|---|---|---|---|---|")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelValidityWarning)
        simulate(Parameters.paper(), Numerics(cells=20, t_end=0.1))  # warm-up
        for case in args.cases:
            prm, t_end = CASES[case]
            for N in args.cells:
                base = None
                for name, kw in MODELS.items():
                    t0 = time.process_time()
                    try:
                        ds = simulate(prm, Numerics(cells=N, t_end=t_end, dS_max=0.05, **kw))
                    except Exception as exc:  # the compaction limit: report where it stopped
                        print(f"| {case} | {name} | {N} | {time.process_time() - t0:.2f} | "
                              f"stopped: {str(exc)[:60]}... | | | | |", flush=True)
                        continue
                    cpu = time.process_time() - t0
                    base = cpu if base is None else base
                    steps = ds.attrs["steps"]
                    print(f"| {case} | {name} | {N} | {cpu:.2f} | {steps} | "
                          f"{ds.attrs['newton_iterations']} | {1e6 * cpu / steps / N:.1f} | "
                          f"{ds.attrs['breakthrough_time_s']:.4f} | {cpu / base:.2f} |",
                          flush=True)


if __name__ == "__main__":
    main()
