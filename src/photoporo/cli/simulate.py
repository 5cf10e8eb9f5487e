"""Commands ``photoporo simulate``, ``params`` and ``plot``: one model run and its figures.

Thin: parse, call :func:`photoporo.simulate` and the results helpers, report. xarray, the
model and matplotlib are imported inside the commands (matplotlib only when a figure is drawn).
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import sys
import warnings
from pathlib import Path

from photoporo.plotting.save import add_figure_format_option

from .options import (
    add_set_option,
    case_from_args,
    output_folder,
    positive_int,
    run_file_argument,
)


def add_commands(sub) -> None:
    """Add ``simulate``, ``params`` and ``plot`` to the subparsers of ``photoporo``."""
    p = sub.add_parser("simulate", help="run the two-phase poroelastic injection model")
    p.add_argument("--config", help="TOML case file ([parameters] and [numerics] tables)")
    add_set_option(p)
    p.add_argument("--cells", type=positive_int, help="number of cells")
    p.add_argument("--t-end", type=float, help="end time [s]")
    p.add_argument("--max-wall-s", type=float, help="give up after this wall time [s]")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    add_figure_format_option(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.add_argument("--pressure-trace", help="measured trace CSV to draw on Fig. 4a (dots)")
    p.set_defaults(func=cmd_simulate, without_dask=True)

    p = sub.add_parser("params", help="print a TOML template of every parameter with its unit")
    p.add_argument("--preset", default="paper", choices=["paper"], help="parameter preset")
    p.set_defaults(func=cmd_params, without_dask=True)

    p = sub.add_parser("plot", help="redraw the figures of a run.nc")
    p.add_argument("run", help="a run.nc file, or the results folder holding it")
    p.add_argument("--out", help="output folder (default: the run's folder)")
    add_figure_format_option(p)
    p.add_argument("--pressure-trace", help="measured trace CSV to draw on Fig. 4a (dots)")
    p.set_defaults(func=cmd_plot, without_dask=True)


def cmd_simulate(args: argparse.Namespace) -> int:
    """``photoporo simulate``: run one case, write run.nc, summary.json and the figures.

    The folder is written as one transaction (:mod:`photoporo.io.results_folder`): locked from
    the start, every file staged aside and swapped in whole at the end.
    """
    _one_blas_thread()
    from photoporo.checks.plausibility import PlausibilityWarning
    from photoporo.io.results_folder import transaction

    from ..io.run_file import write_run, write_summary
    from ..model import ModelValidityWarning, simulate
    from ..progress import progress_bar
    from ..results.dataset import summary
    from .fit import read_trace_option, report_trace

    params, numerics = case_from_args(args)
    trace = read_trace_option(args.pressure_trace)
    out = output_folder(args.out)
    with transaction(out, "--out") as txn:
        with progress_bar(total=numerics.t_end, desc="simulate", quiet=args.quiet,
                          unit="s", bar_format="{l_bar}{bar}| {n:.3f}/{total:.3f} s "
                          "[{elapsed}<{remaining}]") as bar:

            def progress(t: float) -> None:
                bar.update(t - bar.n)

            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ModelValidityWarning)  # in the summary
                # the model checks plausibility once, before its first step: print its
                # warnings at once (the run may be long), not after the run
                warnings.simplefilter("always", PlausibilityWarning)
                warnings.showwarning = _print_at_once(warnings.showwarning)
                ds = simulate(params, numerics, progress=progress)
        s = summary(ds)  # once: written, then printed
        write_run(ds, txn.stage / "run.nc")
        write_summary(ds, txn.stage / "summary.json", s)
        if not args.no_figures:
            write_figures(ds, txn.stage, fmt=args.figure_format)
        if trace is not None:  # the overlay belongs to the run: written inside its folder
            report_trace(ds, trace, txn.stage, quiet=True, figure=not args.no_figures)
    for w in s["validity_warnings"]:
        print(f"photoporo: warning: {w}", file=sys.stderr)
    if not args.quiet:
        from ..results.paper_values import paper_values

        print(format_summary(s, out, figures=not args.no_figures, paper=paper_values(params)))
    if trace is not None and not args.quiet:
        from ..fit.report import compare_run_to_trace, format_comparison

        print(format_comparison(compare_run_to_trace(ds, trace)))
    return 0


#: the thread-count variables of OpenBLAS, OpenMP and MKL
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _one_blas_thread() -> None:
    """One BLAS thread for a run, unless the user set a count (only before numpy is loaded).

    A run's solves are sparse and its dense operations small: extra OpenBLAS threads only spin.
    Measured on the plane model's GMRES (64 x 128 grid, 0.05 s of the paper's case, a shared
    2-core machine): 160 CPU s with the default threads, 35 s with one
    (``benchmarks/bench_plane.py``, docs/performance.md).
    """
    if "numpy" in sys.modules:
        return
    for var in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(var, "1")


def write_figures(ds, folder: Path, fmt: str) -> list[Path]:
    """The figures of a run into ``folder``: the radial model's, or the plane model's
    snapshots (invasion, damage, delta sigma') for a ``geometry = "plane"`` run."""
    if ds.attrs.get("geometry") == "plane":
        from ..plotting.plane_figures import write_plane_figures

        return write_plane_figures(ds, folder, fmt=fmt)
    from ..plotting.run_figures import write_run_figures

    return write_run_figures(ds, folder, fmt=fmt)


#: name prefixes of figure files (redrawn by ``photoporo plot``, never carried over)
FIGURE_PREFIXES = ("fig", "plane_")


def _print_at_once(show):
    """A ``warnings.showwarning`` that prints a PlausibilityWarning as one line at once."""
    from photoporo.checks.plausibility import PlausibilityWarning

    def showwarning(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, PlausibilityWarning):
            print(f"photoporo: warning: {message}", file=sys.stderr, flush=True)
        else:
            show(message, category, filename, lineno, file, line)

    return showwarning


def format_summary(s: dict, out: Path | None = None, *, figures: bool = True,
                   paper: dict | None = None) -> str:
    """The summary lines printed after a run; ``paper``
    (:func:`photoporo.results.paper_values.paper_values`) adds the paper's value beside each
    headline number for Table 1's case."""
    bt = s["breakthrough_time_s"]
    ratio = s["max_hoop_effective_stress_over_K"]
    bt_paper = hoop_paper = ""
    if paper:
        bt_paper = (f"   (paper's model {paper['breakthrough_time_s']:.2g} s, its experiment "
                    f"~{paper['breakthrough_experiment_s']:.2g} s)")
        hoop_paper = (f"   (paper's law 0.73 q~^0.17 = "
                      f"{paper['max_hoop_effective_stress_over_K']:.3g})")
    lines = [
        f"breakthrough time        {bt:.4g} s{bt_paper}" if bt is not None and math.isfinite(bt)
        else "breakthrough time        none before t_end",
        f"peak injection pressure  {s['peak_P_inj_Pa'] / 1e3:.4g} kPa at "
        f"{s['peak_P_inj_time_s']:.3g} s",
        f"max hoop stress at port  {s['max_hoop_effective_stress_Pa'] / 1e3:.4g} kPa "
        f"(sigma'_t,max / K = {ratio:.4g}){hoop_paper}",
        f"q~ = eta_o Q/(2 pi k0 M R) {s['q_tilde']:.4g}",
        f"water balance error      {s['water_balance_relative_error']:.2e}",
        f"cells {s['cells']}, steps {s['steps']}, wall time {s['wall_time_s']:.2f} s"
        + (f" (+{s['kernel_load_s']:.2f} s loading the compiled kernel)"
           if s.get("kernel_load_s", 0.0) >= 0.01 else ""),
    ]
    if s.get("geometry") == "plane":
        lines[-1] = lines[-1].replace(f"cells {s['cells']},",
                                      f"cells {s['cells']} x {s['cells_theta']},")
        lines.insert(-1, f"pattern                  {s['pattern']} ({s['pattern_finger_count']} "
                         f"fingers, fracture length {1e3 * s['pattern_fracture_length_m']:.3g}"
                         f" mm, volume balance error "
                         f"{s['volume_balance_relative_error']:.2e})")
    if paper:
        lines.append("the paper's numbers differ from this model's: see docs/reproduction.md "
                     "(the accuracy quoted there is numerical convergence, not agreement)")
    if out is not None:
        what = [str(out / "run.nc"), str(out / "summary.json")]
        lines.append(f"wrote {', '.join(what)} and figures" if figures
                     else f"wrote {' and '.join(what)}")
    return "\n".join(lines)


def cmd_params(args: argparse.Namespace) -> int:
    """``photoporo params``: a TOML case file of every parameter with its unit."""
    from photoporo.io.casefile import toml_template

    from ..parameters import Parameters

    print(toml_template(Parameters.paper()), end="")
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    """``photoporo plot``: redraw the figures of a run.nc.

    Into the run's own folder (the default) as a transaction: the run's other files are linked
    into the stage beside the new figures, so the folder stays one whole run.
    """
    from photoporo.io.files import staged_outputs
    from photoporo.io.results_folder import MANIFEST, read_manifest, transaction, verify

    from ..io.run_file import read_run
    from .fit import read_trace_option, report_trace

    trace = read_trace_option(args.pressure_trace)
    if args.out:
        output_folder(args.out)
    run = run_file_argument(args.run, "run")
    ds = read_run(run)
    folder = run.resolve().parent
    out = Path(args.out).resolve() if args.out else folder
    if out != folder:
        if read_manifest(out) is not None:
            msg = (f"--out = {args.out!r} is the folder of another run; give a new folder, or "
                   "none to redraw into the run's own folder.")
            raise ValueError(msg)
        with staged_outputs(out) as stage:  # every figure, or none
            paths = [out / p.name for p in write_figures(ds, stage, fmt=args.figure_format)]
            if trace is not None:
                report_trace(ds, trace, stage, shown_dir=out)
    else:
        verify(folder)  # the whole run, before its files are carried into the new folder
        manifest = read_manifest(folder)
        keep = (set(manifest["files"]) if manifest else {run.name, "summary.json"})
        with transaction(folder, "run folder") as txn:
            for name in sorted(keep):
                src = folder / name
                if name != MANIFEST and not name.startswith(FIGURE_PREFIXES) and src.is_file():
                    (txn.stage / name).parent.mkdir(parents=True, exist_ok=True)
                    try:
                        os.link(src, txn.stage / name)
                    except OSError:
                        shutil.copy2(src, txn.stage / name)
            paths = [folder / p.name
                     for p in write_figures(ds, txn.stage, fmt=args.figure_format)]
            if trace is not None:  # inside the transaction: the overlay is one of the run's files
                report_trace(ds, trace, txn.stage, shown_dir=folder)
    for path in paths:
        print(path)
    return 0
