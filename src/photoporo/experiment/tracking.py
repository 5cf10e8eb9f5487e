"""Particle tracking: locate disks with trackpy, link them into tracks, find the injection centre,
and compute displacements from the initial positions (the paper's section 4.1, Fig. 5a).

Pixel coordinates are trackpy's: ``x_px`` the column, ``y_px`` the row (down). Metric coordinates
are about the injection centre with y pointing *up* (a right-handed frame as seen in the image):

.. math:: x = (x_{px} - c_x)\\,\\Delta,\\qquad y = (c_y - y_{px})\\,\\Delta

with Delta = ``pixel_size_m``. Drift is never subtracted: the radial expansion of the pack about
the port would be taken for drift (trackpy's ``compute_drift`` assumes a uniform translation).
"""

from __future__ import annotations

import logging
import warnings
from collections.abc import Sequence

import numpy as np
import pandas as pd

from ..parameters import check_positive as _check_positive
from ..progress import progress_bar
from .frames import FrameSequence, select_channel

FEATURE_COLUMNS = ("frame", "x_px", "y_px", "mass", "size_px", "ecc", "signal")


def _trackpy():
    import trackpy

    trackpy.quiet()
    logging.getLogger("trackpy").setLevel(logging.WARNING)
    return trackpy


def feature_diameter_px(particle_diameter_px: float) -> int:
    """trackpy's mask diameter: the largest odd integer <= 0.65 d (at least 3) [px].

    The mask must hold a particle's bright core and decay to background inside it; a mask as
    wide as the disk takes in the disk's edge and pixel-locks the centroid (trackpy biases of
    0.2-0.4 px on synthetic packings), and a wider one takes in the neighbours.
    """
    n = int(np.floor(0.65 * particle_diameter_px))
    if n % 2 == 0:
        n -= 1
    return max(n, 3)


def locate_particles(frames, *, particle_diameter_m: float, pixel_size_m: float,
                     channel: str = "gray", invert: bool = False, minmass: float | None = None,
                     diameter_px: int | None = None, separation_px: float | None = None,
                     percentile: float = 64.0, quiet: bool = True) -> pd.DataFrame:
    """Locate the particles in every brightfield frame with ``trackpy.locate``.

    Args:
        frames: a folder, file list, video, array (n, rows, cols[, 3]) or :class:`FrameSequence`.
        particle_diameter_m: particle diameter d [m].
        pixel_size_m: size of a pixel [m/px].
        channel: image channel to track on: "gray", "red", "green" or "blue".
        invert: set if the particles are darker than the background.
        minmass: trackpy's minimum integrated brightness (None: trackpy's default).
        diameter_px: trackpy mask diameter [px], odd (default :func:`feature_diameter_px`).
        separation_px: minimum separation of features [px] (default 0.8 d).
        percentile: trackpy's peak percentile threshold.
        quiet: no progress bar.

    Returns:
        One row per feature: ``frame`` (int, index in the sequence), ``x_px``, ``y_px`` [px],
        ``mass``, ``size_px`` [px], ``ecc``, ``signal`` (trackpy's characterisation).

    Raises:
        ValueError: bad sizes, unreadable frames, or no particles found in a frame.
    """
    d_m = _check_positive("particle_diameter_m", particle_diameter_m, "m")
    px = _check_positive("pixel_size_m", pixel_size_m, "m")
    d_px = d_m / px
    if d_px < 3:
        msg = (f"particle_diameter_m / pixel_size_m = {d_px:.3g} px is too small; particles "
               "must span at least 3 px.")
        raise ValueError(msg)
    diameter = feature_diameter_px(d_px) if diameter_px is None else int(diameter_px)
    if diameter < 3 or diameter % 2 == 0:
        msg = f"diameter_px = {diameter_px!r} is not valid; give an odd integer >= 3."
        raise ValueError(msg)
    separation = 0.8 * d_px if separation_px is None else float(separation_px)
    tp = _trackpy()
    seq = FrameSequence.open(frames)
    out = []
    with progress_bar(total=len(seq), desc="locate", quiet=quiet, unit="frame") as bar:
        for i in range(len(seq)):
            img = select_channel(seq[i], channel)
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.filterwarnings("ignore", module="trackpy")  # pandas deprecations
                f = tp.locate(img, diameter, minmass=minmass, separation=separation,
                              invert=invert, percentile=percentile)
            if len(f) == 0:
                msg = (f"no particles found in frame {i} ({seq.names[i]}); check "
                       f"particle_diameter_m = {d_m:g}, pixel_size_m = {px:g}, invert = "
                       f"{invert}, minmass = {minmass}.")
                raise ValueError(msg)
            f = f.rename(columns={"x": "x_px", "y": "y_px", "size": "size_px"})
            f["frame"] = i
            out.append(f[[c for c in FEATURE_COLUMNS if c in f.columns]])
            bar.update(1)
    return pd.concat(out, ignore_index=True)


