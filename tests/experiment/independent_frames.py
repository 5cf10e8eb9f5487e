"""Frames drawn by a route independent of photoporo's renderer (scikit-image), for the tests.

Disks are drawn with :func:`skimage.draw.disk` on a 4x supersampled canvas (so the edge is
anti-aliased by area, not by the analytic coverage photoporo uses), averaged down
(:func:`skimage.transform.downscale_local_mean`), blurred with :func:`skimage.filters.gaussian`
and given Gaussian noise. The profiles differ from photoporo's: a sphere-shaded dark particle,
a Gaussian lens spot of another width, a flat disk, a bright disk with a sharp dark rim.
Positions come from a random sequential addition here, not from photoporo's lattice packing.
"""

import numpy as np
from skimage.draw import disk
from skimage.filters import gaussian
from skimage.transform import downscale_local_mean

LOOKS = ("lens", "flat", "rim", "dark")


def random_pack(n_target: int, d_px: float, size_px: int, rng, *, tries: int = 6000):
    """Random sequential addition of non-overlapping disks (gap >= 0.05 d) in a square."""
    pts = np.empty((0, 2))
    lo, hi = 1.5 * d_px, size_px - 1.5 * d_px
    for p in rng.uniform(lo, hi, (tries, 2)):
        if len(pts) == 0 or np.min(((pts - p) ** 2).sum(axis=1)) >= (1.05 * d_px) ** 2:
            pts = np.vstack([pts, p])
            if len(pts) >= n_target:
                break
    return pts


def draw(xy, d_px, size_px, look, rng, *, ss=4, blur=1.0, noise=3.0):
    """A greyscale uint8 frame of disks at ``xy`` (x = column, y = row, pixel centres)."""
    big = np.full((size_px * ss, size_px * ss), {"flat": 25.0, "rim": 128.0, "dark": 230.0,
                                                 "lens": 10.0}[look])
    R = 0.5 * d_px * ss
    for x, y in xy:
        cx, cy = (x + 0.5) * ss - 0.5, (y + 0.5) * ss - 0.5
        rr, cc = disk((cy, cx), R, shape=big.shape)
        rho2 = ((rr - cy) ** 2 + (cc - cx) ** 2) / R**2
        if look == "flat":
            big[rr, cc] = 190.0
        elif look == "rim":
            big[rr, cc] = np.where(rho2 < 0.78**2, 225.0, 35.0)
        elif look == "dark":
            big[rr, cc] = 45.0 + 70.0 * np.sqrt(np.clip(1 - rho2, 0, 1))
        else:
            big[rr, cc] = 30.0 + 200.0 * np.exp(-rho2 / (2 * 0.35**2))
    img = downscale_local_mean(big, (ss, ss))
    img = gaussian(img, blur, preserve_range=True)
    img = img + rng.normal(0.0, noise, img.shape)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)
