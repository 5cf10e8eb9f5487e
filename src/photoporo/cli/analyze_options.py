"""The options of ``photoporo analyze`` and the settings they build.

:func:`add_analyze_arguments` adds them to a parser (argparse only: the experiment package is
not imported while the parser is built, so the defaults shown are copies, asserted equal to the
dataclasses' in tests/experiment/test_exp_settings.py); :func:`analysis_settings` turns the
parsed options into an :class:`~photoporo.experiment.settings.AnalysisSettings` (one-line
errors naming the option).
"""

from __future__ import annotations

import argparse

from .options import nonnegative_int

#: RimSettings' defaults (what is kept by the disk detection)
RIM_DEFAULTS = {"min_rim_support": 0.5, "max_overlap": 0.2, "min_inside": 0.6,
                "rim_tolerance": 0.04, "radius_tolerance": 0.12, "hough_threshold": 0.2,
                "min_edge_percentile": 80.0, "downsample_d_px": 32.0}
_RIM_HELP = {
    "min_rim_support": "least fraction of rays whose rim point lies on the circle [-] "
                       "(lower keeps more disks)",
    "max_overlap": "largest interpenetration of two disks / sum of their radii [-]",
    "min_inside": "least fraction of a circle inside the frame [-]",
    "rim_tolerance": "rim point to circle distance that supports it / r [-]",
    "radius_tolerance": "radius range of a size class, r (1 +- tol) [-]",
    "hough_threshold": "least normalised Hough vote of a candidate [-]",
    "min_edge_percentile": "least rim step, as a percentile of the frame's gradient [%%]",
    "downsample_d_px": "smallest diameter after downsampling for the Hough stage [px]",
}
#: PegsSettings' defaults (PeGS's force image)
PEGS_DEFAULTS = {"force_channel": "green", "subtract_channel": "red", "subtract_weight": 0.5,
                 "contrast_limits": (0.01, 0.99), "saturation_gain": 1.0, "exposure_gain": 1.0,
                 "radius": "own"}
#: AnalysisSettings.max_step_d's default [-]
MAX_STEP_D = 0.5
RGB = ("red", "green", "blue")


def sign_value(text: str):
    """``--sign``: "auto", +1 or -1."""
    if text == "auto":
        return "auto"
    if text in ("+1", "1", "-1"):
        return float(text)
    msg = f"--sign = {text!r} is not valid; valid are auto, +1, -1."
    raise ValueError(msg)


def _limits(text: str | None):
    if text is None:
        return None
    try:
        lo, hi = (float(v) for v in text.split(","))
    except ValueError:
        msg = (f"--pegs-contrast-limits = {text!r} is not valid; give two quantiles LOW,HIGH "
               "with 0 <= LOW < HIGH <= 1.")
        raise ValueError(msg) from None
    return lo, hi


