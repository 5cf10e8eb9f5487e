"""Photoelastic tables of an analysed sequence: per-particle intensity, G2, chain anisotropy,
sign and its confidence, delta sigma', and the per-pixel radial profile of delta sigma'."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd

from ..progress import progress_bar
from .frames import FrameSequence, select_channel
from .photoelastic import (
    chain_anisotropy,
    chain_sign,
    delta_sigma_from_intensity,
    pack_mask,
    particle_intensity,
)
from .photoelastic.chains import SIGN_CONFIDENCE_MIN
from .photoelastic.pegs import darkfield_equivalent, full_scale
from .radial import radial_average_image


def photoelastic_tables(darkfield, particles: pd.DataFrame, *, centre_px, pixel_size_m: float,
                        frame_rate_hz: float, particle_diameter_px: float, channel: str,
                        radius_fraction: float, F_per_pa: float | None, sign,
                        background_frame: int | None, bin_edges_m,
                        snapshot_frames=None, workers: int = 1, quiet: bool = True,
                        imaging: str = "auto", pegs=None):
    """Add ``intensity``, ``G2``, ``chain_anisotropy``, ``sign_confidence``, ``sign`` (and
    ``delta_sigma_eff_pa``) to ``particles``; per-pixel radial delta sigma' per frame.

    With ``sign="auto"`` the sign is NaN (so is delta sigma') where the confidence |a| is below
    :data:`~photoporo.experiment.photoelastic.chains.SIGN_CONFIDENCE_MIN`; the per-pixel field
    likewise, and those pixels are left out of the radial profile (their count is reported
    as ``sign_unset_fraction``). ``workers`` frames are processed at once (threads).
    ``imaging`` and ``pegs``: see :func:`particle_intensity` (a light-field frame is
    complemented, per particle and per pixel, so that intensity grows with the load).

    Returns:
        (particles, stress_radial or None, {frame: per-pixel delta sigma'}).
    """
    if "x_px" not in particles.columns or centre_px is None:
        msg = "darkfield needs pixel positions and a centre; give x_px, y_px and centre_px."
        raise ValueError(msg)
    px, rate, d_px = float(pixel_size_m), float(frame_rate_hz), float(particle_diameter_px)
    dark = FrameSequence.open(darkfield)
    dark.check()
    background = None
    if background_frame is not None:
        b = int(background_frame)
        if not 0 <= b < len(dark):
            msg = (f"darkfield_background_frame = {b} is out of range; valid range is "
                   f"[0, {len(dark) - 1}].")
            raise ValueError(msg)
        background = select_channel(dark[b], channel)
    on_dark = particles[particles["frame"] < len(dark)]
    inten = particle_intensity(dark, on_dark, particle_diameter_m=d_px * px, pixel_size_m=px,
                               disk_fraction=radius_fraction, channel=channel,
                               background=background, quiet=quiet, imaging=imaging,
                               pegs=pegs)
    mode = str(inten["imaging"].iloc[0]) if len(inten) else "darkfield"
    full = full_scale(dark[0])
    particles = particles.merge(inten, on=["particle", "frame"], how="left")
    snaps = set(snapshot_frames or [])
    aniso = np.full(len(particles), np.nan)
    rows, fields = [], {}
    n_f = min(len(dark), int(particles["frame"].max()) + 1)
    frame_of = particles["frame"].to_numpy()
    xs_all, ys_all = particles["x_px"].to_numpy(), particles["y_px"].to_numpy()

    def one(f):
        img = darkfield_equivalent(select_channel(dark[f], channel), mode, full)
        if background is not None:
            img = img - darkfield_equivalent(background, mode, full)
        sel = np.flatnonzero(frame_of == f)
        xs, ys = xs_all[sel], ys_all[sel]
        mask = pack_mask(img.shape, xs, ys, particle_diameter_px=d_px)
        a = chain_anisotropy(img, centre_px=centre_px, gradient_sigma_px=max(0.3 * d_px, 1.0),
                             integration_sigma_px=2.0 * d_px, mask=mask)
        r_i = np.clip(np.rint(ys).astype(int), 0, img.shape[0] - 1)
        c_i = np.clip(np.rint(xs).astype(int), 0, img.shape[1] - 1)
        p, field_ = None, None
        if F_per_pa is not None:
            sgn = (chain_sign(a, threshold=SIGN_CONFIDENCE_MIN, unset=np.nan)
                   if isinstance(sign, str) else float(sign))
            field_ = delta_sigma_from_intensity(img, F_per_pa=F_per_pa, sign=sgn)
            p = radial_average_image(field_, centre_px=centre_px, pixel_size_m=px,
                                     bin_edges_m=bin_edges_m, name="delta_sigma_eff_pa",
                                     mask=mask)
            q = radial_average_image(img, centre_px=centre_px, pixel_size_m=px,
                                     bin_edges_m=bin_edges_m, name="intensity", mask=mask)
            p["intensity_mean"] = q["intensity_mean"]
            with np.errstate(invalid="ignore", divide="ignore"):
                p["sign_unset_fraction"] = 1.0 - p["delta_sigma_eff_pa_count"] / np.where(
                    q["intensity_count"] > 0, q["intensity_count"], np.nan)
            p.insert(0, "t_s", f / rate)
            p.insert(0, "frame", f)
            p = p[q["intensity_count"] > 0]
        return f, sel, a[r_i, c_i], p, field_ if f in snaps else None

    with progress_bar(total=n_f, desc="stress", quiet=quiet, unit="frame") as bar, \
            ThreadPoolExecutor(max(1, int(workers))) as ex:
        for f, sel, a_sel, p, field_ in ex.map(one, range(n_f)):
            aniso[sel] = a_sel
            if p is not None:
                rows.append(p)
            if field_ is not None:
                fields[f] = field_
            bar.update(1)
    particles["chain_anisotropy"] = aniso
    particles["sign_confidence"] = np.abs(aniso)
    particles["sign"] = (chain_sign(aniso, threshold=SIGN_CONFIDENCE_MIN, unset=np.nan)
                         if isinstance(sign, str) else float(sign))
    stress_radial = None
    if F_per_pa is not None:
        particles["delta_sigma_eff_pa"] = delta_sigma_from_intensity(
            particles["intensity"], F_per_pa=F_per_pa, sign=particles["sign"].to_numpy())
        stress_radial = pd.concat(rows, ignore_index=True) if rows else None
    return particles, stress_radial, fields