def link_particles(features: pd.DataFrame, *, search_range_px: float, memory: int = 0
                   ) -> pd.DataFrame:
    """Link features into tracks with ``trackpy.link`` (no drift subtraction).

    Args:
        features: ``frame``, ``x_px``, ``y_px`` (as :func:`locate_particles` returns).
        search_range_px: largest displacement between consecutive frames [px]; keep it below
            half a particle diameter so that neighbours are never candidates.
        memory: frames a particle may vanish for and still keep its identity.

    Returns:
        ``features`` with an int column ``particle``, sorted by frame then particle.
    """
    _require(features, ("frame", "x_px", "y_px"), "features")
    srange = _check_positive("search_range_px", search_range_px, "px")
    tp = _trackpy()
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.filterwarnings("ignore", module="trackpy")
        t = tp.link(features.copy(), srange, pos_columns=["x_px", "y_px"], t_column="frame",
                    memory=int(memory))
    t = t.reset_index(drop=True)
    t["particle"] = t["particle"].astype(int)
    return t.sort_values(["frame", "particle"], ignore_index=True)


def _require(df: pd.DataFrame, cols: Sequence[str], name: str) -> None:
    missing = [c for c in cols if c not in df.columns]
    if missing:
        msg = (f"{name} lacks column(s) {', '.join(missing)}; it must have "
               f"{', '.join(cols)}.")
        raise ValueError(msg)