def add_analyze_arguments(a) -> None:
    """Every option of ``photoporo analyze``."""
    a.add_argument("frames", help="folder of frames, TIFF stack, video, or positions CSV")
    a.add_argument("--pixel-size-m", type=float, required=True, help="pixel size [m/px]")
    a.add_argument("--frame-rate-hz", type=float, required=True, help="frame rate [1/s]")
    a.add_argument("--particle-diameter-m", required=True, metavar="D[,D2,...]",
                   help="d [m], or the size classes of a polydisperse pack, e.g. "
                        "0.0103,0.0147")
    a.add_argument("--detector", default="auto",
                   choices=("auto", "template", "trackpy", "rim"),
                   help="particle detector (auto: chosen by the rim support of its features; "
                        "rim: circular Hough on an edge map)")
    a.add_argument("--packing-fraction", type=float, default=0.83,
                   help="expected packing fraction for the count check [-]")
    a.add_argument("--workers", type=int, default=1, help="frames located in parallel")
    a.add_argument("--centre", default=None, metavar="X_PX,Y_PX",
                   help="injection centre in pixels (x the column, y the row); default: found")
    a.add_argument("--centre-method", default="pack", choices=("pack", "displacement"))
    a.add_argument("--sampling-radius-m", type=float, default=None, help="r_s [m] (3 d)")
    t = a.add_argument_group("tracking")
    t.add_argument("--search-range-m", type=float, default=None,
                   help="largest motion between frames after prediction [m] "
                        "(default: estimated, 0.15-0.45 d)")
    t.add_argument("--memory", type=nonnegative_int, default=1,
                   help="frames a particle may be missed and keep its track (gaps flagged)")
    t.add_argument("--max-step-d", type=float, default=None,
                   help="a step between consecutive frames longer than this x d is flagged "
                        "and the displacements after it left out of the strain fits [-] "
                        f"(default {MAX_STEP_D:g})")
    a.add_argument("--channel", default="auto",
                   choices=("auto", "gray", "red", "green", "blue"),
                   help="brightfield channel (auto: the one whose rims are best supported; "
                        "gray below d = 40 px)")
    a.add_argument("--invert", action="store_true",
                   help="particles darker than background (with --detector auto, "
                   "the opposite polarity is tried too and taken if its features sit on rims "
                   "better; analysis.json's invert says which was used)")
    a.add_argument("--minmass", type=float, default=None, help="trackpy minmass")
    p = a.add_argument_group("photoelasticity")
    p.add_argument("--darkfield", default=None,
                   help="darkfield frames (registered; may be the brightfield frames)")
    p.add_argument("--darkfield-channel", default="blue",
                   choices=("red", "green", "blue", "gray"), help="photoelastic channel")
    p.add_argument("--imaging", default="auto", choices=("auto", "lightfield", "darkfield"),
                   help="fringes bright on dark (darkfield) or dark on bright (lightfield: "
                        "intensities complemented); auto: from the background, first frame")
    p.add_argument("--intensity-radius-fraction", type=float, default=0.7,
                   help="averaging disk radius / (d/2) for intensity and G2")
    p.add_argument("--pegs-force-channel", default=None, choices=RGB,
                   help="G2_pegs: channel carrying the fringes "
                        f"(default {PEGS_DEFAULTS['force_channel']})")
    p.add_argument("--pegs-subtract-channel", default=None, choices=(*RGB, "none"),
                   help="G2_pegs: channel subtracted "
                        f"(default {PEGS_DEFAULTS['subtract_channel']})")
    p.add_argument("--pegs-subtract-weight", type=float, default=None,
                   help="G2_pegs: weight of the subtracted channel [-] "
                        f"(default {PEGS_DEFAULTS['subtract_weight']:g})")
    p.add_argument("--pegs-contrast-limits", default=None, metavar="LOW,HIGH",
                   help="G2_pegs: quantiles stretched to 0 and 1 (imadjust) [-] (default "
                        "{:g},{:g})".format(*PEGS_DEFAULTS["contrast_limits"]))
    p.add_argument("--pegs-saturation-gain", type=float, default=None,
                   help="G2_pegs: factor on the HSV saturation before the complement [-] "
                        "(default 1; Gsq_Method's image_process 1.15)")
    p.add_argument("--pegs-exposure-gain", type=float, default=None,
                   help="G2_pegs: factor on the RGB values after it [-] (default 1; "
                        "Gsq_Method 1.2)")
    p.add_argument("--pegs-radius", default=None, choices=("own", "nominal"),
                   help="G2_pegs: radius r of each disk of summation (r - 1): own (each disk's "
                        "measured radius, at most the class's) or nominal (default "
                        f"{PEGS_DEFAULTS['radius']})")
    p.add_argument("--F-per-pa", dest="F_per_pa", type=float, default=None,
                   help="stress-optic coefficient F [counts/Pa]")
    p.add_argument("--sign", default="auto", help="sign of delta sigma': auto, +1 or -1")
    p.add_argument("--background-frame", type=int, default=None,
                   help="unloaded darkfield frame subtracted from all")
    a.add_argument("--bin-width-m", type=float, default=None, help="radial bin width [m]")
    a.add_argument("--cell-radius-m", type=float, default=None, help="outer bin radius [m]")
    a.add_argument("--snapshot-frames", default=None, help="frames to draw, e.g. 0,10,20")
    a.add_argument("--invasion", action="store_true", help="measure the invasion front")
    g = a.add_argument_group("disk detection thresholds (what is kept)")
    for name, text in _RIM_HELP.items():
        g.add_argument("--" + name.replace("_", "-"), type=float, default=None,
                       help=f"{text} (default {RIM_DEFAULTS[name]:g})")
    a.add_argument("--format", default="csv", choices=("csv", "parquet"))
    a.add_argument("--out", required=True, help="output folder")
    a.add_argument("--quiet", action="store_true", help="no progress bars or summary")


