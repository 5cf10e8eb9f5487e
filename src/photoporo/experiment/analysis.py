"""One entry point for the analysis of an experiment: :func:`analyze_experiment`.

Brightfield frames (or positions) -> tracks -> displacements -> best-fit strain; optionally
darkfield frames -> intensity -> delta sigma' (per particle and per pixel) with its sign; the
invasion front; radial averages of everything. :func:`write_analysis` and :func:`read_analysis`
store it in a folder (CSV tables and a JSON description).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..parameters import check_positive as _check_positive
from ..progress import progress_bar
from .frames import FrameSequence, select_channel
from .invasion import invasion_front
from .photoelastic import (
    chain_anisotropy,
    chain_sign,
    delta_sigma_from_intensity,
    pack_mask,
    particle_intensity,
)
from .radial import radial_average, radial_average_image, radial_bin_edges
from .strain import best_fit_strain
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
    frames=None, *, pixel_size_m: float, frame_rate_hz: float, particle_diameter_m: float,
    positions=None, centre_px: tuple[float, float] | None = None, centre_method: str = "pack",
    sampling_radius_m: float | None = None, search_range_m: float | None = None,
    memory: int = 0, channel: str = "gray", invert: bool = False, minmass: float | None = None,
    darkfield=None, F_per_pa: float | None = None, sign="auto",
    darkfield_background_frame: int | None = None, bin_width_m: float | None = None,
    cell_radius_m: float | None = None, invasion: bool = False,
    snapshot_frames: list[int] | None = None, quiet: bool = True,
) -> ExperimentAnalysis:
    """Analyse an experiment: particles, strain, photoelastic stress, radial averages.

    Args:
        frames: brightfield frames (folder, files, video, array); not needed with ``positions``.
        pixel_size_m: [m/px]. frame_rate_hz: [1/s]. particle_diameter_m: d [m].
        positions: a CSV path or DataFrame of positions a user already has (see
            :func:`read_positions`), used instead of locating particles in ``frames``.
        centre_px: injection centre (x_px, y_px) [px]; None finds it (``centre_method``).
        sampling_radius_m: r_s of the best-fit strain [m] (default 3 d).
        search_range_m: largest motion between frames [m] for linking (default 0.4 d).
        memory, channel, invert, minmass: trackpy settings (:func:`locate_particles`).
        darkfield: darkfield frames, frame i registered with brightfield frame i.
        F_per_pa: stress-optic coefficient [counts/Pa]; without it only intensities are given.
        sign: ``"auto"`` (structure tensor), +1 or -1: the sign of delta sigma'.
        darkfield_background_frame: index of an unloaded darkfield frame subtracted from all.
        bin_width_m: radial bin width [m] (default 2 d).
        cell_radius_m: outer radius of the radial bins [m] (default: the farthest particle).
        invasion: also measure the invasion front (RGB brightfield frames).
        snapshot_frames: frames whose per-pixel delta sigma' field is kept for figures.
        quiet: no progress bars.
    """
    px = _check_positive("pixel_size_m", pixel_size_m, "m")
    rate = _check_positive("frame_rate_hz", frame_rate_hz, "Hz")
    if not (sign == "auto" if isinstance(sign, str) else sign in (1, -1, 1.0, -1.0)):
        msg = f"sign = {sign!r} is not valid; valid are 'auto', +1 or -1."
        raise ValueError(msg)
    if F_per_pa is not None:
        _check_positive("F_per_pa", F_per_pa, "counts/Pa")
    d = _check_positive("particle_diameter_m", particle_diameter_m, "m")
    d_px = d / px
    srange_px = (0.4 * d if search_range_m is None
                 else _check_positive("search_range_m", search_range_m, "m")) / px
    seq = None
    if positions is not None:
        tracks = read_positions(positions, pixel_size_m=px, search_range_px=srange_px)
    else:
        if frames is None:
            msg = "frames = None and positions = None; give brightfield frames or positions."
            raise ValueError(msg)
        seq = FrameSequence.open(frames)
        seq.check()
        feats = locate_particles(seq, particle_diameter_m=d, pixel_size_m=px, channel=channel,
                                 invert=invert, minmass=minmass, quiet=quiet)
        tracks = link_particles(feats, search_range_px=srange_px, memory=memory)
    if centre_px is None and "x_px" in tracks.columns:
        centre_px = find_centre(tracks, method=centre_method)
    disp = displacements(tracks, centre_px=centre_px, pixel_size_m=px, frame_rate_hz=rate)
    strain = best_fit_strain(disp, particle_diameter_m=d, sampling_radius_m=sampling_radius_m)
    particles = disp.merge(strain, on=["particle", "frame"], how="left")
    r_s = 3.0 * d if sampling_radius_m is None else float(sampling_radius_m)

    r_max = float(cell_radius_m) if cell_radius_m else float(particles["r_m"].max()) + 0.5 * d
    width = 2.0 * d if bin_width_m is None else _check_positive("bin_width_m", bin_width_m, "m")
    edges = radial_bin_edges(r_max_m=r_max, bin_width_m=width)
    columns = ["u_r_m", "eps_kk"]

    stress_radial, fields = None, {}
    if darkfield is not None:
        if "x_px" not in particles.columns or centre_px is None:
            msg = "darkfield needs pixel positions and a centre; give x_px, y_px and centre_px."
            raise ValueError(msg)
        dark = FrameSequence.open(darkfield)
        dark.check()
        background = None
        if darkfield_background_frame is not None:
            b = int(darkfield_background_frame)
            if not 0 <= b < len(dark):
                msg = (f"darkfield_background_frame = {b} is out of range; valid range is "
                       f"[0, {len(dark) - 1}].")
                raise ValueError(msg)
            background = select_channel(dark[b], "blue")
        on_dark = particles[particles["frame"] < len(dark)]
        inten = particle_intensity(dark, on_dark, particle_diameter_m=d, pixel_size_m=px,
                                   background=background, quiet=quiet)
        particles = particles.merge(inten, on=["particle", "frame"], how="left")
        snaps = set(snapshot_frames or [])
        aniso = np.full(len(particles), np.nan)
        rows = []
        with progress_bar(total=min(len(dark), int(particles["frame"].max()) + 1),
                          desc="stress", quiet=quiet, unit="frame") as bar:
            for f in range(min(len(dark), int(particles["frame"].max()) + 1)):
                img = select_channel(dark[f], "blue")
                if background is not None:
                    img = img - background
                sel = np.flatnonzero(particles["frame"].to_numpy() == f)
                xs = particles["x_px"].to_numpy()[sel]
                ys = particles["y_px"].to_numpy()[sel]
                mask = pack_mask(img.shape, xs, ys, particle_diameter_px=d_px)
                a = chain_anisotropy(img, centre_px=centre_px,
                                     gradient_sigma_px=max(0.3 * d_px, 1.0),
                                     integration_sigma_px=2.0 * d_px, mask=mask)
                r_i = np.clip(np.rint(ys).astype(int), 0, img.shape[0] - 1)
                c_i = np.clip(np.rint(xs).astype(int), 0, img.shape[1] - 1)
                aniso[sel] = a[r_i, c_i]
                if F_per_pa is not None:
                    sgn = chain_sign(a) if isinstance(sign, str) else float(sign)
                    field_ = delta_sigma_from_intensity(img, F_per_pa=F_per_pa, sign=sgn)
                    p = radial_average_image(field_, centre_px=centre_px, pixel_size_m=px,
                                             bin_edges_m=edges, name="delta_sigma_eff_pa")
                    q = radial_average_image(img, centre_px=centre_px, pixel_size_m=px,
                                             bin_edges_m=edges, name="intensity")
                    p["intensity_mean"] = q["intensity_mean"]
                    p.insert(0, "t_s", f / rate)
                    p.insert(0, "frame", f)
                    rows.append(p[p["delta_sigma_eff_pa_count"] > 0])
                    if f in snaps:
                        fields[f] = field_
                bar.update(1)
        particles["chain_anisotropy"] = aniso
        particles["sign"] = chain_sign(aniso) if isinstance(sign, str) else float(sign)
        if F_per_pa is not None:
            particles["delta_sigma_eff_pa"] = delta_sigma_from_intensity(
                particles["intensity"], F_per_pa=F_per_pa, sign=particles["sign"].to_numpy())
            columns.append("delta_sigma_eff_pa")
            stress_radial = pd.concat(rows, ignore_index=True) if rows else None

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
        "sampling_radius_m": r_s, "search_range_m": srange_px * px,
        "centre_px": None if centre_px is None else [float(centre_px[0]), float(centre_px[1])],
        "n_frames": int(particles["frame"].nunique()),
        "n_particles": int(particles["particle"].nunique()),
        "bin_width_m": width, "cell_radius_m": r_max,
        "F_per_pa": None if F_per_pa is None else float(F_per_pa),
        "sign": sign if isinstance(sign, str) else float(sign),
        "darkfield": darkfield is not None,
    }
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
