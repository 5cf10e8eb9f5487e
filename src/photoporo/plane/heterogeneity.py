"""The seeded random permeability field k / k0 of the plane model (the trigger of fingers).

A Gaussian random field Z (zero mean, unit variance, squared-exponential correlation
exp(-|x - y|^2 / (2 l_c^2)), l_c = ``heterogeneity_length``) is drawn on a Cartesian lattice
of spacing l_c / 4 that covers the cell (white noise filtered by a Gaussian kernel of width
l_c / sqrt(2) in Fourier space, then normalised), and sampled at the cell centres by bilinear
interpolation. The field therefore depends on the seed and on the physical lengths only, not
on the grid: refining the grid resolves the same permeability map. k is log-normal with mean
k0 and relative standard deviation ``k0_heterogeneity`` = CV:

.. math:: k/k_0 = \\exp(s Z - s^2/2),\\qquad s^2 = \\ln(1 + CV^2).

``k0_heterogeneity = 0`` gives k = k0 exactly (radial symmetry).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import map_coordinates

from .grid import PolarGrid


def permeability_multiplier(grid: PolarGrid, *, cv: float, length: float, seed: int,
                            ) -> np.ndarray:
    """k / k0 at the cell centres, shape (N, M) [-].

    Args:
        grid: the polar grid. cv: relative standard deviation of k [-].
        length: correlation length l_c [m]. seed: the random seed (numpy default_rng).
    """
    if cv == 0.0:
        return np.ones((grid.N, grid.M))
    h = length / 4.0
    n = int(math.ceil(2.0 * grid.R / h)) + 8
    rng = np.random.default_rng(seed)
    white = rng.standard_normal((n, n))
    kx = 2.0 * math.pi * np.fft.fftfreq(n, d=h)
    k2 = kx[:, None] ** 2 + kx[None, :] ** 2
    # Gaussian filter: the covariance of the result is exp(-|dx|^2 / (2 l_c^2))
    filt = np.exp(-0.25 * k2 * length**2)
    Z = np.real(np.fft.ifft2(np.fft.fft2(white) * filt))
    Z = (Z - Z.mean()) / Z.std()
    x, y = grid.centres_xy
    ix = (x + grid.R) / h + 4.0
    iy = (y + grid.R) / h + 4.0
    z = map_coordinates(Z, [ix.ravel(), iy.ravel()], order=1, mode="wrap").reshape(x.shape)
    s2 = math.log1p(cv * cv)
    return np.exp(math.sqrt(s2) * z - 0.5 * s2)
