"""Commands ``photoporo phase-diagram model|tensile|classify|capillary``: the paper's Figs. 9-10.

Thin: each command parses its options, calls :mod:`photoporo.phase` (fits, crossover,
classification) and :mod:`photoporo.phase.plots` (figures), and writes files atomically. Those
modules (scipy, pandas, matplotlib) are imported inside the commands; the defaults shown in
``--help`` are literal copies checked against the library by the tests.
"""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

from photoporo.io.files import staged_outputs, write_csv_atomic, write_json_atomic
from photoporo.plotting.save import add_figure_format_option, figure_format, save_figure

from .options import (
    add_dask_options,
    add_param_option,
    check_csv,
    output_folder,
    params_from,
    positive_int,
)

#: the numeric columns of an experiments table (phase-diagram classify)
EXPERIMENT_NUMBERS = ("eta_o_Pa_s", "eta_o_kcSt", "Q_mL_min", "Q_m3_s", "C", "C_fraction",
                      "C_percent")

#: defaults shown in --help, equal to photoporo.phase's (tests/cli/test_phase.py)
TYPICAL_INTERFACIAL_TENSION = 0.035  # [N/m]
PARTICLE_DIAMETER = 2.0e-3  # [m]
TABLE1_K = 200.0e3  # [Pa]


def _say(args: argparse.Namespace, text: str) -> None:
    print(text)


def cmd_model(args: argparse.Namespace) -> int:
    """``photoporo phase-diagram model``: sweep the experiments' range and fit Fig. 9b."""
    import importlib

    from .. import phase as pdg
    from ..parameters import Numerics
    from ..sweeps import sweep

    out = output_folder(args.out)
    base = params_from(args.param)
    cases = pdg.model_cases(q_points=args.q_points, t_end_factor=args.t_end_factor)
    numerics = Numerics(cells=args.cells)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=UserWarning)
        # matplotlib (~0.4 s) is imported while the workers run the cases, if there are any
        table = sweep(base, cases, numerics=numerics, out_dir=out / "sweep",
                      workers=args.workers, scheduler=args.scheduler, quiet=args.quiet,
                      while_waiting=lambda: importlib.import_module("photoporo.phase.plots"))
    from ..phase import plots as phase_plots

    analysis = pdg.analyse_hoop_stress(table)
    cols = ["case_id", "status", "eta_o", "Q", "t_end", "cells", "q_tilde",
            "max_hoop_effective_stress_Pa", "sigma_tilde_t_max", "peak_P_inj_Pa",
            "peak_P_inj_time_s", "breakthrough_time_s"]
    if "max_hoop_effective_stress_time_s" in table.columns:
        cols.append("max_hoop_effective_stress_time_s")
    slim = table[cols].copy()
    slim.insert(4, "Q_mL_min", slim["Q"] / pdg.ML_PER_MIN)
    slim["Ca_star"] = [pdg.capillary_number(e, q, 2 * base.R, args.gamma, base.h, args.d)
                       for e, q in zip(slim["eta_o"], slim["Q"], strict=True)]
    slim["used_in_fit"] = slim["case_id"].isin(analysis.used["case_id"])
    result = analysis.to_dict()
    result["numerics"] = {"cells": args.cells, "t_end_factor": args.t_end_factor}
    fig = phase_plots.plot_hoop_stress(analysis.used, analysis.fit)
    with staged_outputs(out) as stage:  # the table, the fit and the figure, or none
        write_csv_atomic(slim, stage / "hoop_stress_vs_q.csv")
        write_json_atomic(stage / "power_law_fit.json", result)
        fig_path = out / save_figure(fig, stage / "fig9b_hoop_stress.png",
                                     fmt=figure_format(args), tight=False, palette=True).name
    f = analysis.fit
    _say(args, f"fit: sigma~'_t,max = A q~^B with A = {f.A:.4g} [{f.A_ci[0]:.4g}, "
               f"{f.A_ci[1]:.4g}], B = {f.B:.4g} [{f.B_ci[0]:.4g}, {f.B_ci[1]:.4g}] "
               f"({100 * f.confidence:.0f} % CI, {f.n} cases); paper: A = "
               f"{pdg.PAPER_POWER_A}, B = {pdg.PAPER_POWER_B}")
    if analysis.collapse is not None:
        c = analysis.collapse
        _say(args, f"collapse on q~: exponent in Q {c.b_Q:.4g}, in eta_o {c.b_eta:.4g}, "
                   f"p = {c.p_value:.3g}: {'collapses' if c.collapses else 'does NOT collapse'}")
    if len(analysis.excluded):
        _say(args, f"{len(analysis.excluded)} case(s) not fitted: "
                   + "; ".join(sorted(set(analysis.excluded["reason"]))))
    _say(args, f"files: {out / 'hoop_stress_vs_q.csv'}, {out / 'power_law_fit.json'}, "
               f"{fig_path}")
    return 0


