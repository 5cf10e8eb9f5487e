"""Benchmark: fit M, k0 and c_sys to the shipped example trace (the paper case, 120 samples).

Starts 25 % off the truth (M x 1.25, k0 x 0.75, c_sys x 1.25), default numerics (200 cells),
and prints, for each number of worker processes: wall time, CPU time of this process (with
its reaped children; the pool's workers are the forkserver's children, not counted there), the
CPU time of the model runs wherever they ran (measured in each run), model runs, CPU per run,
and the recovered values against the truth. Target (issue 11): under 30 s on 2 cores. Run:

    PYTHONPATH=src python benchmarks/bench_fit.py [--workers 1 2] [--cells 200]
"""

from __future__ import annotations

import argparse
import resource
import time
from pathlib import Path

import numpy as np

from photoporo import Numerics, Parameters
from photoporo.fit import fit_trace
from photoporo.phase import read_pressure_trace

TRACE = Path(__file__).resolve().parents[1] / "examples" / "pressure_trace.csv"
FREE = ("M", "k0", "c_sys")


def _cpu() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--cells", type=int, default=Numerics().cells)
    args = ap.parse_args()
    truth = Parameters.paper()
    start = truth.replace(M=1.25 * truth.M, k0=0.75 * truth.k0, c_sys=1.25 * truth.c_sys)
    trace = read_pressure_trace(TRACE)
    num = Numerics(cells=args.cells)
    print(f"fit of {', '.join(FREE)} to {TRACE.name} ({len(trace)} samples), "
          f"{args.cells} cells")
    print(f"{'workers':>7} {'wall [s]':>9} {'CPU [s]':>8} {'model CPU [s]':>13} {'runs':>5} "
          f"{'CPU/run [s]':>11} {'converged':>9}  value / truth (+- rel. stderr)")
    for w in args.workers:
        c0, t0 = _cpu(), time.perf_counter()
        res = fit_trace(trace, start, num, free=FREE, workers=w)
        wall, cpu = time.perf_counter() - t0, _cpu() - c0
        ratio = res.value / np.array([getattr(truth, n) for n in FREE])
        rel = res.stderr / res.value
        vals = ", ".join(f"{n} {r:.4f} (+-{e:.2%})" for n, r, e in zip(FREE, ratio, rel,
                                                                       strict=True))
        print(f"{w:>7} {wall:>9.2f} {cpu:>8.2f} {res.model_cpu_s:>13.2f} {res.n_model_runs:>5} "
              f"{res.model_cpu_s / res.n_model_runs:>11.3f} {str(res.converged):>9}  {vals}")


if __name__ == "__main__":
    main()
