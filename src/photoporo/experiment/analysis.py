"""One entry point for the analysis of an experiment: :func:`analyze_experiment`.

Brightfield frames (or positions) -> tracks -> displacements -> best-fit strain; optionally
darkfield frames -> intensity -> delta sigma' (per particle and per pixel) with its sign; the
invasion front; radial averages of everything. Every choice is a field of
:class:`~photoporo.experiment.settings.AnalysisSettings`; the work is done by small stage
functions (locate and link, kinematics and strain, photoelasticity, radial averages, the
description). :func:`write_analysis` and :func:`read_analysis` store it in a folder (CSV tables
and a JSON description).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from .detection.locate import locate_particles
from .frames import FrameSequence
from .invasion import invasion_front
from .kinematics import displacements, find_centre
from .link_quality import link_failures, link_summary, link_warnings, track_steps
from .linking import (
    estimate_search_range,
    frame_counts,
    link_particles,
    read_positions,
    track_gaps,
)
from .photoelastic.chains import SIGN_CONFIDENCE_MIN
from .plausibility import check_features
from .radial import radial_average, radial_bin_edges
from .settings import AnalysisSettings
from .strain import best_fit_strain
from .stress_tables import photoelastic_tables


@dataclass
class ExperimentAnalysis:
    """The tables of an analysed experiment.

    Attributes:
        particles: one row per particle and frame: the columns of :func:`displacements` and
            :func:`best_fit_strain`, ``d_m``, ``track_gap``, ``step_px``, ``step_d``,
            ``step_flagged``, ``after_flagged_step`` (see
            :func:`~photoporo.experiment.link_quality.track_steps`; rows after a flagged step
            have no strain and are no neighbour in the fits), plus (with darkfield frames)
            ``intensity`` [counts], ``G2``, ``G2_pegs``, ``imaging``, ``chain_anisotropy``
            [-], ``sign`` (+1/-1/0) and ``delta_sigma_eff_pa`` [Pa].
        radial: radial averages per frame of ``u_r_m``, ``eps_kk`` (and
            ``delta_sigma_eff_pa``) over the particles, binned on the current radius r_m
            (see :func:`radial_average` for the columns).
        stress_radial: per-pixel radial average of delta sigma' per darkfield frame: ``frame``,
            ``t_s``, ``r_m``, ``r_lo_m``, ``r_hi_m``, ``delta_sigma_eff_pa_mean``, ``_std``,
            ``_count``, ``intensity_mean`` (None without darkfield frames or F).
        invasion: :func:`invasion_front` table (None unless asked).
        tracks: every feature found, in every frame where it was found, with its track id
            ``particle`` and its step (:func:`~.link_quality.track_steps`), including tracks
            that start after the reference frame (not in ``particles``).
        link_failures: every feature whose track does not continue into the next frame, and
            why (:func:`~.link_quality.link_failures`).
        meta: the settings (units in the keys) and what was found.
        stress_fields: per-pixel delta sigma' [Pa] of a few snapshot frames (not written).
    """

    particles: pd.DataFrame
    radial: pd.DataFrame
    stress_radial: pd.DataFrame | None = None
    invasion: pd.DataFrame | None = None
    tracks: pd.DataFrame | None = None
    link_failures: pd.DataFrame | None = None
    meta: dict = field(default_factory=dict)
    stress_fields: dict = field(default_factory=dict, repr=False)


@dataclass
class _Tracked:
    """What the locate-and-link stage hands on."""

    seq: FrameSequence | None
    features: pd.DataFrame | None
    tracks: pd.DataFrame
    d_m: float
    search_range_px: float
    info: dict
    plausibility: dict


def analyze_experiment(frames=None, settings: AnalysisSettings | None = None, *,
                       positions=None, darkfield=None, **kwargs) -> ExperimentAnalysis:
    """Analyse an experiment: particles, strain, photoelastic stress, radial averages.

    Args:
        frames: brightfield frames (folder, files, video, array); not needed with ``positions``.
        settings: an :class:`~photoporo.experiment.settings.AnalysisSettings`; or give its
            fields as keyword arguments instead (``pixel_size_m=..., frame_rate_hz=...,
            particle_diameter_m=...``, then any other), not both.
        positions: a CSV path or DataFrame of positions a user already has (see
            :func:`read_positions`), used instead of locating particles in ``frames``.
        darkfield: darkfield frames, frame i registered with brightfield frame i (may be the
            same files as ``frames``: one RGB camera, fringes in ``darkfield_channel``).
    """
    if settings is None:
        settings = AnalysisSettings(**kwargs)
    elif kwargs:
        msg = (f"settings and keyword arguments ({', '.join(kwargs)}) given together; put "
               "them in the settings (dataclasses.replace).")
        raise ValueError(msg)
    elif not isinstance(settings, AnalysisSettings):
        msg = f"settings = {settings!r} is not valid; give an AnalysisSettings."
        raise ValueError(msg)
    s = settings
    tr = _locate_and_link(frames, positions, s)
    centre = s.centre_px
    if centre is None and "x_px" in tr.tracks.columns:
        shape = tr.seq.check()[:2] if tr.seq is not None else None
        centre = find_centre(tr.tracks, method=s.centre_method, frame_shape=shape)
    steps = _steps(tr, s)
    particles = _kinematics_and_strain(tr, steps, centre, s)
    failures = (link_failures(tr.tracks, search_range_px=tr.search_range_px,
                              particle_diameter_px=tr.d_m / s.pixel_size_m)
                if "x_px" in tr.tracks.columns else None)
    r_max = (s.cell_radius_m if s.cell_radius_m
             else float(particles["r_m"].max()) + 0.5 * tr.d_m)
    width = 2.0 * tr.d_m if s.bin_width_m is None else s.bin_width_m
    edges = radial_bin_edges(r_max_m=r_max, bin_width_m=width)
    stress_radial, fields, columns = None, {}, ["u_r_m", "eps_kk"]
    if darkfield is not None:
        particles, stress_radial, fields = _photoelastic(darkfield, particles, centre, edges,
                                                         tr.d_m, s)
        columns += ["delta_sigma_eff_pa"] if s.F_per_pa is not None else []
        columns.append("G2")
    radial = radial_average(particles, columns, bin_edges_m=edges, r_column="r_m")
    inv = None
    if s.invasion:
        if tr.seq is None:
            msg = "invasion = True needs brightfield frames, not positions."
            raise ValueError(msg)
        inv = invasion_front(tr.seq, centre_px=centre, pixel_size_m=s.pixel_size_m,
                             frame_rate_hz=s.frame_rate_hz, particle_diameter_m=tr.d_m,
                             cell_radius_m=s.cell_radius_m, quiet=s.quiet)
    meta = _describe(tr, steps, failures, particles, centre, r_max, width, darkfield, s)
    return ExperimentAnalysis(particles=particles, radial=radial, stress_radial=stress_radial,
                              invasion=inv, tracks=steps, link_failures=failures, meta=meta,
                              stress_fields=fields)


def _locate_and_link(frames, positions, s: AnalysisSettings) -> _Tracked:
    """Positions a user has (linked if need be), or located and linked brightfield frames."""
    px = s.pixel_size_m
    if positions is not None:
        d = s.mean_diameter_m
        srange_px = (0.4 * d if s.search_range_m is None else s.search_range_m) / px
        tracks = read_positions(positions, pixel_size_m=px, search_range_px=srange_px,
                                memory=s.memory, particle_diameter_px=d / px)
        if "d_m" not in tracks.columns:
            tracks["d_m"] = d
        return _Tracked(None, None, tracks, d, srange_px, {}, {})
    if frames is None:
        msg = "frames = None and positions = None; give brightfield frames or positions."
        raise ValueError(msg)
    seq = FrameSequence.open(frames)
    shape = seq.check()
    info: dict = {}
    feats = locate_particles(seq, particle_diameter_m=list(s.particle_diameter_m),
                             pixel_size_m=px, channel=s.channel, invert=s.invert,
                             minmass=s.minmass, detector=s.detector, workers=s.workers,
                             quiet=s.quiet, info=info, rim=s.rim)
    d = float(feats["d_m"].mean())
    plaus = check_features(feats, pixel_size_m=px, frame_shape=shape[:2],
                           cell_radius_m=s.cell_radius_m, packing_fraction=s.packing_fraction,
                           detector=info.get("detector"),
                           min_rim_support=s.rim.min_rim_support,
                           max_overlap=s.rim.max_overlap)
    srange_px = (estimate_search_range(feats, particle_diameter_px=d / px)
                 if s.search_range_m is None else s.search_range_m / px)
    tracks = link_particles(feats, search_range_px=srange_px, memory=s.memory,
                            particle_diameter_px=d / px)
    return _Tracked(seq, feats, tracks, d, srange_px, info, plaus)


def _steps(tr: _Tracked, s: AnalysisSettings) -> pd.DataFrame:
    """Every feature with its step and flags (metric positions: no steps, nothing flagged)."""
    if "x_px" not in tr.tracks.columns:
        out = tr.tracks.copy()
        out["step_flagged"] = False
        out["after_flagged_step"] = False
        return out
    return track_steps(tr.tracks, particle_diameter_px=tr.d_m / s.pixel_size_m,
                       max_step_d=s.max_step_d, pixel_size_m=s.pixel_size_m)


def _kinematics_and_strain(tr: _Tracked, steps: pd.DataFrame, centre, s: AnalysisSettings
                           ) -> pd.DataFrame:
    """Displacements from the reference frame, gap and step flags, best-fit strain; the rows
    after a flagged step are left out of the fits (no strain, no neighbour)."""
    disp = displacements(tr.tracks, centre_px=centre, pixel_size_m=s.pixel_size_m,
                         frame_rate_hz=s.frame_rate_hz)
    keep = ["particle", "frame", "d_m"] + [c for c in ("step_px", "step_d", "step_flagged",
                                                      "after_flagged_step")
                                           if c in steps.columns]
    disp = disp.merge(steps[keep], on=["particle", "frame"], how="left")
    disp["track_gap"] = disp["particle"].map(track_gaps(tr.tracks)).fillna(False).astype(bool)
    disp["after_flagged_step"] = disp["after_flagged_step"].fillna(False).astype(bool)
    strain = best_fit_strain(disp[~disp["after_flagged_step"]], particle_diameter_m=tr.d_m,
                             sampling_radius_m=s.sampling_radius_m)
    return disp.merge(strain, on=["particle", "frame"], how="left")


def _photoelastic(darkfield, particles, centre, edges, d_m, s: AnalysisSettings):
    return photoelastic_tables(
        darkfield, particles, centre_px=centre, pixel_size_m=s.pixel_size_m,
        frame_rate_hz=s.frame_rate_hz, particle_diameter_px=d_m / s.pixel_size_m,
        channel=s.darkfield_channel, radius_fraction=s.intensity_radius_fraction,
        F_per_pa=s.F_per_pa, sign=s.sign, background_frame=s.darkfield_background_frame,
        bin_edges_m=edges, snapshot_frames=s.snapshot_frames, workers=s.workers,
        quiet=s.quiet, imaging=s.imaging, pegs=s.pegs)


def _describe(tr: _Tracked, steps, failures, particles, centre, r_max, width, darkfield,
              s: AnalysisSettings) -> dict:
    """analysis.json: the settings, what was found, and the warnings."""
    counts = frame_counts(tr.features if tr.features is not None else tr.tracks, tr.tracks)
    gaps = track_gaps(tr.tracks)
    links = (link_summary(tr.tracks, failures, steps) if failures is not None else {})
    meta = {
        "settings": s.to_dict(),
        "pixel_size_m": s.pixel_size_m, "frame_rate_hz": s.frame_rate_hz,
        "particle_diameter_m": tr.d_m, "size_classes_m": list(s.particle_diameter_m),
        "sampling_radius_m": 3.0 * tr.d_m if s.sampling_radius_m is None
        else s.sampling_radius_m,
        "search_range_m": tr.search_range_px * s.pixel_size_m, "memory": s.memory,
        "max_step_d": s.max_step_d,
        "centre_px": None if centre is None else [float(centre[0]), float(centre[1])],
        "n_frames": int(particles["frame"].nunique()),
        "n_particles": int(particles["particle"].nunique()),
        "n_reference": int(counts["linked"].iloc[0]) if len(counts) else 0,
        "frames": counts.to_dict(orient="records"),
        "tracks_with_gaps": int(gaps.sum()), "links": links,
        "detector": tr.info.get("detector"), "detector_quality": tr.info.get("quality"),
        "invert": tr.info.get("invert", s.invert),
        "channel": tr.info.get("channel", s.channel),
        "plausibility": tr.plausibility,
        "warnings": list(tr.plausibility.get("warnings", [])),
        "bin_width_m": width, "cell_radius_m": r_max,
        "F_per_pa": s.F_per_pa, "sign": s.sign, "sign_confidence_min": SIGN_CONFIDENCE_MIN,
        "darkfield": darkfield is not None, "darkfield_channel": s.darkfield_channel,
        "intensity_radius_fraction": s.intensity_radius_fraction,
        "imaging": (sorted(set(particles["imaging"].dropna()))
                    if "imaging" in particles.columns else None),
    }
    lost = counts["lost"].max() if len(counts) else 0
    if lost:
        meta["warnings"].append(
            f"tracking: up to {int(lost)} of {meta['n_reference']} reference particles are "
            "not linked in some frame (see 'frames' in analysis.json).")
    if links:
        meta["warnings"] += link_warnings(links, search_range_m=meta["search_range_m"],
                                          max_step_d=s.max_step_d, memory=s.memory)
    return meta


TABLES = ("particles", "radial", "stress_radial", "invasion", "tracks", "link_failures")


def _writer(fmt: str):
    from ..io.files import write_atomic, write_csv_atomic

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
    """Write the tables (``particles``, ``radial``, ``stress_radial``, ``invasion``,
    ``tracks``, ``link_failures``) and
    ``analysis.json`` (the settings and the table files) into ``out_dir``, atomically."""
    from ..io.files import write_json_atomic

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
                              tracks=tables.get("tracks"),
                              link_failures=tables.get("link_failures"),
                              meta={k: v for k, v in meta.items() if k != "tables"})
