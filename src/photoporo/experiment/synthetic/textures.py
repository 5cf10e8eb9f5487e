"""Synthetic force-chain textures: stripe patterns and per-particle chain brightness factors."""

from __future__ import annotations

import math

import numpy as np


def stripe_texture(shape: tuple[int, int], centre_px: tuple[float, float], *,
                   orientation: str, wavelength_px: float = 12.0) -> np.ndarray:
    """A stripe pattern in [0, 1] imitating force chains: concentric rings or radial spokes.

    ``"circumferential"`` draws rings (chains along the hoop direction, the paper's positive
    delta sigma'); ``"radial"`` draws spokes with the given wavelength at mid radius
    (chains along the radius, negative delta sigma').
    """
    rows, cols = np.indices(shape, dtype=float)
    dx, dy = cols - centre_px[0], rows - centre_px[1]
    rho = np.hypot(dx, dy)
    if orientation == "circumferential":
        return 0.5 * (1.0 + np.cos(2 * math.pi * rho / wavelength_px))
    if orientation == "radial":
        n = max(4, round(2 * math.pi * (0.5 * min(shape) / 2) / wavelength_px))
        return 0.5 * (1.0 + np.cos(n * np.arctan2(dy, dx)))
    msg = (f"orientation = {orientation!r} is not valid; valid are 'circumferential', "
           "'radial'.")
    raise ValueError(msg)


def chain_texture(X_m, Y_m, sign, *, contrast: float = 0.5, wavelength_m: float = 6e-3,
                  cell_radius_m: float = 0.053) -> np.ndarray:
    """Per-particle brightness factor 1 + c cos(phi) imitating force chains.

    Where ``sign`` > 0 the chains are circumferential rings, phi = 2 pi r / wavelength; where
    ``sign`` < 0 they are radial spokes, phi = n theta with n = round(pi R / wavelength) (the
    wavelength at mid radius R/2). The factor averages to 1 over a ring, so it leaves the mean
    intensity at a radius unchanged.
    """
    if not 0.0 <= contrast < 1.0:
        msg = f"contrast = {contrast!r} is out of range; valid range is [0, 1)."
        raise ValueError(msg)
    X_m, Y_m = np.asarray(X_m, float), np.asarray(Y_m, float)
    r, th = np.hypot(X_m, Y_m), np.arctan2(Y_m, X_m)
    n = max(1, round(math.pi * cell_radius_m / wavelength_m))
    phi = np.where(np.asarray(sign) < 0, n * th, 2 * math.pi * r / wavelength_m)
    return 1.0 + contrast * np.cos(phi)