def cmd_plane(args: argparse.Namespace) -> int:
    """``photoporo phase-diagram plane``: classify plane-model runs over (q~, sigma~'_c)."""
    import numpy as np

    from .. import phase as pdg
    from ..parameters import Numerics
    from ..phase import plane_sweep as ps
    from ..sweeps import sweep

    out = Path(args.out)
    base = params_from(args.param).replace(fracture="phase-field",
                                           k0_heterogeneity=args.heterogeneity)
    cases = ps.plane_cases(base, q_points=args.q_points, sigma_points=args.sigma_points,
                           t_end_factor=args.t_end_factor,
                           sigma_range=args.sigma_range or ps.SIGMA_TILDE_RANGE)
    numerics = Numerics(cells=args.cells, cells_theta=args.cells_theta, geometry="plane")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=UserWarning)
        table = sweep(base, cases, numerics=numerics, out_dir=out / "sweep",
                      workers=args.workers, scheduler=args.scheduler, quiet=args.quiet)
    table["sigma_tilde_c"] = np.round(table["sigma_c"] / base.K, 12)
    if "pattern" not in table.columns:
        table["pattern"] = ""
    cols = ["case_id", "status", "Q", "sigma_c", "sigma_tilde_c", "q_tilde", "pattern",
            "pattern_fracture_length_m", "pattern_finger_count", "pattern_invaded_area_m2",
            "max_hoop_effective_stress_Pa"]
    slim = table[[c for c in cols if c in table.columns]].copy()
    points = ps.crossover_points(table)
    fit = ps.fit_crossover(points)
    # the radial model's own crossover, sigma~'_t,max(q~), at the same oil and rates
    radial_table = sweep(params_from(args.param), ps.radial_cases(args.q_points),
                         numerics=Numerics(cells=args.radial_cells),
                         out_dir=out / "radial_sweep", workers=args.workers,
                         scheduler=args.scheduler, quiet=args.quiet)
    radial = pdg.analyse_hoop_stress(radial_table)
    from ..plotting.plane_figures import plot_plane_phase_diagram

    fig = plot_plane_phase_diagram(slim, fit, radial=radial.used, radial_fit=radial.fit)
    with staged_outputs(out) as stage:  # the table, the fits and the figure, or none
        write_csv_atomic(slim, stage / "plane_phase_diagram.csv")
        write_json_atomic(stage / "plane_crossover_fit.json",
                          {"points": points.to_dict(orient="records"),
                           "fit": None if fit is None else fit.to_dict(),
                           "radial_model": {"fit": radial.fit.to_dict(),
                                            "cases_used": int(len(radial.used)),
                                            "cells": args.radial_cells},
                           "numerics": {"cells": args.cells, "cells_theta": args.cells_theta}})
        path = out / save_figure(fig, stage / "fig10_plane_phase_diagram.png",
                                 fmt=figure_format(args), tight=False).name
    n_frac = int((slim["pattern"] == "fracturing").sum())
    rf = radial.fit
    _say(args, f"{len(slim)} runs: {n_frac} fracturing, {len(slim) - n_frac} fingering or "
               f"failed; radial model: sigma~'_t,max = {rf.A:.3g} q~^{rf.B:.3g}; wrote "
               f"{out / 'plane_phase_diagram.csv'} and {path}")
    return 0


