"""The command ``photoporo fit``, and the ``--pressure-trace`` hooks of simulate and plot.

Thin: parse, call :func:`photoporo.fit.fit_trace` and :func:`photoporo.fit.misfit_profiles`,
write fit.json and the figures atomically, print warnings as one line each.

    photoporo fit TRACE.csv --free M,k0,c_sys [--config case.toml] [--set NAME=VALUE ...]
                  [--t-range 0,3] [--workers N] [--profile-points 7 | --no-profile]
                  [--time-unit U] [--pressure-unit U] [--quiet] --out DIR
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from .options import add_set_option, case_from_args, output_folder, positive_int


def _t_range(text: str | None):
    if text is None:
        return None
    parts = text.split(",")
    try:
        lo, hi = (float(s) for s in parts)
    except ValueError:
        msg = f"--t-range {text!r} is not of the form START,END (seconds)."
        raise ValueError(msg) from None
    return lo, hi


def cmd_fit(args) -> int:
    import matplotlib.pyplot as plt  # noqa: F401  (Agg backend set by photoporo.plotting)

    from photoporo.files import save_figure_atomic, staged_outputs, write_json_atomic
    from photoporo.fit import fit_trace, misfit_profiles
    from photoporo.fit.plots import figure_fit, figure_profiles
    from photoporo.fit.problem import resolve_free
    from photoporo.phase import read_pressure_trace
    from photoporo.progress import progress_bar

    out = output_folder(args.out)
    params, numerics = case_from_args(args)
    free = resolve_free(args.free, params)
    trace = read_pressure_trace(args.trace, time_unit=args.time_unit,
                                pressure_unit=args.pressure_unit)
    workers = args.workers or min(len(free), os.cpu_count() or 1)
    with progress_bar(total=None, desc="fit", quiet=args.quiet, unit="run") as bar:

        def progress(runs: int, rms: float) -> None:
            bar.update(1)
            bar.set_postfix_str(f"rms {rms / 1e3:.3g} kPa", refresh=False)

        result = fit_trace(trace, params, numerics, free=free, t_range=_t_range(args.t_range),
                           workers=workers, progress=progress)
        profiles = ([] if args.no_profile else
                    misfit_profiles(result, points=args.profile_points, progress=progress))
    data = result.to_dict()
    data["profiles"] = [p.to_dict() for p in profiles]
    data["trace"] = str(args.trace)
    with staged_outputs(out) as stage:  # fit.json and the figures, or nothing
        write_json_atomic(stage / "fit.json", data)
        save_figure_atomic(figure_fit(result), stage / "fit.png")
        if profiles:
            save_figure_atomic(figure_profiles(profiles), stage / "fit_profile.png")
    for w in result.warnings:
        print(f"photoporo: warning: {w}", file=sys.stderr)
    if not args.quiet:
        for name, v in data["parameters"].items():
            se = v["stderr"]
            rel = f" ({100 * se / v['value']:.2g} %)" if se is not None and v["value"] else ""
            print(f"{name:8s} {v['value']:.6g} +- {se if se is None else format(se, '.3g')}"
                  f"{rel}   (start {v['initial']:.4g})")
        chi = data["chi2"]
        print(f"rms {result.rms_Pa / 1e3:.4g} kPa, chi2 {chi:.4g} for {result.dof} dof "
              f"(sigma from the {result.sigma_source}), {result.n_model_runs} model runs, "
              f"converged: {str(result.converged).lower()}")
        print(f"wrote {out / 'fit.json'}, {out / 'fit.png'}"
              + (f", {out / 'fit_profile.png'}" if profiles else ""))
    return 0


def read_trace_option(path: str | None):
    """The trace of ``--pressure-trace`` (read before a run, so a bad file fails fast)."""
    if path is None:
        return None
    from photoporo.phase import read_pressure_trace

    return read_pressure_trace(path)


def report_trace(ds, trace, out: Path, *, quiet: bool = False, figure: bool = True,
                 shown_dir: Path | None = None) -> None:
    """Draw ``trace`` on the run's Fig. 4a (fig4a_pressure_trace.png) and print the misfit.

    ``out`` is where the figure is written (a results folder's stage, inside its transaction);
    ``shown_dir`` is the folder named in the printed path (the final folder; default ``out``).
    """
    from photoporo.fit.problem import trace_warnings
    from photoporo.fit.report import compare_run_to_trace, format_comparison

    if figure:
        from photoporo.fit.plots import write_trace_overlay

        path, comparison = write_trace_overlay(ds, trace, out)
    else:
        path, comparison = None, compare_run_to_trace(ds, trace)
    for w in trace_warnings(trace, _params_of(ds), comparison["model_peak_Pa"]):
        print(f"photoporo: warning: {w}", file=sys.stderr)
    if not quiet:
        print(format_comparison(comparison))
        if path is not None:
            print(f"wrote {Path(shown_dir) / Path(path).name if shown_dir else path}")


def _params_of(ds):
    from photoporo.results import parameters_of

    return parameters_of(ds)


def add_commands(sub) -> None:
    p = sub.add_parser("fit", help="fit the model to a measured injection-pressure trace")
    p.add_argument("trace", help="CSV/TSV trace: t_s (or t_ms, ...), P_inj_Pa (or _kPa, ...)")
    p.add_argument("--free", default="M,k0,c_sys",
                   help="free parameters, comma separated (default M,k0,c_sys)")
    p.add_argument("--config", help="TOML case file ([parameters] and [numerics] tables)")
    add_set_option(p)
    p.add_argument("--cells", type=positive_int, help="number of cells")
    p.add_argument("--t-range", help="START,END of the samples fitted [s]")
    p.add_argument("--time-unit", help="unit of the time column, if not in its header")
    p.add_argument("--pressure-unit", help="unit of the pressure column, if not in its header")
    p.add_argument("--workers", type=positive_int,
                   help="processes for the Jacobian (default: cores)")
    p.add_argument("--profile-points", type=positive_int, default=7,
                   help="points per misfit profile")
    p.add_argument("--no-profile", action="store_true", help="skip the misfit profiles")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=cmd_fit, t_end=None, without_dask=True)
