"""Commands ``photoporo analyze``, ``calibrate`` and ``compare``: the analysis of experiments.

Thin: parse, call :mod:`photoporo.experiment` (tracking, strain, photoelasticity, comparison),
write files atomically. The experiment package (trackpy, scikit-image, pandas) is imported inside
the commands, never while the parser is built. Bad input raises :class:`ValueError` with a
one-line message; :func:`photoporo.cli.main` prints it and exits with code 2.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..figures import add_figure_format_option, figure_format, save_figure
from ..files import staged_outputs, write_csv_atomic, write_json_atomic
from .options import check_csv, nonnegative_int, output_folder, run_file_argument


def _pair(name: str, text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        msg = f"{name} = {text!r} is not valid; give two numbers X_PX,Y_PX (column,row)."
        raise ValueError(msg) from None
    return x, y


def _ints(name: str, text: str | None) -> list[int] | None:
    if text is None:
        return None
    try:
        return [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        msg = f"{name} = {text!r} is not valid; give comma-separated frame numbers."
        raise ValueError(msg) from None


def _check_frames(name: str, frames: list[int], valid) -> None:
    valid = sorted(int(f) for f in valid)
    bad = [f for f in frames if f not in set(valid)]
    if bad:
        span = f"{valid[0]}..{valid[-1]}" if valid else "none"
        msg = f"{name} = {bad} are not frames of the set; valid frames are {span}."
        raise ValueError(msg)


def _sign(text: str):
    if text == "auto":
        return "auto"
    if text in ("+1", "1", "-1"):
        return float(text)
    msg = f"--sign = {text!r} is not valid; valid are auto, +1, -1."
    raise ValueError(msg)


def _save(args: argparse.Namespace, fig, path: Path) -> None:
    save_figure(fig, path, fmt=figure_format(args))


# ---- analyze ---------------------------------------------------------------------------------
def run_analyze(args: argparse.Namespace) -> int:
    """``photoporo analyze``: tables and figures of an experiment."""
    from ..experiment.analysis import analyze_experiment, write_analysis
    from ..experiment.frames import FrameSequence
    from ..experiment.plotting import (
        plot_image_fields,
        plot_invasion,
        plot_particle_field,
        plot_radial_comparison,
        snapshot_frames,
    )

    out = output_folder(args.out)
    src = Path(args.frames)
    is_csv = src.suffix.lower() == ".csv"
    if is_csv and not src.is_file():
        msg = f"frames = '{src}' does not exist; give a folder of frames or a positions CSV."
        raise ValueError(msg)
    if is_csv:
        check_csv(src, "frames", scan_values=False)
    centre = _pair("--centre", args.centre)
    snaps = _ints("--snapshot-frames", args.snapshot_frames)
    if snaps is not None and not is_csv and src.exists():
        _check_frames("--snapshot-frames", snaps, range(len(FrameSequence.open(src))))
    field_snaps = snaps
    if field_snaps is None and args.darkfield is not None and args.F_per_pa is not None:
        field_snaps = snapshot_frames(range(len(FrameSequence.open(args.darkfield))))
    res = analyze_experiment(
        None if is_csv else src, positions=src if is_csv else None,
        pixel_size_m=args.pixel_size_m, frame_rate_hz=args.frame_rate_hz,
        particle_diameter_m=args.particle_diameter_m, centre_px=centre,
        detector=args.detector, darkfield_channel=args.darkfield_channel,
        intensity_radius_fraction=args.intensity_radius_fraction,
        packing_fraction=args.packing_fraction, workers=args.workers,
        centre_method=args.centre_method, sampling_radius_m=args.sampling_radius_m,
        search_range_m=args.search_range_m, memory=args.memory, channel=args.channel,
        invert=args.invert, minmass=args.minmass, darkfield=args.darkfield,
        F_per_pa=args.F_per_pa, sign=_sign(args.sign),
        darkfield_background_frame=args.background_frame, bin_width_m=args.bin_width_m,
        cell_radius_m=args.cell_radius_m, invasion=args.invasion,
        snapshot_frames=field_snaps, quiet=args.quiet,
    )
    with staged_outputs(out) as stage:  # the tables and figures, or nothing
        write_analysis(res, stage, fmt=args.format)
        p = res.particles
        if snaps is not None:
            _check_frames("--snapshot-frames", snaps, p["frame"].unique())
        frames = snapshot_frames(p["frame"].unique()) if snaps is None else snaps
        R = res.meta["cell_radius_m"]
        _save(args, plot_particle_field(p, "u_r_m", frames=frames, R_m=R),
              stage / "fig5a_u_r_field.png")
        _save(args, plot_particle_field(p, "eps_kk", frames=frames, R_m=R),
              stage / "fig6a_eps_kk_field.png")
        _save(args, plot_radial_comparison(p, "u_r_m", frames=frames, R_m=R,
                                           profile=res.radial), stage / "fig5b_u_r_radial.png")
        _save(args, plot_radial_comparison(p, "eps_kk", frames=frames, R_m=R,
                                           profile=res.radial), stage / "fig6b_eps_kk_radial.png")
        if "delta_sigma_eff_pa" in p.columns:
            _save(args, plot_particle_field(p, "delta_sigma_eff_pa", frames=frames, R_m=R),
                  stage / "fig8a_delta_sigma_particles.png")
            _save(args, plot_radial_comparison(p, "delta_sigma_eff_pa", frames=frames, R_m=R,
                                               profile=res.stress_radial),
                  stage / "fig8b_delta_sigma_radial.png")
        if res.stress_fields:
            times = {f: f / res.meta["frame_rate_hz"] for f in res.stress_fields}
            _save(args, plot_image_fields(res.stress_fields,
                                          pixel_size_m=res.meta["pixel_size_m"],
                                          centre_px=tuple(res.meta["centre_px"]),
                                          label=r"$\delta\sigma'$ [kPa]", scale=1e-3,
                                          times_s=times),
                  stage / "fig8a_delta_sigma_field.png")
        if res.invasion is not None:
            _save(args, plot_invasion(res.invasion), stage / "fig_invasion.png")
    _report(res.meta, out, quiet=args.quiet)
    return 0


def _report(meta: dict, out: Path, *, quiet: bool) -> None:
    """Per-frame located/linked/lost counts and the plausibility warnings (stderr)."""
    import sys

    for w in meta.get("warnings", []):
        print(f"warning: {w}", file=sys.stderr)
    if quiet:
        return
    rows = meta.get("frames", [])
    if rows:
        print("frame  located  linked  lost  new")
        show = rows if len(rows) <= 12 else rows[:5] + [None] + rows[-5:]
        for r in show:
            if r is None:
                print("  ...")
                continue
            print(f"{r['frame']:>5} {r['located']:>8} {r['linked']:>7} {r['lost']:>5} "
                  f"{r['new']:>4}")
    print(f"tracked {meta['n_reference']} reference particles ({meta['n_particles']} tracks, "
          f"{meta.get('tracks_with_gaps', 0)} with gaps) over {meta['n_frames']} frames"
          f"{'; detector ' + meta['detector'] if meta.get('detector') else ''}; wrote {out}")


# ---- calibrate -------------------------------------------------------------------------------
def run_calibrate(args: argparse.Namespace) -> int:
    """``photoporo calibrate``: F from calibration frames and a table of pressures and radii."""
    import pandas as pd

    from ..experiment.frames import FrameSequence, select_channel
    from ..experiment.photoelastic import calibrate_from_frames

    out = output_folder(args.out)
    table_path = Path(args.table)
    if not table_path.is_file():
        msg = (f"--table = '{table_path}' does not exist; give a CSV with columns frame, "
               "P_inj_pa, r_inner_m.")
        raise ValueError(msg)
    check_csv(table_path, "--table", numeric=("frame", "P_inj_pa", "r_inner_m"))
    try:
        table = pd.read_csv(table_path)
    except (pd.errors.ParserError, UnicodeDecodeError, pd.errors.EmptyDataError):
        msg = f"--table = '{table_path}' is not a readable CSV; give frame, P_inj_pa, r_inner_m."
        raise ValueError(msg) from None
    seq = FrameSequence.open(args.frames)
    seq.check()
    shape = seq[0].shape
    centre = _pair("--centre", args.centre) or ((shape[1] - 1) / 2.0, (shape[0] - 1) / 2.0)
    background = None
    if args.background_frame is not None:
        if not 0 <= args.background_frame < len(seq):
            msg = (f"--background-frame = {args.background_frame} is out of range; valid range "
                   f"is [0, {len(seq) - 1}].")
            raise ValueError(msg)
        background = select_channel(seq[args.background_frame], args.channel)
    for name in ("pixel_size_m", "R_m", "K_pa", "bin_width_m"):
        v = getattr(args, name)
        if not v > 0:
            msg = f"--{name.replace('_', '-')} = {v!r} is out of range; valid range is (0, inf)."
            raise ValueError(msg)
    cal = calibrate_from_frames(seq, table, centre_px=centre, pixel_size_m=args.pixel_size_m,
                                R_m=args.R_m, K_pa=args.K_pa, nu=args.nu,
                                bin_width_m=args.bin_width_m, background=background,
                                intercept=args.intercept, channel=args.channel,
                                measure=args.measure, quiet=args.quiet)
    with staged_outputs(out) as stage:  # every file, or none
        _write_calibration(args, cal, centre, stage)
    if not args.quiet:
        unit = "counts/Pa" if args.measure == "intensity" else "counts^2/px^2/Pa"
        print(f"F = {cal.F_per_pa:.6g} +- {cal.F_std_per_pa:.2g} {unit} "
              f"({100 * cal.confidence:.0f}% CI [{cal.ci_low_per_pa:.6g}, "
              f"{cal.ci_high_per_pa:.6g}]); wrote {out}")
    return 0


def _write_calibration(args: argparse.Namespace, cal, centre, stage: Path) -> None:
    from ..experiment.plotting import plot_calibration

    write_json_atomic(stage / "calibration.json", {
        **cal.to_dict(), "measure": args.measure, "channel": args.channel,
        "centre_px": list(centre), "pixel_size_m": args.pixel_size_m,
        "R_m": args.R_m, "K_pa": args.K_pa, "nu": args.nu, "bin_width_m": args.bin_width_m})
    write_csv_atomic(cal.profiles, stage / "calibration_profiles.csv")
    _save(args, plot_calibration(cal), stage / "fig7_calibration.png")


# ---- compare ---------------------------------------------------------------------------------
def run_compare(args: argparse.Namespace) -> int:
    """``photoporo compare``: experiment particles (dots) against the model (dashed)."""
    from ..experiment.analysis import read_analysis
    from ..experiment.compare import (
        check_geometry,
        model_profiles,
        rescale_profiles,
        run_radius,
    )
    from ..experiment.plotting import plot_radial_comparison, snapshot_frames
    from ..results import open_run_file

    out = output_folder(args.out)
    res = read_analysis(args.analysis)
    run = run_file_argument(args.run, "run")
    ds = open_run_file(run)  # one-line errors; checked against its folder's manifest
    if args.rescale and args.allow_geometry_mismatch:
        msg = "--rescale and --allow-geometry-mismatch exclude each other; give one."
        raise ValueError(msg)
    if not (args.rescale or args.allow_geometry_mismatch):
        check_geometry(ds, res.meta)
    p = res.particles
    frames = _ints("--frames", args.frames) or snapshot_frames(p["frame"].unique())
    known = set(p["frame"].unique())
    bad = [f for f in frames if f not in known]
    if bad:
        msg = f"--frames = {bad} are not in the analysis; valid frames are 0..{max(known)}."
        raise ValueError(msg)
    times = p.drop_duplicates("frame").set_index("frame")["t_s"]
    model = model_profiles(ds, {f: float(times[f]) for f in frames},
                           time_offset_s=args.time_offset_s)
    frames = [f for f in frames if f in set(model["frame"])]
    R = run_radius(ds, default=res.meta.get("cell_radius_m"))
    if args.rescale:
        R_exp = res.meta.get("cell_radius_m")
        if R_exp is None:
            msg = "--rescale needs the experiment's cell_radius_m; rerun analyze with it."
            raise ValueError(msg)
        model = rescale_profiles(model, float(R_exp) / R)
        R = float(R_exp)
    with staged_outputs(out) as stage:  # every file, or none
        write_csv_atomic(model, stage / "model_profiles.csv")
        _save(args, plot_radial_comparison(p, "u_r_m", frames=frames, R_m=R, model=model),
              stage / "fig5b_u_r_compare.png")
        _save(args, plot_radial_comparison(p, "eps_kk", frames=frames, R_m=R, model=model),
              stage / "fig6b_eps_kk_compare.png")
        if "delta_sigma_eff_pa" in p.columns:
            _save(args, plot_radial_comparison(p, "delta_sigma_eff_pa", frames=frames, R_m=R,
                                               model=model, profile=res.stress_radial),
                  stage / "fig8b_delta_sigma_compare.png")
    if not args.quiet:
        print(f"compared {len(frames)} frames with {run}; wrote {out}")
    return 0


# ---- parser ----------------------------------------------------------------------------------
def add_commands(subparsers) -> None:
    """Add ``analyze``, ``calibrate`` and ``compare`` to an argparse subparsers object."""
    from ..parameters import Parameters  # numpy only: cheap

    par = Parameters()
    a = subparsers.add_parser(
        "analyze", help="track particles, strain, photoelastic stress of an experiment",
        description="Locate and link particles in brightfield FRAMES (a folder of TIFF/PNG "
                    "frames, a multi-page TIFF, a video, or a CSV of positions), compute "
                    "displacements, best-fit strain (r_s = 3 d) and, with --darkfield and "
                    "--F-per-pa, delta sigma'; write tables and figures to --out.")
    a.add_argument("frames", help="folder of frames, TIFF stack, video, or positions CSV")
    a.add_argument("--pixel-size-m", type=float, required=True, help="pixel size [m/px]")
    a.add_argument("--frame-rate-hz", type=float, required=True, help="frame rate [1/s]")
    a.add_argument("--particle-diameter-m", required=True, metavar="D[,D2,...]",
                   help="d [m], or the size classes of a polydisperse pack, e.g. "
                        "0.0103,0.0147")
    a.add_argument("--detector", default="auto", choices=("auto", "template", "trackpy"),
                   help="particle detector (auto: chosen by a quality score)")
    a.add_argument("--packing-fraction", type=float, default=0.83,
                   help="expected packing fraction for the count check [-]")
    a.add_argument("--workers", type=int, default=1, help="frames located in parallel")
    a.add_argument("--centre", default=None, metavar="X_PX,Y_PX",
                   help="injection centre in pixels (x the column, y the row); default: found")
    a.add_argument("--centre-method", default="pack", choices=("pack", "displacement"))
    a.add_argument("--sampling-radius-m", type=float, default=None, help="r_s [m] (3 d)")
    a.add_argument("--search-range-m", type=float, default=None,
                   help="largest motion between frames after prediction [m] "
                        "(default: estimated)")
    a.add_argument("--memory", type=nonnegative_int, default=1,
                   help="frames a particle may be missed and keep its track (gaps flagged)")
    a.add_argument("--channel", default="gray", choices=("gray", "red", "green", "blue"))
    a.add_argument("--invert", action="store_true", help="particles darker than background")
    a.add_argument("--minmass", type=float, default=None, help="trackpy minmass")
    a.add_argument("--darkfield", default=None,
                   help="darkfield frames (registered; may be the brightfield frames)")
    a.add_argument("--darkfield-channel", default="blue",
                   choices=("red", "green", "blue", "gray"), help="photoelastic channel")
    a.add_argument("--intensity-radius-fraction", type=float, default=0.7,
                   help="averaging disk radius / (d/2) for intensity and G2")
    a.add_argument("--F-per-pa", dest="F_per_pa", type=float, default=None,
                   help="stress-optic coefficient F [counts/Pa]")
    a.add_argument("--sign", default="auto", help="sign of delta sigma': auto, +1 or -1")
    a.add_argument("--background-frame", type=int, default=None,
                   help="unloaded darkfield frame subtracted from all")
    a.add_argument("--bin-width-m", type=float, default=None, help="radial bin width [m]")
    a.add_argument("--cell-radius-m", type=float, default=None, help="outer bin radius [m]")
    a.add_argument("--snapshot-frames", default=None, help="frames to draw, e.g. 0,10,20")
    a.add_argument("--invasion", action="store_true", help="measure the invasion front")
    a.add_argument("--format", default="csv", choices=("csv", "parquet"))
    a.add_argument("--out", required=True, help="output folder")
    a.add_argument("--quiet", action="store_true", help="no progress bars or summary")
    add_figure_format_option(a)
    a.set_defaults(func=run_analyze)

    c = subparsers.add_parser(
        "calibrate", help="calibrate F of I = F delta sigma' (appendix, Fig. 7)",
        description="Fit F from darkfield calibration FRAMES (blue channel) and a --table CSV "
                    "(frame, P_inj_pa, r_inner_m) against the drained pressurised cylinder.")
    c.add_argument("frames", help="darkfield calibration frames")
    c.add_argument("--table", required=True, help="CSV: frame, P_inj_pa [Pa], r_inner_m [m]")
    c.add_argument("--pixel-size-m", type=float, required=True, help="pixel size [m/px]")
    c.add_argument("--centre", default=None, metavar="X_PX,Y_PX",
                   help="cell centre in pixels; default: the frame's centre")
    c.add_argument("--R-m", dest="R_m", type=float, default=par.R, help="outer radius R [m]")
    c.add_argument("--K-pa", dest="K_pa", type=float, default=par.K, help="bulk modulus [Pa]")
    c.add_argument("--nu", type=float, default=par.nu, help="Poisson ratio [-]")
    c.add_argument("--bin-width-m", type=float, default=1.0e-3, help="radial bin [m]")
    c.add_argument("--background-frame", type=int, default=None,
                   help="unloaded frame subtracted from all")
    c.add_argument("--intercept", action="store_true", help="also fit an intensity offset")
    c.add_argument("--measure", default="intensity", choices=("intensity", "G2"),
                   help="photoelastic measure calibrated: mean intensity or G2")
    c.add_argument("--channel", default="blue", choices=("red", "green", "blue", "gray"),
                   help="photoelastic channel")
    c.add_argument("--out", required=True, help="output folder")
    c.add_argument("--quiet", action="store_true", help="no progress bars or summary")
    add_figure_format_option(c)
    c.set_defaults(func=run_calibrate)

    m = subparsers.add_parser(
        "compare", help="experiment against model (Figs. 5b, 6b, 8b)",
        description="Draw the particles' u_r, eps_kk and delta sigma' (dots) of an analysis "
                    "folder against the model run.nc (dashed) at matching times.")
    m.add_argument("analysis", help="--out folder of photoporo analyze")
    m.add_argument("run", help="model run.nc, or the results folder holding it")
    m.add_argument("--rescale", action="store_true",
                   help="scale the model's r and u_r to the experiment's cell radius")
    m.add_argument("--allow-geometry-mismatch", action="store_true",
                   help="compare although the cell radii differ by more than 10 %%")
    m.add_argument("--frames", default=None, help="frames to draw, e.g. 0,10,20")
    m.add_argument("--time-offset-s", type=float, default=0.0,
                   help="model time = experiment time + offset [s]")
    m.add_argument("--out", required=True, help="output folder")
    m.add_argument("--quiet", action="store_true", help="no summary")
    add_figure_format_option(m)
    m.set_defaults(func=run_compare)
