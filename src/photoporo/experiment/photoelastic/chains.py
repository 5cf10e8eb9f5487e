"""The sign of delta sigma' from the force-chain direction: polar structure tensor of the
normalised darkfield texture, anisotropy index, per-particle samples, signed field."""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import ndimage

from .intensity import delta_sigma_from_intensity


def polar_structure_tensor(image: np.ndarray, *, centre_px: tuple[float, float],
                           gradient_sigma_px: float, integration_sigma_px: float,
                           weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed squared radial and hoop intensity gradients <g_r^2>, <g_t^2> per pixel.

    The diagonal of the structure tensor in polar axes: the gradient (derivative of a Gaussian
    of ``gradient_sigma_px``) is projected on e_r and e_theta at each pixel before the products
    are averaged with a Gaussian of ``integration_sigma_px`` (projecting first keeps the
    average meaningful near the centre, where e_r turns within the window). With ``weights``
    (e.g. a pack mask) the average is a normalised convolution over the weighted pixels.
    """
    img = np.asarray(image, float)
    g_row = ndimage.gaussian_filter(img, gradient_sigma_px, order=(1, 0))
    g_col = ndimage.gaussian_filter(img, gradient_sigma_px, order=(0, 1))
    rows, cols = np.indices(img.shape, dtype=float)
    dy, dx = rows - centre_px[1], cols - centre_px[0]
    rho = np.hypot(dx, dy)
    rho[rho == 0] = 1.0
    er_r, er_c = dy / rho, dx / rho
    g_r = g_row * er_r + g_col * er_c
    g_t = -g_row * er_c + g_col * er_r
    if weights is None:
        return (ndimage.gaussian_filter(g_r**2, integration_sigma_px),
                ndimage.gaussian_filter(g_t**2, integration_sigma_px))
    w = np.asarray(weights, float)
    den = ndimage.gaussian_filter(w, integration_sigma_px)
    den = np.where(den > 0, den, 1.0)
    return (ndimage.gaussian_filter(g_r**2 * w, integration_sigma_px) / den,
            ndimage.gaussian_filter(g_t**2 * w, integration_sigma_px) / den)


def pack_mask(shape: tuple[int, int], x_px, y_px, *, particle_diameter_px: float,
              reach: float = 0.75) -> np.ndarray:
    """Pixels within ``reach`` x d of a particle centre: the pack, with its pores, without the
    port, the wall gap and the outside of the cell."""
    seeds = np.ones(tuple(shape[:2]), bool)
    r = np.clip(np.rint(np.asarray(y_px, float)).astype(int), 0, shape[0] - 1)
    c = np.clip(np.rint(np.asarray(x_px, float)).astype(int), 0, shape[1] - 1)
    seeds[r, c] = False
    return ndimage.distance_transform_edt(seeds) <= reach * particle_diameter_px


def normalised_texture(image: np.ndarray, *, sigma_px: float, mask: np.ndarray | None = None,
                       min_fraction: float = 0.05) -> np.ndarray:
    """Relative intensity fluctuation I / <I>_local - 1 inside the pack, 0 outside.

    The local mean <I> is a normalised Gaussian convolution of width ``sigma_px`` over the
    ``mask`` (default: where the smoothed intensity exceeds ``min_fraction`` of its maximum),
    so that the smooth radial decay of |delta sigma'| and the edges of the pack (the port, the
    wall) leave no gradient behind: only the texture at the scale of a few particles remains.
    """
    img = np.asarray(image, float)
    if mask is None:
        sm = ndimage.gaussian_filter(img, sigma_px)
        mask = sm > min_fraction * max(float(sm.max()), 1e-300)
    m = np.asarray(mask, float)
    num = ndimage.gaussian_filter(img * m, sigma_px)
    den = ndimage.gaussian_filter(m, sigma_px)
    with np.errstate(invalid="ignore", divide="ignore"):
        local = num / den
        out = np.where((m > 0) & (local > 0), img / np.where(local > 0, local, 1.0) - 1.0, 0.0)
    return out


def chain_anisotropy(image: np.ndarray, *, centre_px: tuple[float, float],
                     gradient_sigma_px: float = 2.0, integration_sigma_px: float = 10.0,
                     normalise_sigma_px: float | None = None, mask: np.ndarray | None = None
                     ) -> np.ndarray:
    """Force-chain orientation index a in [-1, 1] per pixel, from the intensity texture.

    .. math:: a = \\frac{\\langle g_r^2\\rangle - \\langle g_\\theta^2\\rangle}
                        {\\langle g_r^2\\rangle + \\langle g_\\theta^2\\rangle}

    computed on the relative fluctuation :func:`normalised_texture` (so the overall radial
    decay of the intensity and the pack's edges do not count). Bright chains vary across, not
    along, themselves: a > 0 means the texture varies along the radius, i.e. the chains run
    circumferentially (the paper's positive delta sigma'); a < 0 means radial chains
    (negative). |a| near 0: no preferred direction (the sign is then unreliable).

    Args:
        image: darkfield intensity (rows, cols) [counts].
        centre_px: injection centre (x_px, y_px).
        gradient_sigma_px: scale of the gradient [px], about 0.3 d: it keeps the isotropic
            texture of the disks themselves (which holds a near 0 where there are no chains);
            much larger scales wash it out and leave only faint lattice and edge artefacts,
            whose direction is arbitrary.
        integration_sigma_px: averaging window [px], one to a few particle diameters.
        normalise_sigma_px: window of the local mean [px] (default 1.5 x integration / 2).
        mask: the pack's pixels, e.g. :func:`pack_mask` of the particle positions (default:
            where the smoothed intensity exceeds 5 % of its maximum, which lets the dark port
            and wall into the window and biases a towards +1 near them: give a mask).
    """
    norm = 0.75 * integration_sigma_px if normalise_sigma_px is None else normalise_sigma_px
    if mask is None:
        sm = ndimage.gaussian_filter(np.asarray(image, float), norm)
        mask = sm > 0.05 * max(float(sm.max()), 1e-300)
    mask = np.asarray(mask, bool)
    tex = normalised_texture(image, sigma_px=norm, mask=mask)
    # gradients within 2 sigma of the mask's edge see the edge, not the chains: leave them out
    inner = ndimage.distance_transform_edt(mask) > 2.0 * gradient_sigma_px
    m = inner.astype(float)
    Jr, Jt = polar_structure_tensor(tex, centre_px=centre_px,
                                    gradient_sigma_px=gradient_sigma_px,
                                    integration_sigma_px=integration_sigma_px, weights=m)
    tot = Jr + Jt
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where((tot > 0) & mask, (Jr - Jt) / np.where(tot > 0, tot, 1.0), 0.0)


def chain_sign(anisotropy, *, threshold: float = 0.0) -> np.ndarray:
    """+1 where a > threshold (circumferential chains), -1 where a < -threshold, else 0."""
    a = np.asarray(anisotropy, float)
    return np.where(a > threshold, 1.0, np.where(a < -threshold, -1.0, 0.0))


def particle_chain_anisotropy(image: np.ndarray, positions: pd.DataFrame, *,
                              centre_px: tuple[float, float], particle_diameter_px: float,
                              integration_diameters: float = 2.0) -> np.ndarray:
    """:func:`chain_anisotropy` of one frame sampled at its particles' centres.

    Args:
        image: darkfield blue intensity (rows, cols) [counts].
        positions: the frame's particles: ``x_px``, ``y_px`` [px] (also build the pack mask).
        centre_px: injection centre. particle_diameter_px: d [px].
        integration_diameters: averaging window in diameters (gradient scale 0.3 d).

    Returns:
        a per row of ``positions``.
    """
    x, y = positions["x_px"].to_numpy(float), positions["y_px"].to_numpy(float)
    mask = pack_mask(np.shape(image), x, y, particle_diameter_px=particle_diameter_px)
    a = chain_anisotropy(image, centre_px=centre_px,
                         gradient_sigma_px=max(0.3 * particle_diameter_px, 1.0),
                         integration_sigma_px=integration_diameters * particle_diameter_px,
                         mask=mask)
    r = np.clip(np.rint(y).astype(int), 0, a.shape[0] - 1)
    c = np.clip(np.rint(x).astype(int), 0, a.shape[1] - 1)
    return a[r, c]


def delta_sigma_field(image: np.ndarray, *, F_per_pa: float, sign="auto",
                      centre_px: tuple[float, float] | None = None,
                      particle_diameter_px: float | None = None,
                      integration_diameters: float = 2.0, background: np.ndarray | None = None,
                      mask: np.ndarray | None = None) -> np.ndarray:
    """Per-pixel delta sigma' [Pa] of a darkfield blue-channel field (Fig. 8a).

    Args:
        image: blue intensity (rows, cols) [counts].
        F_per_pa: F [counts/Pa].
        sign: ``"auto"`` (from :func:`chain_anisotropy`; needs ``centre_px`` and
            ``particle_diameter_px``), +1, -1 or a (rows, cols) array of signs.
        background: unloaded intensity subtracted first.
        mask: the pack's pixels for the sign (see :func:`chain_anisotropy`, :func:`pack_mask`).
    """
    img = np.asarray(image, float)
    if background is not None:
        img = img - background
    if isinstance(sign, str):
        if sign != "auto":
            msg = f"sign = {sign!r} is not valid; valid are 'auto', +1, -1 or an array."
            raise ValueError(msg)
        if centre_px is None or particle_diameter_px is None:
            msg = "sign = 'auto' needs centre_px and particle_diameter_px."
            raise ValueError(msg)
        sign = chain_sign(chain_anisotropy(
            img, centre_px=centre_px, gradient_sigma_px=max(0.3 * particle_diameter_px, 1.0),
            integration_sigma_px=integration_diameters * particle_diameter_px, mask=mask))
    return delta_sigma_from_intensity(img, F_per_pa=F_per_pa, sign=sign)