def cmd_tensile(args: argparse.Namespace) -> int:
    """``photoporo phase-diagram tensile``: P_inj^frac from traces, fit Fig. 9c."""
    import pandas as pd

    from .. import phase as pdg
    from ..phase import plots as phase_plots

    out = output_folder(args.out)
    table_path = check_csv(args.table, "table", numeric=("C", "C_fraction", "C_percent"))
    table = pd.read_csv(table_path)
    res = pdg.tensile_strengths(table, K_Pa=args.K, base_dir=table_path.parent,
                                trace_column=args.trace_column, time_column=args.time_column,
                                pressure_column=args.pressure_column, window_s=args.window_s,
                                noise_factor=args.noise_factor)
    found = res[res["onset_found"]]
    if len(found) < 3 or found["C"].nunique() < 2:
        msg = (f"table = {str(table_path)!r} gave {len(found)} fracture onsets at "
               f"{found['C'].nunique()} distinct C; valid range is at least 3 experiments with "
               "an onset, at 2 or more C, to fit sigma~'_c = alpha C + beta.")
        raise ValueError(msg)
    fit = pdg.fit_linear(found["C"], found["sigma_tilde_c"])
    with staged_outputs(out) as stage:  # all files or none
        write_csv_atomic(res, stage / "tensile_strength.csv")
        write_json_atomic(stage / "linear_fit.json", {
            "fit": fit.to_dict(), "paper": {"alpha": pdg.PAPER_LINEAR_ALPHA,
                                            "beta": pdg.PAPER_LINEAR_BETA},
            "K_Pa": args.K, "experiments_without_onset": int((~res["onset_found"]).sum())})
        fig_path = out / save_figure(
            phase_plots.plot_tensile_strength(found["C"], found["sigma_tilde_c"], fit),
            stage / "fig9c_tensile_strength.png", fmt=figure_format(args)).name
        if args.plot_onsets:
            for _, row in res.iterrows():
                tr = pdg.read_pressure_trace(table_path.parent / str(row[args.trace_column]),
                                             time_column=args.time_column,
                                             pressure_column=args.pressure_column,
                                             strict=False)
                on = pdg.detect_fracture_onset(tr["time_s"], tr["pressure_Pa"],
                                               window_s=args.window_s,
                                               noise_factor=args.noise_factor)
                fig = phase_plots.plot_onset(tr["time_s"], tr["pressure_Pa"], on,
                                             title=str(row[args.trace_column]))
                name = Path(str(row[args.trace_column])).stem
                save_figure(fig, stage / "onsets" / f"{name}.png", fmt=figure_format(args))
    _say(args, f"fit: sigma~'_c = alpha C + beta with alpha = {fit.alpha:.4g} "
               f"[{fit.alpha_ci[0]:.4g}, {fit.alpha_ci[1]:.4g}], beta = {fit.beta:.4g} "
               f"[{fit.beta_ci[0]:.4g}, {fit.beta_ci[1]:.4g}] ({fit.n} experiments); paper: "
               f"alpha = {pdg.PAPER_LINEAR_ALPHA}, beta = {pdg.PAPER_LINEAR_BETA}")
    if len(found) < len(res):
        _say(args, f"{len(res) - len(found)} trace(s) without a fracture onset (not fitted)")
    _say(args, f"files: {out / 'tensile_strength.csv'}, {out / 'linear_fit.json'}, "
               f"{fig_path}")
    return 0


def _read_fit(path: str | None, cls, what: str):
    if path is None:
        return None
    p = Path(path)
    try:
        data = json.loads(p.read_text())
    except FileNotFoundError:
        msg = f"{what} = {path!r} does not exist; give a JSON file written by phase-diagram."
        raise ValueError(msg) from None
    except json.JSONDecodeError as exc:
        msg = f"{what} = {path!r} is not valid JSON: {exc}."
        raise ValueError(msg) from None
    try:
        return cls.from_dict(data.get("fit", data))
    except (TypeError, KeyError) as exc:
        msg = f"{what} = {path!r} does not hold a {cls.__name__} ({exc})."
        raise ValueError(msg) from None


