"""Particle tracking: the injection centre and the displacements of tracked particles from their
initial positions (the paper's section 4.1, Fig. 5a); re-exports locating and linking.

Pixel coordinates are trackpy's: ``x_px`` the column, ``y_px`` the row (down). Metric coordinates
are about the injection centre with y pointing *up* (a right-handed frame as seen in the image):

.. math:: x = (x_{px} - c_x)\\,\\Delta,\\qquad y = (c_y - y_{px})\\,\\Delta

with Delta = ``pixel_size_m``. Drift is never subtracted: the radial expansion of the pack about
the port would be taken for drift (trackpy's ``compute_drift`` assumes a uniform translation).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..parameters import check_positive as _check_positive
from .detection.locate import feature_diameter_px, locate_particles  # noqa: F401  (re-export)
from .linking import _require, frame_counts, link_particles, track_gaps  # noqa: F401


def fit_circle(x, y) -> tuple[float, float, float]:
    """Least-squares (Kasa) circle through points: centre (xc, yc) and radius, same units."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    A = np.c_[2 * x, 2 * y, np.ones_like(x)]
    sol, *_ = np.linalg.lstsq(A, x**2 + y**2, rcond=None)
    xc, yc, c = sol
    return float(xc), float(yc), float(np.sqrt(c + xc**2 + yc**2))


def find_centre(tracks: pd.DataFrame, *, method: str = "pack", n_sectors: int = 72,
                frame_shape: tuple[int, int] | None = None) -> tuple[float, float]:
    """Estimate the injection centre (x_px, y_px) from the particle positions.

    Methods:
        ``"pack"``: the pack fills the circular cell, whose centre is the port. Starting from the
        centroid of the first frame's particles, take the outermost particle of each of
        ``n_sectors`` angular sectors and fit a circle to them (Kasa least squares); repeat
        three times. Needs the whole cell in view; on synthetic packings it is within about
        d/7 of the truth, which moves u_r by only (error) x (u/r).
        ``"displacement"``: the point the displacements between the first and last frames
        radiate from, by least squares on u x (X - c) = 0 (needs a measurable expansion and
        ``particle`` ids). The answer is checked: a centre outside the frame
        (``frame_shape``, or the particles' extent), a motion below 0.1 px rms, or a residual
        (the rms of u's component across the radius from the centre) above half the rms
        motion is an error asking for ``--centre``.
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
        cx, cy = float(sol[0]), float(sol[1])
        if frame_shape is not None:
            lo, hi = np.zeros(2), np.array([frame_shape[1], frame_shape[0]], float)
        else:
            lo, hi = np.array([X.min(), Y.min()]), np.array([X.max(), Y.max()])
        u_rms = float(np.sqrt(np.mean(ux**2 + uy**2)))
        rho = np.hypot(X - cx, Y - cy)
        with np.errstate(invalid="ignore", divide="ignore"):
            perp = (ux * (Y - cy) - uy * (X - cx)) / np.where(rho > 0, rho, np.nan)
        resid = float(np.sqrt(np.nanmean(perp**2)))
        if not (np.all(np.array([cx, cy]) >= lo) and np.all(np.array([cx, cy]) <= hi)):
            msg = (f"centre_method = 'displacement' gives a centre ({cx:.1f}, {cy:.1f}) px "
                   "outside the frame; give --centre X_PX,Y_PX.")
            raise ValueError(msg)
        if u_rms < 0.1 or resid > 0.5 * u_rms:
            msg = (f"centre_method = 'displacement' is unreliable here (motion {u_rms:.2f} px "
                   f"rms, residual {resid:.2f} px across the radius); give --centre X_PX,Y_PX.")
            raise ValueError(msg)
        return cx, cy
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