def _option_error(exc: ValueError, renames: dict) -> ValueError:
    """The settings' message with the field named as the option the user typed."""
    msg = str(exc)
    for field_name, option in renames.items():
        if msg.startswith(field_name + " = "):
            return ValueError(option + msg[len(field_name):])
    return exc


def analysis_settings(args: argparse.Namespace, *, centre_px=None, snapshot_frames=None):
    """The :class:`~photoporo.experiment.settings.AnalysisSettings` of parsed options."""
    from ..experiment.detection.rim import RimSettings
    from ..experiment.photoelastic.pegs import PegsSettings
    from ..experiment.settings import AnalysisSettings

    rim = {k: getattr(args, k) for k in RIM_DEFAULTS if getattr(args, k) is not None}
    pegs = {}
    if args.pegs_force_channel is not None:
        pegs["force_channel"] = args.pegs_force_channel
    if args.pegs_subtract_channel is not None:
        pegs["subtract_channel"] = (None if args.pegs_subtract_channel == "none"
                                    else args.pegs_subtract_channel)
    if args.pegs_subtract_weight is not None:
        pegs["subtract_weight"] = args.pegs_subtract_weight
    if args.pegs_contrast_limits is not None:
        pegs["contrast_limits"] = _limits(args.pegs_contrast_limits)
    for k in ("saturation_gain", "exposure_gain"):
        if getattr(args, "pegs_" + k) is not None:
            pegs[k] = getattr(args, "pegs_" + k)
    if args.pegs_radius is not None:
        pegs["radius"] = args.pegs_radius
    extra = {} if args.max_step_d is None else {"max_step_d": args.max_step_d}
    renames = {k: "--" + k.replace("_", "-") for k in (
        *RIM_DEFAULTS, "pixel_size_m", "frame_rate_hz", "particle_diameter_m",
        "sampling_radius_m", "search_range_m", "max_step_d", "packing_fraction", "workers",
        "intensity_radius_fraction", "bin_width_m", "cell_radius_m")}
    renames.update({k: "--pegs-" + k.replace("_", "-") for k in PEGS_DEFAULTS})
    renames.update({"F_per_pa": "--F-per-pa", "darkfield_background_frame":
                    "--background-frame", "snapshot_frames": "--snapshot-frames"})
    try:
        return AnalysisSettings(
            pixel_size_m=args.pixel_size_m, frame_rate_hz=args.frame_rate_hz,
            particle_diameter_m=args.particle_diameter_m, centre_px=centre_px,
            centre_method=args.centre_method, sampling_radius_m=args.sampling_radius_m,
            search_range_m=args.search_range_m, memory=args.memory, channel=args.channel,
            invert=args.invert, minmass=args.minmass, detector=args.detector,
            rim=RimSettings(**rim), darkfield_channel=args.darkfield_channel,
            intensity_radius_fraction=args.intensity_radius_fraction, imaging=args.imaging,
            pegs=PegsSettings(**pegs), F_per_pa=args.F_per_pa, sign=sign_value(args.sign),
            darkfield_background_frame=args.background_frame, bin_width_m=args.bin_width_m,
            cell_radius_m=args.cell_radius_m, packing_fraction=args.packing_fraction,
            invasion=args.invasion, snapshot_frames=snapshot_frames,
            workers=args.workers, quiet=args.quiet, **extra)
    except ValueError as exc:
        raise _option_error(exc, renames) from None
