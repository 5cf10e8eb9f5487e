"""One entry point for the analysis of an experiment: :func:`analyze_experiment`.

Brightfield frames (or positions) -> tracks -> displacements -> best-fit strain; optionally
darkfield frames -> intensity -> delta sigma' (per particle and per pixel) with its sign; the
invasion front; radial averages of everything. :func:`write_analysis` and :func:`read_analysis`
store it in a folder (CSV tables and a JSON description).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..parameters import check_positive as _check_positive
from .detection.locate import parse_diameters
from .detection.rim import RimSettings
from .frames import CHANNELS, FrameSequence
from .invasion import invasion_front
from .linking import estimate_search_range, frame_counts, track_gaps
from .photoelastic.chains import SIGN_CONFIDENCE_MIN
from .plausibility import PAPER_PACKING_FRACTION, check_features
from .radial import radial_average, radial_bin_edges
from .strain import best_fit_strain
from .stress_tables import photoelastic_tables
from .tracking import (
    displacements,
    find_centre,
    link_particles,
    locate_particles,
    read_positions,
)


@dataclass
class ExperimentAnalysis:
    """The tables of an analysed experiment.

    Attributes:
        particles: one row per particle and frame: the columns of :func:`displacements` and
            :func:`best_fit_strain`, plus (with darkfield frames) ``intensity`` [counts],
            ``chain_anisotropy`` [-], ``sign`` (+1/-1/0) and ``delta_sigma_eff_pa`` [Pa].
        radial: radial averages per frame of ``u_r_m``, ``eps_kk`` (and
            ``delta_sigma_eff_pa``) over the particles, binned on the current radius r_m
            (see :func:`radial_average` for the columns).
        stress_radial: per-pixel radial average of delta sigma' per darkfield frame: ``frame``,
            ``t_s``, ``r_m``, ``r_lo_m``, ``r_hi_m``, ``delta_sigma_eff_pa_mean``, ``_std``,
            ``_count``, ``intensity_mean`` (None without darkfield frames or F).
        invasion: :func:`invasion_front` table (None unless asked).
        meta: the settings (units in the keys).
        stress_fields: per-pixel delta sigma' [Pa] of a few snapshot frames (not written).
    """

    particles: pd.DataFrame
    radial: pd.DataFrame
    stress_radial: pd.DataFrame | None = None
    invasion: pd.DataFrame | None = None
    meta: dict = field(default_factory=dict)
    stress_fields: dict = field(default_factory=dict, repr=False)


def analyze_experiment(
    frames=None, *, pixel_size_m: float, frame_rate_hz: float, particle_diameter_m,
    positions=None, centre_px: tuple[float, float] | None = None, centre_method: str = "pack",
    sampling_radius_m: float | None = None, search_range_m: float | None = None,
    memory: int = 1, channel: str = "auto", invert: bool = False, minmass: float | None = None,
    detector: str = "auto", darkfield=None, darkfield_channel: str = "blue",
    intensity_radius_fraction: float = 0.7, F_per_pa: float | None = None, sign="auto",
    darkfield_background_frame: int | None = None, bin_width_m: float | None = None,
    cell_radius_m: float | None = None, packing_fraction: float = PAPER_PACKING_FRACTION,
    invasion: bool = False, snapshot_frames: list[int] | None = None, workers: int = 1,
    quiet: bool = True, rim: RimSettings | None = None,
) -> ExperimentAnalysis:
    """Analyse an experiment: particles, strain, photoelastic stress, radial averages.

    Args:
        frames: brightfield frames (folder, files, video, array); not needed with ``positions``.
        pixel_size_m: [m/px]. frame_rate_hz: [1/s].
        particle_diameter_m: d [m], or the size classes (sequence or "d1,d2") of a
            polydisperse pack; each particle gets its class in ``d_m``. r_s = 3 d and the bin
            width 2 d use the number-mean diameter.
        positions: a CSV path or DataFrame of positions a user already has (see
            :func:`read_positions`), used instead of locating particles in ``frames``.
        centre_px: injection centre (x_px, y_px) [px]; None finds it (``centre_method``).
        sampling_radius_m: r_s of the best-fit strain [m] (default 3 d).
        search_range_m: largest residual motion between frames after the prediction [m]
            (default: estimated from the data, :func:`estimate_search_range`).
        memory: frames a particle may be missed for and keep its identity (gaps flagged).
        channel, invert, minmass: brightfield settings (:func:`locate_particles`).
        detector: "auto", "template", "trackpy" or "rim" (:mod:`photoporo.experiment.locate`).
        rim: the keep/reject thresholds of the rim detector and of the overlap rule
            (:class:`~photoporo.experiment.detection.rim.RimSettings`).
        darkfield: darkfield frames, frame i registered with brightfield frame i (may be the
            same files as ``frames``: one RGB camera, fringes in ``darkfield_channel``).
        darkfield_channel: "red", "green", "blue" (the paper's) or "gray".
        intensity_radius_fraction: averaging disk radius / (d/2) of each particle, (0, 1].
        F_per_pa: stress-optic coefficient [counts/Pa]; without it only intensities are given.
        sign: ``"auto"`` (force-chain direction, left NaN where its confidence |a| is below
            ``SIGN_CONFIDENCE_MIN``), +1 or -1: the sign of delta sigma'.
        darkfield_background_frame: index of an unloaded darkfield frame subtracted from all.
        bin_width_m: radial bin width [m] (default 2 d).
        cell_radius_m: cell radius R [m]: outer radius of the bins (default: the farthest
            particle) and the plausibility checks of count and scale.
        packing_fraction: expected 2-D packing fraction for the count check [-].
        invasion: also measure the invasion front (RGB brightfield frames).
        snapshot_frames: frames whose per-pixel delta sigma' field is kept for figures.
        workers: frames located (and their stress analysed) in parallel, threads.
        quiet: no progress bars.
    """
    px = _check_positive("pixel_size_m", pixel_size_m, "m")
    rate = _check_positive("frame_rate_hz", frame_rate_hz, "Hz")
    if not (sign == "auto" if isinstance(sign, str) else sign in (1, -1, 1.0, -1.0)):
        msg = f"sign = {sign!r} is not valid; valid are 'auto', +1 or -1."
        raise ValueError(msg)
    if F_per_pa is not None:
        _check_positive("F_per_pa", F_per_pa, "counts/Pa")
    for name, ch, valid in (("channel", channel, ("auto", *CHANNELS)),
                            ("darkfield_channel", darkfield_channel, CHANNELS)):
        if ch not in valid:
            msg = f"{name} = {ch!r} is not valid; valid are {', '.join(valid)}."
            raise ValueError(msg)
    if not 0.0 < float(intensity_radius_fraction) <= 1.0:
        msg = (f"intensity_radius_fraction = {intensity_radius_fraction!r} is out of range; "
               "valid range is (0, 1].")
        raise ValueError(msg)
    classes = parse_diameters(particle_diameter_m)
    seq, info, feats, plaus = None, {}, None, {}
    if positions is not None:
        d = float(np.mean(classes))
        srange_px = (0.4 * d if search_range_m is None
                     else _check_positive("search_range_m", search_range_m, "m")) / px
        tracks = read_positions(positions, pixel_size_m=px, search_range_px=srange_px)
        if "d_m" not in tracks.columns:
            tracks["d_m"] = d
    else:
        if frames is None:
            msg = "frames = None and positions = None; give brightfield frames or positions."
            raise ValueError(msg)
        seq = FrameSequence.open(frames)
        shape = seq.check()
        feats = locate_particles(seq, particle_diameter_m=classes, pixel_size_m=px,
                                 channel=channel, invert=invert, minmass=minmass,
                                 detector=detector, workers=workers, quiet=quiet, info=info,
                                 rim=rim)
        d = float(feats["d_m"].mean())
        rs = RimSettings() if rim is None else rim
        plaus = check_features(feats, pixel_size_m=px, frame_shape=shape[:2],
                               cell_radius_m=cell_radius_m, packing_fraction=packing_fraction,
                               detector=info.get("detector"),
                               min_rim_support=rs.min_rim_support, max_overlap=rs.max_overlap)
        srange_px = (None if search_range_m is None
                     else _check_positive("search_range_m", search_range_m, "m") / px)
        if srange_px is None:
            srange_px = estimate_search_range(feats, particle_diameter_px=d / px)
        tracks = link_particles(feats, search_range_px=srange_px, memory=memory,
                                particle_diameter_px=d / px)
    d_px = d / px
    if centre_px is None and "x_px" in tracks.columns:
        shape_ = seq.check()[:2] if seq is not None else None
        centre_px = find_centre(tracks, method=centre_method, frame_shape=shape_)
    counts = frame_counts(feats if feats is not None else tracks, tracks)
    gaps = track_gaps(tracks)
    disp = displacements(tracks, centre_px=centre_px, pixel_size_m=px, frame_rate_hz=rate)
    disp = disp.merge(tracks[["particle", "frame", "d_m"]], on=["particle", "frame"],
                      how="left")
    disp["track_gap"] = disp["particle"].map(gaps).fillna(False).astype(bool)
    strain = best_fit_strain(disp, particle_diameter_m=d, sampling_radius_m=sampling_radius_m)
    particles = disp.merge(strain, on=["particle", "frame"], how="left")
    r_s = 3.0 * d if sampling_radius_m is None else float(sampling_radius_m)

    r_max = float(cell_radius_m) if cell_radius_m else float(particles["r_m"].max()) + 0.5 * d
    width = 2.0 * d if bin_width_m is None else _check_positive("bin_width_m", bin_width_m, "m")
    edges = radial_bin_edges(r_max_m=r_max, bin_width_m=width)
    columns = ["u_r_m", "eps_kk"]

    stress_radial, fields = None, {}
    if darkfield is not None:
        particles, stress_radial, fields = photoelastic_tables(
            darkfield, particles, centre_px=centre_px, pixel_size_m=px, frame_rate_hz=rate,
            particle_diameter_px=d_px, channel=darkfield_channel,
            radius_fraction=float(intensity_radius_fraction), F_per_pa=F_per_pa, sign=sign,
            background_frame=darkfield_background_frame, bin_edges_m=edges,
            snapshot_frames=snapshot_frames, workers=workers, quiet=quiet)
        if F_per_pa is not None:
            columns.append("delta_sigma_eff_pa")
        columns.append("G2")

    radial = radial_average(particles, columns, bin_edges_m=edges, r_column="r_m")
    inv = None
    if invasion:
        if seq is None:
            msg = "invasion = True needs brightfield frames, not positions."
            raise ValueError(msg)
        inv = invasion_front(seq, centre_px=centre_px, pixel_size_m=px, frame_rate_hz=rate,
                             particle_diameter_m=d, quiet=quiet)
    meta = {
        "pixel_size_m": px, "frame_rate_hz": rate, "particle_diameter_m": d,
        "size_classes_m": classes, "sampling_radius_m": r_s, "search_range_m": srange_px * px,
        "memory": int(memory),
        "centre_px": None if centre_px is None else [float(centre_px[0]), float(centre_px[1])],
        "n_frames": int(particles["frame"].nunique()),
        "n_particles": int(particles["particle"].nunique()),
        "n_reference": int(counts["linked"].iloc[0]) if len(counts) else 0,
        "frames": counts.to_dict(orient="records"),
        "tracks_with_gaps": int(gaps.sum()),
        "detector": info.get("detector"), "detector_quality": info.get("quality"),
        "channel": info.get("channel", channel),
        "rim_settings": dataclasses.asdict(RimSettings() if rim is None else rim),
        "plausibility": plaus, "warnings": list(plaus.get("warnings", [])),
        "bin_width_m": width, "cell_radius_m": r_max,
        "F_per_pa": None if F_per_pa is None else float(F_per_pa),
        "sign": sign if isinstance(sign, str) else float(sign),
        "sign_confidence_min": SIGN_CONFIDENCE_MIN,
        "darkfield": darkfield is not None, "darkfield_channel": darkfield_channel,
        "intensity_radius_fraction": float(intensity_radius_fraction),
    }
    lost = counts["lost"].max() if len(counts) else 0
    if lost:
        meta["warnings"].append(
            f"tracking: up to {int(lost)} of {meta['n_reference']} reference particles are "
            "not linked in some frame (see 'frames' in analysis.json).")
    return ExperimentAnalysis(particles=particles, radial=radial, stress_radial=stress_radial,
                              invasion=inv, meta=meta, stress_fields=fields)


TABLES = ("particles", "radial", "stress_radial", "invasion")


def _writer(fmt: str):
    from ..files import write_atomic, write_csv_atomic

    if fmt == "csv":
        return ".csv", write_csv_atomic
    if fmt == "parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            msg = "format = 'parquet' needs pyarrow, which is not installed; use format = 'csv'."
            raise ValueError(msg) from None
        return ".parquet", lambda df, path: write_atomic(
            path, lambda p: df.to_parquet(p, index=False))
    msg = f"format = {fmt!r} is not valid; valid formats are 'csv', 'parquet'."
    raise ValueError(msg)


def write_analysis(result: ExperimentAnalysis, out_dir: str | Path, *, fmt: str = "csv"
                   ) -> dict[str, Path]:
    """Write the tables (``particles``, ``radial``, ``stress_radial``, ``invasion``) and
    ``analysis.json`` (the settings and the table files) into ``out_dir``, atomically."""
    from ..files import write_json_atomic

    suffix, write = _writer(fmt)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {}
    for name in TABLES:
        df = getattr(result, name)
        if df is not None:
            paths[name] = out / f"{name}{suffix}"
            write(df, paths[name])
    write_json_atomic(out / "analysis.json", {**result.meta, "tables": {
        k: p.name for k, p in paths.items()}})
    return paths


def read_analysis(out_dir: str | Path) -> ExperimentAnalysis:
    """Read a folder written by :func:`write_analysis` (or ``photoporo analyze``)."""
    folder = Path(out_dir)
    meta_path = folder / "analysis.json"
    if not meta_path.is_file():
        msg = (f"analysis = '{folder}' has no analysis.json; give the --out folder of "
               "photoporo analyze.")
        raise ValueError(msg)
    meta = json.loads(meta_path.read_text())
    tables = {}
    for name, fname in meta.get("tables", {}).items():
        path = folder / fname
        tables[name] = pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
    if "particles" not in tables:
        msg = f"analysis = '{folder}' has no particles table; rerun photoporo analyze."
        raise ValueError(msg)
    return ExperimentAnalysis(particles=tables["particles"],
                              radial=tables.get("radial", pd.DataFrame()),
                              stress_radial=tables.get("stress_radial"),
                              invasion=tables.get("invasion"),
                              meta={k: v for k, v in meta.items() if k != "tables"})
