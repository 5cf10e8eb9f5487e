"""Synthetic photographs with the looks that defeated the interior-based detectors.

Real light-field photographs of photoelastic disks (``../shared/data/real-photoelastic``)
showed what a synthetic disk of one radial profile does not: dark, asymmetric fringes that fill
a loaded disk, scratches across disks, JPEG blocks, and disks whose interior is as dark as
their rim. :func:`render_photo` draws colour frames of disks at known sub-pixel centres with
these looks (``PHOTO_LOOKS``):

``"lightfield"``
    cyan disks with a dark outline on a bright background; inside, dark fringes
    I = 0.25 + 0.75 cos^2(pi N) of a fringe order N = n_j (rho/R)^2 (1 + cos 2(theta - phi_j))
    + 0.5 n_j (rho/R) cos(theta - phi_j) (one lobe stronger: asymmetric), n_j random in [1, 4];
``"scratched"``
    evenly lit disks crossed by 1-3 dark scratches each (random chords, 1-2 px wide);
``"dark_interior"``
    the most loaded disks of a PeGS sequence: the interior as dark as the outline, a bright
    1-2 px band just inside the rim (the only trace of the disk's edge) and dense fringes;

and ``jpeg=Q`` re-encodes the frame as JPEG of quality Q (8 x 8 blocks, chroma subsampling).
Every disk is anti-aliased by 4 x 4 supersampling. Returns RGB uint8.
"""

from __future__ import annotations

import io

import numpy as np
from scipy import ndimage

PHOTO_LOOKS = ("lightfield", "scratched", "dark_interior")
BACKGROUND_RGB = (225.0, 235.0, 232.0)  # bright light-field background [counts]
DISK_RGB = (90.0, 190.0, 185.0)  # cyan disk [counts]
OUTLINE_RGB = (40.0, 70.0, 70.0)  # dark outline of a disk [counts]


def render_photo(x_px, y_px, diameter_px, *, shape: tuple[int, int], look: str = "lightfield",
                 rng: np.random.Generator, jpeg: int | None = None, blur_sigma_px: float = 0.7,
                 noise_std: float = 3.0, outline_px: float = 2.5) -> np.ndarray:
    """A colour photograph of disks (rows, cols, 3) uint8 with a known truth.

    Args:
        x_px, y_px: centres (column, row) [px]. diameter_px: one d or one per disk [px].
        shape: (rows, cols) [px]. look: one of ``PHOTO_LOOKS``. rng: for fringes, scratches,
            noise. jpeg: JPEG quality 1-95, or None for none. blur_sigma_px: optics [px].
        noise_std: sensor noise [counts]. outline_px: width of the dark outline [px].
    """
    if look not in PHOTO_LOOKS:
        msg = f"look = {look!r} is not valid; valid are {', '.join(PHOTO_LOOKS)}."
        raise ValueError(msg)
    if jpeg is not None and not 1 <= int(jpeg) <= 95:
        msg = f"jpeg = {jpeg!r} is out of range; valid range is 1-95 (JPEG quality)."
        raise ValueError(msg)
    x = np.asarray(x_px, float)
    y = np.asarray(y_px, float)
    d = np.broadcast_to(np.asarray(diameter_px, float), x.shape)
    ss = 4
    out = np.empty((shape[0], shape[1], 3))
    out[:] = BACKGROUND_RGB
    for j in range(len(x)):
        R = 0.5 * d[j]
        h = int(np.ceil(R)) + 2
        r0, r1 = max(0, int(y[j]) - h), min(shape[0], int(y[j]) + h + 1)
        c0, c1 = max(0, int(x[j]) - h), min(shape[1], int(x[j]) + h + 1)
        if r0 >= r1 or c0 >= c1:
            continue
        rr, cc = np.meshgrid((np.arange(r0 * ss, r1 * ss) + 0.5) / ss - 0.5,
                             (np.arange(c0 * ss, c1 * ss) + 0.5) / ss - 0.5, indexing="ij")
        dx, dy = cc - x[j], rr - y[j]
        rho = np.hypot(dx, dy)
        inside = rho <= R
        if not inside.any():
            continue
        th = np.arctan2(dy, dx)
        phi = rng.uniform(0, 2 * np.pi)
        n = rng.uniform(1.0, 4.0) * (2.5 if look == "dark_interior" else 1.0)
        s = rho / R
        N = n * s**2 * (1 + np.cos(2 * (th - phi))) + 0.5 * n * s * np.cos(th - phi)
        fringe = 0.25 + 0.75 * np.cos(np.pi * N) ** 2
        base = np.array(DISK_RGB)
        if look == "scratched":
            val = np.broadcast_to(base, rho.shape + (3,)).copy()
        else:
            val = base * fringe[..., None]
        if look == "dark_interior":
            val = val * 0.35
            band = inside & (rho > R - outline_px - 1.5) & (rho <= R - outline_px)
            val[band] = DISK_RGB
        if look == "scratched":
            for _ in range(rng.integers(1, 4)):
                a, b = rng.uniform(0, 2 * np.pi, 2)
                p0 = np.array([x[j] + R * np.cos(a), y[j] + R * np.sin(a)])
                p1 = np.array([x[j] + R * np.cos(b), y[j] + R * np.sin(b)])
                t = p1 - p0
                L = np.hypot(*t) + 1e-9
                dist = np.abs((cc - p0[0]) * t[1] - (rr - p0[1]) * t[0]) / L
                val[dist < rng.uniform(0.5, 1.0)] *= 0.45
        outline = inside & (rho > R - outline_px)
        val[outline] = OUTLINE_RGB
        # coverage-weighted mean of the sub-samples per pixel (disks do not overlap)
        hh, ww = r1 - r0, c1 - c0
        cov = inside.reshape(hh, ss, ww, ss).mean(axis=(1, 3))[..., None]
        col = (val * inside[..., None]).reshape(hh, ss, ww, ss, 3).sum(axis=(1, 3)) / (
            np.maximum(cov, 1e-12) * ss * ss)
        sl = out[r0:r1, c0:c1]
        sl[:] = sl * (1 - cov) + cov * col
    if blur_sigma_px > 0:
        out = ndimage.gaussian_filter(out, (blur_sigma_px, blur_sigma_px, 0))
    out = out + rng.normal(0.0, noise_std, out.shape)
    out = np.clip(np.rint(out), 0, 255).astype(np.uint8)
    if jpeg is not None:
        import imageio.v3 as iio

        buf = iio.imwrite("<bytes>", out, extension=".jpg", quality=int(jpeg))
        out = np.asarray(iio.imread(io.BytesIO(buf), extension=".jpg"))
    return out
