"""Benchmark: CPU time of the four model figures that ``photoporo simulate`` draws.

Runs the paper case once (200 cells, t = 6 s; or reads ``--run run.nc``), then times
:func:`photoporo.plotting.run_figures.write_run_figures` into a temporary folder: the first
call (which pays matplotlib's first-use costs: font cache, mathtext parser) and the median of
``--repeat`` more.
CPU time (``time.process_time``) so that the numbers mean something on a loaded machine.
Run:  python benchmarks/bench_figures.py [--run run.nc] [--repeat 3] [--figure-format png]
"""

from __future__ import annotations

import argparse
import inspect
import statistics
import tempfile
import time
import warnings
from pathlib import Path


def _load(run: str | None):
    from photoporo import ModelValidityWarning, Numerics, Parameters, read_run, simulate

    if run is not None:
        return read_run(run)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelValidityWarning)
        return simulate(Parameters.paper(), Numerics(cells=200, t_end=6.0))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", help="a run.nc to draw (default: simulate the paper case)")
    ap.add_argument("--repeat", type=int, default=3, help="timed calls after the first")
    ap.add_argument("--figure-format", default="png", choices=["png", "pdf", "svg"])
    ap.add_argument("--dpi", type=float, default=None, help="png resolution (default: 300)")
    args = ap.parse_args()
    ds = _load(args.run)
    t0 = time.process_time()
    import matplotlib

    matplotlib.use("Agg")
    from photoporo.plotting.run_figures import write_run_figures

    t_import = time.process_time() - t0
    kwargs = {}
    accepted = inspect.signature(write_run_figures).parameters  # also times older versions
    if "fmt" in accepted:
        kwargs["fmt"] = args.figure_format
    if args.dpi is not None and "dpi" in accepted:
        kwargs["dpi"] = args.dpi
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat + 1):
            t0 = time.process_time()
            paths = write_run_figures(ds, Path(tmp), **kwargs)
            times.append(time.process_time() - t0)
        sizes = {p.name: p.stat().st_size for p in paths}
    print(f"paper case, {ds.sizes['r']} cells, {ds.sizes['t']} output times; "
          f"{args.figure_format} {kwargs.get('dpi', 'default')} dpi; CPU seconds "
          "(time.process_time)")
    print(f"import matplotlib + photoporo.plotting.run_figures  {t_import:.3f} s")
    print(f"{len(paths)} figures, first call          {times[0]:.3f} s")
    print(f"{len(paths)} figures, median of {args.repeat}         "
          f"{statistics.median(times[1:]):.3f} s")
    for name, size in sizes.items():
        print(f"  {name:<34} {size / 1e3:8.1f} kB")


if __name__ == "__main__":
    main()
