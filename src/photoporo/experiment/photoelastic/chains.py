"""The sign of delta sigma' from the force-chain direction: polar structure tensor of the
normalised darkfield texture, anisotropy index, per-particle samples, signed field."""

from __future__ import annotations

import functools
import math

import numpy as np
import pandas as pd
from scipy import ndimage

from .intensity import delta_sigma_from_intensity

FFT_SIGMA_PX = 4.0  # Gaussians wider than this are applied in Fourier space [px]
SIGN_CONFIDENCE_MIN = 0.1  # |a| below which the automatic sign is left unset [-]


def smooth(image: np.ndarray, sigma_px: float) -> np.ndarray:
    """Gaussian smoothing (zero outside the image) whose cost does not grow with ``sigma_px``.

    Narrow kernels (sigma <= ``FFT_SIGMA_PX``) use :func:`scipy.ndimage.gaussian_filter`.
    Wider ones average the image over f x f blocks, f = floor(sigma / 4) (a box of variance
    f^2/12, taken off the Gaussian's so the total is sigma^2), smooth the f-times smaller
    image with sigma' = sqrt(sigma^2 - f^2/12) / f >= 4 cells, and interpolate back
    (bilinear): the work is ~N / f^2 and the result differs from the exact filter by
    O((f / sigma)^2) < 1 % of its curvature term. Zero padding is what the normalised
    convolutions here (image x mask / mask) expect.
    """
    img = np.asarray(image, float)
    if sigma_px <= FFT_SIGMA_PX:
        return ndimage.gaussian_filter(img, sigma_px, mode="constant")
    f = max(1, int(sigma_px // 4))
    small = block_mean(img, f)
    s = np.sqrt(max(sigma_px**2 - f**2 / 12.0, 1e-12)) / f
    return upsample(ndimage.gaussian_filter(small, s, mode="constant"), f, img.shape)


def block_sum(image: np.ndarray, f: int) -> np.ndarray:
    """Sum over f x f blocks in ``image``'s own dtype (the last partial blocks padded with
    zeros): f strided row sums, then f column sums (two passes over the image)."""
    img = np.asarray(image)
    H, W = img.shape
    Hp, Wp = -(-H // f) * f, -(-W // f) * f
    if (Hp, Wp) != (H, W):
        pad = np.zeros((Hp, Wp), img.dtype)
        pad[:H, :W] = img
        img = pad
    rows = img[0::f].copy()
    for i in range(1, f):
        rows += img[i::f]
    out = rows[:, 0::f].copy()
    for j in range(1, f):
        out += rows[:, j::f]
    return out


def block_mean(image: np.ndarray, f: int) -> np.ndarray:
    """Mean over f x f blocks (the last partial blocks padded with zeros)."""
    img = np.asarray(image, float)
    if f == 1:
        return img
    return block_sum(img, f) / float(f * f)


def block_majority(mask: np.ndarray, f: int) -> np.ndarray:
    """f x f blocks more than half of whose pixels are True (the mean of the zero-padded
    mask over the block above 0.5), counted in integers."""
    m = np.asarray(mask, bool)
    if f == 1:
        return m.copy()
    return 2 * block_sum(m.astype(np.int32), f) > f * f


def upsample(small: np.ndarray, f: int, shape: tuple[int, int], *,
             keep: np.ndarray | None = None, compiled: bool = True) -> np.ndarray:
    """Bilinear interpolation of a block grid (block centres at (i + 0.5) f - 0.5) back to
    pixels, separable: along the columns on the block rows, then along the rows; 0 outside
    ``keep`` (a boolean mask of ``shape``) if given. ``compiled``: one numba pass
    (:func:`.gradient_numba.bilinear_rows`); else numpy (row gathers), the reference."""
    if f == 1:
        out = np.array(np.asarray(small, float)[: shape[0], : shape[1]])
        if keep is not None:
            out[~np.asarray(keep, bool)] = 0.0
        return out
    H, W = shape

    def axis_weights(n, m):
        pos = np.clip((np.arange(n) + 0.5) / f - 0.5, 0.0, m - 1.0)
        i0 = np.minimum(np.floor(pos).astype(np.int64), max(m - 2, 0))
        return i0, pos - i0

    sm = np.pad(np.asarray(small, float), ((0, 1), (0, 1)), mode="edge")
    j0, wc = axis_weights(W, sm.shape[1] - 1)
    i0, wr = axis_weights(H, sm.shape[0] - 1)
    if compiled:
        from .gradient_numba import bilinear_rows

        k = np.zeros((0, 0), bool) if keep is None else np.ascontiguousarray(keep, bool)
        return bilinear_rows(sm, i0, wr, j0, wc, k)
    tmp = sm[:, j0] * (1 - wc)[None] + sm[:, j0 + 1] * wc[None]
    out = tmp[i0]
    out *= (1 - wr)[:, None]
    low = tmp[i0 + 1]
    low *= wr[:, None]
    out += low
    if keep is not None:
        out[~np.asarray(keep, bool)] = 0.0
    return out


@functools.lru_cache(maxsize=2)
def polar_axes(shape: tuple[int, int], cx: float, cy: float
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rho, e_r rows, e_r cols) of every pixel about (cx, cy) [px], read-only, computed once
    per frame geometry (rho = 0 gives e_r = (dy, dx) / 1 = 0)."""
    rows, cols = np.indices(tuple(shape), dtype=float)
    dy, dx = rows - cy, cols - cx
    rho = np.hypot(dx, dy)
    safe = np.where(rho == 0, 1.0, rho)
    out = (rho, dy / safe, dx / safe)
    for a in out:
        a.flags.writeable = False
    return out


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
    _, er_r, er_c = polar_axes(img.shape, float(centre_px[0]), float(centre_px[1]))
    g_r = g_row * er_r + g_col * er_c
    g_t = -g_row * er_c + g_col * er_r
    if weights is None:
        return (smooth(g_r**2, integration_sigma_px),
                smooth(g_t**2, integration_sigma_px))
    w = np.asarray(weights, float)
    den = smooth(w, integration_sigma_px)
    den = np.where(den > 0, den, 1.0)
    return (smooth(g_r**2 * w, integration_sigma_px) / den,
            smooth(g_t**2 * w, integration_sigma_px) / den)


def pack_mask(shape: tuple[int, int], x_px, y_px, *, particle_diameter_px: float,
              reach: float = 0.75) -> np.ndarray:
    """Pixels within ``reach`` x d of a particle centre: the pack, with its pores, without the
    port, the wall gap and the outside of the cell.

    Distances are from each centre's nearest pixel, as ``distance_transform_edt(seeds) <=
    reach d`` with the seeds at those pixels (:func:`pack_mask_edt`, the reference): the same
    disks of integer offsets are drawn directly, one horizontal run per particle and stencil
    row (a difference image summed along the rows), at a fraction of the transform's cost.
    """
    H, W = (int(v) for v in tuple(shape)[:2])
    rad = float(reach) * float(particle_diameter_px)
    r = np.clip(np.rint(np.asarray(y_px, float)).astype(np.int64), 0, H - 1)
    c = np.clip(np.rint(np.asarray(x_px, float)).astype(np.int64), 0, W - 1)
    if r.size == 0 or not rad >= 0:
        return np.zeros((H, W), bool)
    h = int(math.floor(rad))
    off = np.arange(-h, h + 1)
    inside = np.sqrt((off[:, None] ** 2 + off[None, :] ** 2).astype(float)) <= rad
    half = (inside.sum(axis=1) - 1) // 2  # the stencil row's half-width [px]
    rows = r[:, None] + off[None, :]
    ok = (rows >= 0) & (rows < H)
    lo = np.maximum(c[:, None] - half[None, :], 0)
    hi = np.minimum(c[:, None] + half[None, :], W - 1)
    rows, lo, hi = rows[ok], lo[ok], hi[ok]
    n = H * (W + 1)
    diff = (np.bincount(rows * (W + 1) + lo, minlength=n)
            - np.bincount(rows * (W + 1) + hi + 1, minlength=n))
    return np.cumsum(diff.reshape(H, W + 1), axis=1)[:, :W] > 0


def pack_mask_edt(shape: tuple[int, int], x_px, y_px, *, particle_diameter_px: float,
                  reach: float = 0.75) -> np.ndarray:
    """:func:`pack_mask` by the Euclidean distance transform of the seed pixels (reference)."""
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
        sm = smooth(img, sigma_px)
        mask = sm > min_fraction * max(float(sm.max()), 1e-300)
    m = np.asarray(mask, float)
    num = smooth(img * m, sigma_px)
    den = smooth(m, sigma_px)
    with np.errstate(invalid="ignore", divide="ignore"):
        local = num / den
        out = np.where((m > 0) & (local > 0), img / np.where(local > 0, local, 1.0) - 1.0, 0.0)
    return out


def radial_detrend(image: np.ndarray, *, centre_px: tuple[float, float], mask: np.ndarray,
                   degree: int = 2) -> np.ndarray:
    """``image`` divided by a smooth fit of its radial decay: log I against log r, a
    polynomial of ``degree`` fitted to the 1-px azimuthal means inside ``mask``.

    |delta sigma'| falls like r^-2 from the port: neighbours along the radius differ in
    brightness, which would read as texture across the radius (circumferential chains) where
    there are none. A power law is exactly linear in log r; a quadratic in log r cannot follow
    a ring texture of a few diameters' wavelength, which survives.
    """
    img = np.asarray(image, float)
    m = np.asarray(mask, bool) & (img > 0)
    r = polar_axes(img.shape, float(centre_px[0]), float(centre_px[1]))[0]
    if m.sum() < 10:
        return img
    b = r[m].astype(int)
    n = np.bincount(b)
    s = np.bincount(b, weights=np.log(img[m]))
    good = n > 0
    rb = np.flatnonzero(good) + 0.5
    if len(rb) <= degree + 1:
        return img
    coef = np.polynomial.polynomial.polyfit(np.log(rb), s[good] / n[good], degree,
                                            w=np.sqrt(n[good]))
    trend = np.exp(np.polynomial.polynomial.polyval(np.log(np.maximum(r, 0.5)), coef))
    return np.where(m, img / trend, 0.0)


def chain_anisotropy(image: np.ndarray, *, centre_px: tuple[float, float],
                     gradient_sigma_px: float = 2.0, integration_sigma_px: float = 10.0,
                     normalise_sigma_px: float | None = None, mask: np.ndarray | None = None
                     ) -> np.ndarray:
    """Force-chain orientation index a in [-1, 1] per pixel, from the intensity texture.

    .. math:: a = \\frac{\\langle g_r^2\\rangle - \\langle g_\\theta^2\\rangle}
                        {\\langle g_r^2\\rangle + \\langle g_\\theta^2\\rangle}

    computed on the relative fluctuation :func:`normalised_texture` of the radially detrended
    image (:func:`radial_detrend`), so that the overall radial decay of the intensity and
    the pack's edges do not count. Bright chains vary across, not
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

    With a gradient scale of 5 px or more the image and mask are first averaged over q x q
    blocks, q = floor(gradient_sigma_px / 2.5), and all scales divided by q (the texture is
    resolved on q-pixel blocks; the cost falls by q^2 and no longer grows with d).
    """
    norm = 0.75 * integration_sigma_px if normalise_sigma_px is None else normalise_sigma_px
    q = int(gradient_sigma_px // 2.5)
    if q >= 2:  # the texture is smooth on the gradient scale: work on q x q blocks
        img = block_mean(image, q)
        m_small = None if mask is None else block_majority(mask, q)
        c = ((centre_px[0] + 0.5) / q - 0.5, (centre_px[1] + 0.5) / q - 0.5)
        a = chain_anisotropy(img, centre_px=c, gradient_sigma_px=gradient_sigma_px / q,
                             integration_sigma_px=integration_sigma_px / q,
                             normalise_sigma_px=norm / q, mask=m_small)
        return upsample(a, q, np.shape(image), keep=mask)
    if mask is None:
        sm = smooth(np.asarray(image, float), norm)
        mask = sm > 0.05 * max(float(sm.max()), 1e-300)
    mask = np.asarray(mask, bool)
    tex = normalised_texture(radial_detrend(image, centre_px=centre_px, mask=mask),
                             sigma_px=norm, mask=mask)
    # gradients within 2 sigma of the mask's edge see the edge, not the chains: leave them out
    inner = ndimage.distance_transform_edt(mask) > 2.0 * gradient_sigma_px
    m = inner.astype(float)
    Jr, Jt = polar_structure_tensor(tex, centre_px=centre_px,
                                    gradient_sigma_px=gradient_sigma_px,
                                    integration_sigma_px=integration_sigma_px, weights=m)
    tot = Jr + Jt
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where((tot > 0) & mask, (Jr - Jt) / np.where(tot > 0, tot, 1.0), 0.0)


def chain_sign(anisotropy, *, threshold: float = 0.0, unset=0.0) -> np.ndarray:
    """+1 where a > threshold (circumferential chains), -1 where a < -threshold, else
    ``unset`` (0, or NaN to leave delta sigma' unset where the sign is not known).

    The confidence of the sign is |a|; :data:`SIGN_CONFIDENCE_MIN` = 0.1 is the threshold the
    analysis uses (with synthetic chain textures |a| is 0.3-0.6 where the chains are
    resolved and falls below 0.1 where they are not, e.g. within ~2 d of the port).
    """
    a = np.asarray(anisotropy, float)
    return np.where(a > threshold, 1.0, np.where(a < -threshold, -1.0, unset))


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