def fit_circle(x, y) -> tuple[float, float, float]:
    """Least-squares (Kasa) circle through points: centre (xc, yc) and radius, same units."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    A = np.c_[2 * x, 2 * y, np.ones_like(x)]
    sol, *_ = np.linalg.lstsq(A, x**2 + y**2, rcond=None)
    xc, yc, c = sol
    return float(xc), float(yc), float(np.sqrt(c + xc**2 + yc**2))


def find_centre(tracks: pd.DataFrame, *, method: str = "pack", n_sectors: int = 72
                ) -> tuple[float, float]:
    """Estimate the injection centre (x_px, y_px) from the particle positions.

    Methods:
        ``"pack"``: the pack fills the circular cell, whose centre is the port. Starting from the
        centroid of the first frame's particles, take the outermost particle of each of
        ``n_sectors`` angular sectors and fit a circle to them (Kasa least squares); repeat
        three times. Needs the whole cell in view; on synthetic packings it is within about
        d/7 of the truth, which moves u_r by only (error) x (u/r).
        ``"displacement"``: the point the displacements between the first and last frames
        radiate from, by least squares on u x (X - c) = 0 (needs a measurable expansion and
        ``particle`` ids).
    """
    _require(tracks, ("frame", "x_px", "y_px"), "tracks")
    f0 = tracks[tracks["frame"] == tracks["frame"].min()]
    if method == "pack":
        X, Y = f0["x_px"].to_numpy(float), f0["y_px"].to_numpy(float)
        if len(X) < 5:
            msg = f"tracks has {len(X)} particles in its first frame; need >= 5 for a centre."
            raise ValueError(msg)
        c = np.array([X.mean(), Y.mean()])
        for _ in range(3):
            th = np.arctan2(Y - c[1], X - c[0])
            r = np.hypot(X - c[0], Y - c[1])
            sector = np.floor((th + np.pi) / (2 * np.pi) * n_sectors).astype(int) % n_sectors
            order = np.lexsort((r, sector))  # by sector, then radius
            last = np.r_[np.flatnonzero(np.diff(sector[order])), len(order) - 1]
            sel = order[last]
            if len(sel) < 3:
                break
            c = np.array(fit_circle(X[sel], Y[sel])[:2])
        return float(c[0]), float(c[1])
    if method == "displacement":
        _require(tracks, ("particle",), "tracks")
        f1 = tracks[tracks["frame"] == tracks["frame"].max()]
        m = f0.merge(f1, on="particle", suffixes=("0", "1"))
        X, Y = m["x_px0"].to_numpy(), m["y_px0"].to_numpy()
        ux, uy = m["x_px1"].to_numpy() - X, m["y_px1"].to_numpy() - Y
        # cross(u, X - c) = ux (Y - cy) - uy (X - cx) = 0  ->  uy cx - ux cy = uy X - ux Y
        A = np.c_[uy, -ux]
        if len(m) < 3 or np.linalg.matrix_rank(A) < 2:
            msg = "tracks show no expansion to find the centre from; give --centre X_PX,Y_PX."
            raise ValueError(msg)
        sol, *_ = np.linalg.lstsq(A, uy * X - ux * Y, rcond=None)
        return float(sol[0]), float(sol[1])
    msg = f"method = {method!r} is not valid; valid methods are 'pack', 'displacement'."
    raise ValueError(msg)


def displacements(tracks: pd.DataFrame, *, centre_px: tuple[float, float] | None = None,
                  pixel_size_m: float | None = None, frame_rate_hz: float,
                  reference_frame: int | None = None) -> pd.DataFrame:
    """Positions and displacements of every tracked particle from its reference position.

    .. math::
        \\mathbf{u}_i = (x_i - X_i,\\ y_i - Y_i),\\qquad
        u_{r,i} = \\sqrt{x_i^2 + y_i^2} - \\sqrt{X_i^2 + Y_i^2}

    (paper section 4.1), with (X_i, Y_i) the position in the reference frame, about the centre.

    Args:
        tracks: ``frame``, ``particle`` and either ``x_px``, ``y_px`` [px] (then ``centre_px``
            and ``pixel_size_m`` are needed) or ``x_m``, ``y_m`` [m] about the centre, y up.
        centre_px: injection centre (x_px, y_px) [px]; None finds it with :func:`find_centre`.
        pixel_size_m: [m/px].
        frame_rate_hz: [1/s]; t = (frame - reference_frame) / frame_rate_hz.
        reference_frame: frame of the initial positions (default: the first frame).

    Returns:
        One row per particle and frame, for particles present in the reference frame:
        ``particle``, ``frame``, ``t_s`` [s], ``x_m``, ``y_m`` [m], ``X_m``, ``Y_m`` [m]
        (reference), ``r_m``, ``r_ref_m`` [m] (current and reference radius), ``theta_rad``
        (reference polar angle), ``u_x_m``, ``u_y_m``, ``u_m``, ``u_r_m`` [m], and ``x_px``,
        ``y_px`` [px] when given in pixels.
    """
    _require(tracks, ("frame", "particle"), "tracks")
    rate = _check_positive("frame_rate_hz", frame_rate_hz, "Hz")
    df = tracks.copy()
    if "x_px" in df.columns and "y_px" in df.columns:
        px = _check_positive("pixel_size_m", pixel_size_m, "m")
        if centre_px is None:
            centre_px = find_centre(df)
        cx, cy = float(centre_px[0]), float(centre_px[1])
        df["x_m"] = (df["x_px"] - cx) * px
        df["y_m"] = (cy - df["y_px"]) * px
    else:
        _require(df, ("x_m", "y_m"), "tracks")
    f_ref = int(df["frame"].min()) if reference_frame is None else int(reference_frame)
    ref = df.loc[df["frame"] == f_ref, ["particle", "x_m", "y_m"]]
    if ref.empty:
        msg = f"reference_frame = {f_ref} holds no particles; give a frame present in tracks."
        raise ValueError(msg)
    ref = ref.drop_duplicates("particle").rename(columns={"x_m": "X_m", "y_m": "Y_m"})
    df = df.merge(ref, on="particle", how="inner")
    df["t_s"] = (df["frame"] - f_ref) / rate
    df["u_x_m"] = df["x_m"] - df["X_m"]
    df["u_y_m"] = df["y_m"] - df["Y_m"]
    df["u_m"] = np.hypot(df["u_x_m"], df["u_y_m"])
    df["r_m"] = np.hypot(df["x_m"], df["y_m"])
    df["r_ref_m"] = np.hypot(df["X_m"], df["Y_m"])
    df["theta_rad"] = np.arctan2(df["Y_m"], df["X_m"])
    df["u_r_m"] = df["r_m"] - df["r_ref_m"]
    cols = ["particle", "frame", "t_s", "x_m", "y_m", "X_m", "Y_m", "r_m", "r_ref_m",
            "theta_rad", "u_x_m", "u_y_m", "u_m", "u_r_m"]
    cols += [c for c in ("x_px", "y_px") if c in df.columns]
    return df[cols].sort_values(["frame", "particle"], ignore_index=True)


def read_positions(source, *, pixel_size_m: float | None = None,
                   search_range_px: float | None = None) -> pd.DataFrame:
    """Positions a user already has, from a CSV path or a DataFrame.

    Accepted columns: ``frame`` and ``x_px``, ``y_px`` [px] or ``x_m``, ``y_m`` [m]; trackpy's
    ``x``, ``y`` are taken as pixels. Without a ``particle`` column the positions are linked with
    :func:`link_particles` (``search_range_px`` needed; for metric positions ``pixel_size_m``).
    """
    if isinstance(source, pd.DataFrame):
        df = source.copy()
    else:
        try:
            df = pd.read_csv(source)
        except (OSError, pd.errors.ParserError, UnicodeDecodeError) as exc:
            msg = f"positions = '{source}' is unreadable ({type(exc).__name__}); give a CSV file."
            raise ValueError(msg) from None
    if "x_px" not in df.columns and "x" in df.columns and "y" in df.columns:
        df = df.rename(columns={"x": "x_px", "y": "y_px"})
    _require(df, ("frame",), "positions")
    if not {"x_px", "y_px"} <= set(df.columns) and not {"x_m", "y_m"} <= set(df.columns):
        msg = "positions lacks coordinates; give columns x_px, y_px [px] or x_m, y_m [m]."
        raise ValueError(msg)
    df["frame"] = df["frame"].astype(int)
    if "particle" not in df.columns:
        if search_range_px is None:
            msg = "search_range_px = None; positions without a particle column must be linked."
            raise ValueError(msg)
        if "x_px" not in df.columns:
            px = _check_positive("pixel_size_m", pixel_size_m, "m")
            df["x_px"], df["y_px"] = df["x_m"] / px, -df["y_m"] / px
            df = link_particles(df, search_range_px=search_range_px).drop(columns=["x_px",
                                                                                  "y_px"])
        else:
            df = link_particles(df, search_range_px=search_range_px)
    return df
