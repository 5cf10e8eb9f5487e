"""Photoelastic intensity per particle (disk means of a darkfield channel) and the stress-optic law
inverted, delta sigma' = sign I / F."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ...progress import progress_bar
from ..frames import FrameSequence, select_channel


def disk_stencil(radius_px: float) -> tuple[np.ndarray, np.ndarray]:
    """Integer (row, col) offsets of the pixels within ``radius_px`` of a pixel centre."""
    h = int(math.floor(radius_px))
    off = np.arange(-h, h + 1)
    dr, dc = np.meshgrid(off, off, indexing="ij")
    inside = dr**2 + dc**2 <= radius_px**2
    return dr[inside], dc[inside]


def sample_disks(image: np.ndarray, x_px, y_px, *, radius_px: float, compiled: bool = True
                 ) -> np.ndarray:
    """Mean of ``image`` over a disk of ``radius_px`` about each (x_px, y_px) (NaN off-frame).

    ``compiled``: :func:`.gradient_numba.disk_means` (one pass, no (n, stencil) temporaries);
    else the numpy reference below."""
    dr, dc = disk_stencil(radius_px)
    if compiled:
        from .gradient_numba import disk_means

        img = np.ascontiguousarray(image, float)
        return disk_means(img, np.rint(np.asarray(y_px, float)).astype(np.int64),
                          np.rint(np.asarray(x_px, float)).astype(np.int64),
                          dr.astype(np.int64), dc.astype(np.int64))
    r = np.rint(np.asarray(y_px, float)).astype(int)[:, None] + dr[None]
    c = np.rint(np.asarray(x_px, float)).astype(int)[:, None] + dc[None]
    ok = (r >= 0) & (r < image.shape[0]) & (c >= 0) & (c < image.shape[1])
    vals = np.where(ok, image[np.clip(r, 0, image.shape[0] - 1),
                              np.clip(c, 0, image.shape[1] - 1)], 0.0)
    n = ok.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, vals.sum(axis=1) / np.where(n > 0, n, 1), np.nan)


def particle_intensity(frames, positions: pd.DataFrame, *, particle_diameter_m: float,
                       pixel_size_m: float, disk_fraction: float = 0.7, channel: str = "blue",
                       background: np.ndarray | None = None, quiet: bool = True,
                       imaging: str = "auto", pegs=None) -> pd.DataFrame:
    """Mean darkfield intensity over each particle's disk, per particle and frame.

    Args:
        frames: darkfield frames (folder, files, array or :class:`FrameSequence`), registered
            with the brightfield frames the positions come from (same pixel grid).
        positions: ``particle``, ``frame`` (index into ``frames``), ``x_px``, ``y_px`` [px].
        particle_diameter_m: d [m]. pixel_size_m: [m/px].
        disk_fraction: averaging disk radius as a fraction of d/2 (keeps the dark gaps and the
            disk's edge out).
        channel: the channel read ("blue", the paper's).
        background: optional (rows, cols) intensity of the unloaded pack, subtracted first.
        quiet: no progress bar.
        imaging: "darkfield" (fringes bright on dark, the paper's), "lightfield" (dark on
            bright: the intensity is complemented, I_max - I, so that it grows with the load
            as in darkfield) or "auto" (:func:`.pegs.imaging_mode` on the grey channel of the
            first frame, then used for every frame: one setup per sequence). Never a ranking
            upside down silently: the mode used is a column.
        pegs: the force-image processing of ``G2_pegs``
            (:class:`~photoporo.experiment.photoelastic.pegs.PegsSettings`; default PeGS's).

    Returns:
        ``particle``, ``frame``, ``intensity`` [counts] (disk mean), ``G2``
        [counts^2/px^2] (the mean squared gradient over the same disk, :func:`squared_gradient`),
        ``G2_pegs`` [-] (PeGS's sum over the disk of radius r - 1 of its processed force
        image, :func:`.pegs.pegs_g2`; r each disk's own measured radius, at most d/2, or d/2
        itself: ``pegs.radius``, :func:`.pegs.summation_radii`), ``r_pegs_px`` [px] (that r)
        and ``imaging`` (the mode used).
        With a ``d_m`` column in ``positions`` each particle's disk uses its own diameter.
    """
    if not 0.0 < disk_fraction <= 1.0:
        msg = f"disk_fraction = {disk_fraction!r} is out of range; valid range is (0, 1]."
        raise ValueError(msg)
    from .pegs import (
        IMAGING_MODES,
        PegsSettings,
        darkfield_equivalent,
        force_image,
        full_scale,
        imaging_mode,
        pegs_g2,
        summation_radii,
    )

    if imaging not in IMAGING_MODES:
        msg = f"imaging = {imaging!r} is not valid; valid are {', '.join(IMAGING_MODES)}."
        raise ValueError(msg)
    seq = FrameSequence.open(frames)
    out, mode, full = [], None, 1.0
    groups = positions.groupby("frame", sort=True)
    with progress_bar(total=groups.ngroups, desc="intensity", quiet=quiet, unit="frame") as bar:
        for f, g in groups:
            if not 0 <= int(f) < len(seq):
                msg = (f"positions frame = {f} has no darkfield frame; the darkfield sequence "
                       f"has {len(seq)} frames.")
                raise ValueError(msg)
            raw = np.asarray(seq[int(f)])
            img = select_channel(raw, channel)
            d_each = (g["d_m"].to_numpy(float) if "d_m" in g.columns
                      else np.full(len(g), float(particle_diameter_m)))
            r_px = 0.5 * d_each / pixel_size_m
            if mode is None:  # one imaging setup per sequence: decided on the first frame
                mode = (imaging_mode(select_channel(raw, "gray"), g["x_px"], g["y_px"], r_px)
                        if imaging == "auto" else imaging)
                full = full_scale(raw)
            img = darkfield_equivalent(img, mode, full)
            if background is not None:  # the unloaded pack in the same (complemented) units
                img = img - darkfield_equivalent(background, mode, full)
            g2_img = squared_gradient(img)
            ps = PegsSettings() if pegs is None else pegs
            r_sum = summation_radii(select_channel(raw, "gray"), g["x_px"].to_numpy(float),
                                    g["y_px"].to_numpy(float), r_px, ps.radius)
            g2_pegs = pegs_g2(force_image(raw, mode=mode, settings=ps), g["x_px"], g["y_px"],
                              r_sum)
            inten = np.full(len(g), np.nan)
            g2 = np.full(len(g), np.nan)
            for d in np.unique(d_each):
                sel = d_each == d
                radius = disk_fraction * 0.5 * d / pixel_size_m
                inten[sel] = sample_disks(img, g["x_px"].to_numpy()[sel],
                                          g["y_px"].to_numpy()[sel], radius_px=radius)
                g2[sel] = sample_disks(g2_img, g["x_px"].to_numpy()[sel],
                                       g["y_px"].to_numpy()[sel], radius_px=radius)
            out.append(pd.DataFrame({"particle": g["particle"].to_numpy(), "frame": int(f),
                                     "intensity": inten, "G2": g2, "G2_pegs": g2_pegs,
                                     "r_pegs_px": r_sum, "imaging": mode}))
            bar.update(1)
    return pd.concat(out, ignore_index=True)


def squared_gradient(image: np.ndarray, *, compiled: bool = True) -> np.ndarray:
    """|grad I|^2 per pixel [counts^2/px^2], the integrand of G^2.

    As in Howell, Behringer & Veje (1999) and the review of Daniels, Kollmer & Puckett (2017):
    G^2 = <|grad I|^2> over the particle's disk, the gradient taken as the mean of the
    squared intensity differences to the neighbours along the horizontal, vertical and the two
    diagonal directions (a diagonal difference divided by its length sqrt 2), i.e.
    |grad I|^2 = (1/4) sum_k (Delta_k I / |Delta_k|)^2 x 2 (central differences here). For a
    linear ramp of slope s [counts/px] it equals s^2 whatever the ramp's direction.
    ``compiled``: one numba pass (:mod:`.gradient_numba`); else the numpy reference below.
    """
    img = np.asarray(image, float)
    if compiled and img.ndim == 2:
        from .gradient_numba import squared_gradient_compiled

        return squared_gradient_compiled(np.ascontiguousarray(img))
    gx = np.zeros_like(img)
    gy = np.zeros_like(img)
    gx[:, 1:-1] = 0.5 * (img[:, 2:] - img[:, :-2])
    gy[1:-1] = 0.5 * (img[2:] - img[:-2])
    gd1 = np.zeros_like(img)
    gd2 = np.zeros_like(img)
    gd1[1:-1, 1:-1] = 0.5 * (img[2:, 2:] - img[:-2, :-2]) / np.sqrt(2.0)
    gd2[1:-1, 1:-1] = 0.5 * (img[2:, :-2] - img[:-2, 2:]) / np.sqrt(2.0)
    return 0.5 * (gx**2 + gy**2 + gd1**2 + gd2**2)


def delta_sigma_from_intensity(intensity, *, F_per_pa: float, sign=1.0) -> np.ndarray:
    """Stress-optic law inverted: delta sigma' = sign * I / F [Pa].

    Args:
        intensity: I [counts] (array, any shape).
        F_per_pa: F [counts/Pa], > 0.
        sign: +1 (circumferential chains), -1 (radial chains), or an array of signs
            broadcastable to ``intensity`` (e.g. from :func:`chain_sign`).
    """
    if not (np.isfinite(F_per_pa) and F_per_pa > 0):
        msg = f"F_per_pa = {F_per_pa!r} counts/Pa is out of range; valid range is (0, inf)."
        raise ValueError(msg)
    sign = np.asarray(sign, float)
    if not np.all(np.isin(sign[np.isfinite(sign)], (-1.0, 0.0, 1.0))):
        msg = "sign is not valid; give +1, -1 (or 0 for unknown), or an array of them."
        raise ValueError(msg)
    return sign * np.asarray(intensity, float) / F_per_pa
