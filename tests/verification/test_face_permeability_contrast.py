"""Finite strain: the Darcy flux through a face between cells of very different porosity.

Across a sharp porosity contrast the face permeability must be the *harmonic* mean of the two
cells' k(n): two half-cells in series are two resistances in series. The reference is the
exact steady radial flux of a two-layer annulus, written here from its textbook formula, not
from the model: between the cell centres r_i < r_f < r_j, with k_i on [r_i, r_f] and k_j on
[r_f, r_j] and the total mobility lambda = k / eta_o of the oil alone (S_w = 0),

.. math:: F = \\frac{p_i - p_j}{\\ln(r_f / r_i) / k_i + \\ln(r_j / r_f) / k_j}
          \\,\\frac{1}{\\eta_o}      \\quad\\text{(per } 2\\pi h\\text{)},

with Kozeny-Carman k(n) = k0 (1 - phi0)^2 / phi0^3 n^3 / (1 - n)^2 and, with no
displacement (J = 1), n = phi0 + p / M. The model's two-point flux r_f / (r_j - r_i) k_face
(p_i - p_j) / eta_o is the *planar* series resistance of the two half-cells (width
delta = dr/2 each). Expanding the logarithms, ln(r_f/r_i) = delta/r_f (1 + delta/(2 r_f) + ...)
and ln(r_j/r_f) = delta/r_f (1 - delta/(2 r_f) + ...): with equal k the first-order terms
cancel, but across a contrast they do not, and the relative difference is
(delta / (2 r_f)) (k_i - k_j)/(k_i + k_j) + O((dr/r)^2), at most dr / (4 r_f). The tolerance
is dr / (2 r_f) (twice that bound), and the observed order under refinement is 1 (a finding:
a log-weighted transmissibility would make the face flux exact in radial geometry; model/ is
not edited here). An arithmetic mean of k would be off by (k_i + k_j)^2 / (4 k_i k_j) - 1,
about 100 for the contrast used here, far outside the tolerance.
The test calls only the model's public residual (model/ is not edited).
"""

from __future__ import annotations

import numpy as np
import pytest

from photoporo.grid import RadialGrid
from photoporo.model.finite_strain import FiniteStrainNewton
from photoporo.model.transport import RelativePermeability
from photoporo.parameters import Numerics, Parameters

N_LEFT, N_RIGHT = 0.5, 0.1  # current porosity of the two layers [-]: a factor 400 in k


def _kc(n: float, k0: float, phi0: float) -> float:
    """Kozeny-Carman permeability [m^2], written here independently of the model."""
    return k0 * (1.0 - phi0) ** 2 / phi0**3 * n**3 / (1.0 - n) ** 2


def _face_flux(cells: int) -> tuple[float, float, float]:
    """(model flux, reference flux, dr / r_f) through the face at r = (r0 + R) / 2."""
    prm = Parameters.paper(M=1.0e6)
    g = RadialGrid(prm.r0, prm.R, cells)
    kr = RelativePermeability(prm)
    nw = FiniteStrainNewton(g, prm, Numerics(), kr, None, permeability="kozeny-carman")
    N = cells
    f = N // 2  # face index between cells f-1 and f, at the middle of the annulus
    n = np.where(np.arange(N) < f, N_LEFT, N_RIGHT)
    p = prm.M * (n - prm.phi)  # J = 1, so n = phi0 + p/M
    x = nw.pack(0.0, np.zeros(N + 1), p, np.zeros(N))
    up = np.concatenate([[0], np.arange(N - 1), [N - 1]])  # flow outward: upwind = left cell
    out = nw.residual(x[None, :], dt=1.0, P_old=0.0, r0_old=prm.r0,
                      phiL_old=prm.phi + p / prm.M, S_old=np.zeros(N), up=up,
                      inj_in=False, out_in=True, steady=True)
    F = out[4][0]
    rf, ri, rj = g.r_node[f], g.r[f - 1], g.r[f]
    ki, kj = _kc(N_LEFT, prm.k0, prm.phi), _kc(N_RIGHT, prm.k0, prm.phi)
    ref = (p[f - 1] - p[f]) / (np.log(rf / ri) / ki + np.log(rj / rf) / kj) / prm.eta_o
    return float(F[f]), float(ref), float(g.dr[0] / rf)


@pytest.mark.parametrize("cells", [20, 40])
def test_flux_across_a_sharp_porosity_contrast_is_the_series_resistance(cells):
    model, ref, h = _face_flux(cells)
    assert abs(model / ref - 1.0) < 0.5 * h, (model, ref)


def test_the_two_point_flux_converges_to_it_at_first_order():
    errs, hs = [], []
    for cells in (20, 40, 80, 160):
        model, ref, h = _face_flux(cells)
        errs.append(abs(model / ref - 1.0))
        hs.append(h)
    order = np.diff(np.log(errs)) / np.diff(np.log(hs))
    assert np.all(np.abs(order - 1.0) < 0.05), (errs, order)