def cmd_classify(args: argparse.Namespace) -> int:
    """``photoporo phase-diagram classify``: predict regimes, confusion table, Fig. 10."""
    from .. import phase as pdg
    from ..phase import plots as phase_plots

    table_path = check_csv(args.experiments, "experiments", numeric=EXPERIMENT_NUMBERS)
    exps = pdg.read_experiments(table_path)
    params = params_from(args.param)
    fit_pow = _read_fit(args.power_fit, pdg.PowerLawFit, "power_fit")
    fit_lin = _read_fit(args.linear_fit, pdg.LinearFit, "linear_fit")
    law = args.law or ("fits" if fit_pow is not None or fit_lin is not None else "paper")
    lin = fit_lin or (pdg.PAPER_LINEAR_ALPHA, pdg.PAPER_LINEAR_BETA)
    pw = fit_pow or (pdg.PAPER_POWER_A, pdg.PAPER_POWER_B)
    res = pdg.classify(exps, fit_lin=lin, fit_pow=pw, law=law, params=params,
                       gamma_N_m=args.gamma, d_m=args.d)
    out = output_folder(args.out) if args.out else table_path.parent
    stem = table_path.stem
    show_fit = law == "fits"
    fig = phase_plots.plot_phase_diagram(res, fit_lin=lin if show_fit else None,
                                         fit_pow=pw if show_fit else None)
    with staged_outputs(out) as stage:  # the table and the figure, or neither
        write_csv_atomic(res, stage / f"{stem}_classified.csv")
        fig_path = out / save_figure(fig, stage / f"{stem}_phase_diagram.png",
                                     fmt=figure_format(args)).name
    a, b, n = pdg.crossover_coefficients(lin, pw)
    if law == "paper":
        _say(args, f"crossover (paper, printed): q~* = ({pdg.PAPER_CROSSOVER_A} C + "
                   f"{pdg.PAPER_CROSSOVER_B})^{pdg.PAPER_CROSSOVER_N}")
    else:
        _say(args, f"crossover (fits): q~* = ({a:.4g} C + {b:.4g})^{n:.4g}")
    if "regime" in res.columns:
        _say(args, "confusion table (rows observed, columns predicted):")
        _say(args, pdg.confusion_table(res).to_string())
        _say(args, f"accuracy: {pdg.accuracy(res):.3f} ({int(res['correct'].sum())} of "
                   f"{len(res)})")
    _say(args, f"Ca* from {res['Ca_star'].min():.3g} to {res['Ca_star'].max():.3g} "
               f"(gamma = {args.gamma:g} N/m, d = {args.d:g} m, L = 2R)")
    _say(args, f"files: {out / f'{stem}_classified.csv'}, {fig_path}")
    return 0


def cmd_capillary(args: argparse.Namespace) -> int:
    """``photoporo phase-diagram capillary``: Ca* = eta Q L / (gamma h d^2) of a case."""
    from .. import phase as pdg

    params = params_from(args.param)
    L = args.L if args.L is not None else 2.0 * params.R
    ca = pdg.capillary_number(params.eta_o, params.Q, L, args.gamma, params.h, args.d)
    _say(args, f"Ca* = {ca:.4g}  (eta_o = {params.eta_o:g} Pa s, Q = "
               f"{params.Q / pdg.ML_PER_MIN:g} mL/min, L = {L:g} m, gamma = {args.gamma:g} N/m, "
               f"h = {params.h:g} m, d = {args.d:g} m); q~ = {params.q_tilde:.4g}")
    return 0


