"""Benchmark: the paper case to t = 6 s at 100 ... 1600 cells.

Prints wall time, steps, time per step per cell and the breakthrough time, so that cost and
accuracy sit side by side. Run:  python benchmarks/bench_simulate.py [--cells 100 200 ...]
"""

from __future__ import annotations

import argparse
import time
import warnings

from photoporo import ModelValidityWarning, Numerics, Parameters, simulate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, nargs="+", default=[100, 200, 400, 800, 1600])
    ap.add_argument("--t-end", type=float, default=6.0)
    ap.add_argument("--dS-max", type=float, default=Numerics().dS_max)
    ap.add_argument("--coupling", default="implicit", choices=["implicit", "sequential"])
    ap.add_argument("--repeat", type=int, default=1, help="best of this many runs")
    args = ap.parse_args()
    prm = Parameters.paper()
    print(f"paper case to t = {args.t_end} s, coupling = {args.coupling}, "
          f"dS_max = {args.dS_max}")
    print(f"{'cells':>6} {'wall [s]':>9} {'steps':>6} {'newton':>7} {'us/step/cell':>13} "
          f"{'t_bt [s]':>9} {'peak P_inj [kPa]':>17}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelValidityWarning)
        simulate(prm, Numerics(cells=20, t_end=0.1))  # warm-up (imports, caches)
    for N in args.cells:
        num = Numerics(cells=N, t_end=args.t_end, dS_max=args.dS_max, coupling=args.coupling)
        best = None
        for _ in range(args.repeat):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ModelValidityWarning)
                t0 = time.perf_counter()
                ds = simulate(prm, num)
                wall = time.perf_counter() - t0
            best = wall if best is None else min(best, wall)
        steps = ds.attrs["steps"]
        print(f"{N:>6} {best:>9.3f} {steps:>6} {ds.attrs['newton_iterations']:>7} "
              f"{1e6 * best / steps / N:>13.2f} {ds.attrs['breakthrough_time_s']:>9.4f} "
              f"{ds.attrs['peak_P_inj_Pa'] / 1e3:>17.2f}", flush=True)


if __name__ == "__main__":
    main()
