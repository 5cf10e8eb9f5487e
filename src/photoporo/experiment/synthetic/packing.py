"""Synthetic packings: frame geometry, metre/pixel conversion and dense disk monolayers."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd


def image_geometry(cell_radius_m: float, pixel_size_m: float, *, margin_px: int = 8
                   ) -> tuple[tuple[int, int], tuple[float, float]]:
    """Frame shape (rows, cols) and centre (x_px, y_px) of a square frame holding the cell."""
    half = math.ceil(cell_radius_m / pixel_size_m) + margin_px
    n = 2 * half + 1
    return (n, n), (float(half), float(half))


def metres_to_pixels(x_m, y_m, *, centre_px: tuple[float, float], pixel_size_m: float):
    """(x_px, y_px) image coordinates of metric positions (y up) about ``centre_px``."""
    return (centre_px[0] + np.asarray(x_m) / pixel_size_m,
            centre_px[1] - np.asarray(y_m) / pixel_size_m)


def pixels_to_metres(x_px, y_px, *, centre_px: tuple[float, float], pixel_size_m: float):
    """Metric positions (x_m, y_m), y up, of image coordinates about ``centre_px``."""
    return ((np.asarray(x_px) - centre_px[0]) * pixel_size_m,
            (centre_px[1] - np.asarray(y_px)) * pixel_size_m)


def disk_packing(*, cell_radius_m: float = 0.053, particle_diameter_m=2.0e-3,
                 port_radius_m: float = 4.0e-3, packing_fraction: float = 0.83,
                 size_fractions=None, rng: np.random.Generator | None = None) -> pd.DataFrame:
    """A dense monolayer of equal disks filling the annulus port_radius < r < cell_radius.

    A triangular lattice with the spacing that gives ``packing_fraction``, rotated and shifted at
    random, each disk jittered inside its free space (so disks never overlap). With the paper's
    numbers this gives about 2,300 disks.

    Args:
        cell_radius_m: cell radius R [m]. particle_diameter_m: disk diameter d [m].
        port_radius_m: injection-port radius r0 [m], kept free of disks.
        packing_fraction: 2-D packing fraction, in (0, 0.9069) (the triangular lattice's).
        size_fractions: with several diameters (a sequence ``particle_diameter_m``), the
            number fraction of each (default equal). The lattice spacing is set by the largest
            size; each site takes a random class and is jittered inside its own free space,
            (a - d_i)/2, so that no two disks overlap.
        rng: numpy random generator (seeded for reproducibility).

    Returns:
        DataFrame with columns ``particle`` (int), ``X_m``, ``Y_m`` [m] (about the centre, y up)
        and ``d_m`` [m] (each disk's diameter).
    """
    hex_max = math.pi / (2.0 * math.sqrt(3.0))
    if not 0.0 < packing_fraction < hex_max:
        msg = (f"packing_fraction = {packing_fraction:g} is out of range; valid range is "
               f"(0, {hex_max:.4f}).")
        raise ValueError(msg)
    rng = np.random.default_rng() if rng is None else rng
    sizes = np.sort(np.atleast_1d(np.asarray(particle_diameter_m, float)))
    d = float(sizes.max())
    a = d * math.sqrt(hex_max / packing_fraction)  # lattice spacing
    n = math.ceil(cell_radius_m / a) + 2
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    x = a * (i + 0.5 * j) + rng.uniform(0, a)
    y = a * (math.sqrt(3.0) / 2.0) * j + rng.uniform(0, a)
    th = rng.uniform(0, 2 * math.pi)
    X = (x * math.cos(th) - y * math.sin(th)).ravel()
    Y = (x * math.sin(th) + y * math.cos(th)).ravel()
    frac = (np.full(len(sizes), 1.0 / len(sizes)) if size_fractions is None
            else np.asarray(size_fractions, float) / np.sum(size_fractions))
    d_each = (rng.choice(sizes, size=X.size, p=frac) if len(sizes) > 1
              else np.full(X.size, d))
    jitter = 0.5 * (a - d_each) * np.sqrt(rng.uniform(0, 1, X.size))
    phi = rng.uniform(0, 2 * math.pi, X.size)
    X = X + jitter * np.cos(phi)
    Y = Y + jitter * np.sin(phi)
    r = np.hypot(X, Y)
    keep = (r >= port_radius_m + d_each / 2) & (r <= cell_radius_m - d_each / 2)
    return pd.DataFrame({"particle": np.arange(int(keep.sum())), "X_m": X[keep], "Y_m": Y[keep],
                         "d_m": d_each[keep]})