def add_commands(subparsers) -> None:
    """Add ``phase-diagram`` and its subcommands to the subparsers of ``photoporo``."""
    ph = subparsers.add_parser("phase-diagram", help="fingering-to-fracturing phase diagram",
                               description="The paper's Figs. 9 and 10.")
    sub = ph.add_subparsers(dest="phase_command",
                            metavar="{model,plane,tensile,classify,capillary}")
    sub.required = True

    m = sub.add_parser("model", help="sweep the model over the experiments' range, fit Fig. 9b")
    m.add_argument("--out", required=True, help="output folder")
    m.add_argument("--q-points", type=positive_int, default=8,
                   help="flow rates per oil viscosity, log-spaced over 5-220 mL/min (default 8)")
    m.add_argument("--cells", type=positive_int, default=60, help="cells per run (default 60)")
    m.add_argument("--t-end-factor", type=float, default=2.5,
                   help="run length t_end = factor x (100 mL/min / Q) s (default 2.5)")
    m.add_argument("--gamma", type=float, default=TYPICAL_INTERFACIAL_TENSION,
                   help="water-oil interfacial tension for Ca* [N/m] (default 0.035, assumed)")
    m.add_argument("--d", type=float, default=PARTICLE_DIAMETER,
                   help="particle diameter for Ca* [m] (default 2e-3)")
    add_param_option(m)
    add_dask_options(m)
    add_figure_format_option(m)
    m.set_defaults(func=cmd_model)

    pl = sub.add_parser("plane", help="classify plane-model runs over q~, sigma~'_c (Fig. 10)")
    pl.add_argument("--out", required=True, help="output folder (resumable)")
    pl.add_argument("--q-points", type=positive_int, default=5,
                    help="flow rates, log-spaced over 5-220 mL/min at 300 kcSt (default 5)")
    pl.add_argument("--sigma-points", type=positive_int, default=4,
                    help="strengths sigma~'_c over [0.37, 1.67] (default 4)")
    pl.add_argument("--sigma-range", type=float, nargs=2, metavar=("LOW", "HIGH"),
                    help="range of sigma~'_c (default the experiments' 0.37 1.67; the radial "
                         "model's crossover lies lower, at about 0.25-0.7)")
    pl.add_argument("--cells", type=positive_int, default=24, help="radial cells (default 24)")
    pl.add_argument("--cells-theta", type=positive_int, default=48,
                    help="angular cells (default 48)")
    pl.add_argument("--heterogeneity", type=float, default=0.3,
                    help="k0_heterogeneity of every run (default 0.3)")
    pl.add_argument("--t-end-factor", type=float, default=1.0,
                    help="run length t_end = factor x (100 mL/min / Q) s (default 1)")
    pl.add_argument("--radial-cells", type=positive_int, default=200,
                    help="cells of the radial model's runs drawn beside them (its own "
                         "crossover sigma~'_t,max(q~); default 200)")
    add_param_option(pl)
    add_dask_options(pl)
    add_figure_format_option(pl)
    pl.set_defaults(func=cmd_plane)

    t = sub.add_parser("tensile", help="fracture-onset pressures from traces, fit Fig. 9c")
    t.add_argument("table", help="CSV with columns trace (path of a pressure-trace CSV, relative "
                                 "to the table) and C, C_fraction or C_percent")
    t.add_argument("--out", required=True, help="output folder")
    t.add_argument("--K", type=float, default=TABLE1_K,
                   help="drained bulk modulus K [Pa] (default 200e3, Table 1)")
    t.add_argument("--trace-column", default="trace", help="column of trace paths")
    t.add_argument("--time-column", default="time_s", help="time column of the traces [s]")
    t.add_argument("--pressure-column", default="pressure_Pa",
                   help="pressure column of the traces [Pa]")
    t.add_argument("--window-s", type=float, default=None,
                   help="smoothing window [s] (default: 2 %% of the record)")
    t.add_argument("--noise-factor", type=float, default=5.0,
                   help="onset peak prominence threshold in noise sigmas (default 5)")
    t.add_argument("--plot-onsets", action="store_true", help="a figure per trace in onsets/")
    t.add_argument("--quiet", action="store_true", help="accepted for symmetry (no progress bar)")
    add_figure_format_option(t)
    t.set_defaults(func=cmd_tensile)

    c = sub.add_parser("classify", help="predict regimes of experiments, draw Fig. 10")
    c.add_argument("experiments", help="CSV with eta_o_Pa_s|eta_o_kcSt, Q_mL_min|Q_m3_s, "
                                       "C|C_fraction|C_percent and regime columns")
    c.add_argument("--out", default=None, help="output folder (default: the CSV's folder)")
    c.add_argument("--power-fit", default=None,
                   help="power_law_fit.json from 'phase-diagram model' (default: paper's law)")
    c.add_argument("--linear-fit", default=None,
                   help="linear_fit.json from 'phase-diagram tensile' (default: paper's law)")
    c.add_argument("--law", choices=("fits", "paper"), default=None,
                   help="crossover to classify with: the fits' algebra, or the paper's printed "
                        "(38.67 C + 0.51)^6.0 (default: fits if a fit file is given, else paper)")
    c.add_argument("--gamma", type=float, default=TYPICAL_INTERFACIAL_TENSION,
                   help="water-oil interfacial tension for Ca* [N/m] (default 0.035, assumed)")
    c.add_argument("--d", type=float, default=PARTICLE_DIAMETER,
                   help="particle diameter for Ca* [m] (default 2e-3)")
    add_param_option(c)
    c.add_argument("--quiet", action="store_true", help="accepted for symmetry")
    add_figure_format_option(c)
    c.set_defaults(func=cmd_classify)

    k = sub.add_parser("capillary", help="modified capillary number Ca* of a case")
    k.add_argument("--gamma", type=float, default=TYPICAL_INTERFACIAL_TENSION,
                   help="water-oil interfacial tension [N/m] (default 0.035, assumed)")
    k.add_argument("--d", type=float, default=PARTICLE_DIAMETER,
                   help="particle diameter [m] (default 2e-3)")
    k.add_argument("--L", type=float, default=None, help="system size [m] (default 2 R)")
    add_param_option(k)
    k.add_argument("--quiet", action="store_true", help="accepted for symmetry")
    k.set_defaults(func=cmd_capillary)

