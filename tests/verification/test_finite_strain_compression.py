"""Steady fluid-driven compression (MacMinn, Dufresne & Wettlaufer 2016, PR Applied 5:014006).

Their uniaxial problem: a steady flux q through a soft layer of relaxed thickness L0, free at
the upstream face (sigma' = 0) and held by a rigid permeable wall, incompressible
constituents. Its reference here is the quadrature of docs/finite_strain.md
(:func:`photoporo.exact.finite_strain.fluid_driven_compression`) with this package's
neo-Hookean skeleton and normalised Kozeny-Carman k (their published numbers use their own
elastic law and are not compared). The radial model contains the problem as the thin-annulus
limit: an annulus X0 .. X0 + L0 with port flux q and b = 1 is the layer when L0/X0 -> 0.
Asserted: the radial steady reference tends to the uniaxial one at first order in L0/X0
(observed order 1 +- 0.1 over three halvings), and the discrete model in the thinnest
annulus matches the uniaxial wall compaction to within the curvature error (2 L0/X0 of
the strain).
"""

import math

import numpy as np
import pytest

from photoporo import Numerics, Parameters
from photoporo.exact.finite_strain import fluid_driven_compression, steady_injection
from photoporo.grid import RadialGrid
from photoporo.model.finite_strain import FiniteStrainNewton
from photoporo.model.transport import RelativePermeability

PRM = Parameters.paper()
L0, K0, ETA, Q_FLUX = 0.01, 1e-12, 1e-3, 2e-3  # [m, m^2, Pa s, m/s]


def _cartesian(law):
    return fluid_driven_compression(q=Q_FLUX, L0=L0, lam=PRM.lam, G=PRM.G, phi0=PRM.phi,
                                    k0=K0, eta=ETA, permeability=law)


def _radial(eps, law):
    X0 = L0 / eps
    Q = Q_FLUX * 2 * math.pi * PRM.h * X0
    return steady_injection(Q=Q, h=PRM.h, r0=X0, R=X0 + L0, lam=PRM.lam, G=PRM.G, b=1.0,
                            phi0=PRM.phi, M=1e30, k0=K0, eta=ETA, permeability=law)


@pytest.mark.parametrize("law", ["constant", "kozeny-carman"])
def test_thin_annulus_tends_to_the_uniaxial_layer(law):
    c = _cartesian(law)
    assert 0.85 < c.J_wall < 0.97  # a finite compaction
    eps = np.array([0.1, 0.05, 0.025, 0.0125])
    err = []
    for e in eps:
        ref = _radial(e, law)
        err.append(max(abs(ref.P_inj / c.delta_p - 1.0),
                       abs((1.0 + ref.du[-1] - c.J_wall) / (1.0 - c.J_wall))))
    orders = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    assert np.all(np.abs(orders - 1.0) < 0.1), (err, orders)


def test_discrete_model_reproduces_the_wall_compaction():
    law = "kozeny-carman"
    c = _cartesian(law)
    e = 0.0125
    X0 = L0 / e
    prm = Parameters.paper(S_wi=1.0, b=1.0, M=1e30, k0=K0, eta_w=ETA, r0=X0, R=X0 + L0,
                           Q=Q_FLUX * 2 * math.pi * PRM.h * X0)
    N = 200
    g = RadialGrid(prm.r0, prm.R, N)
    kr = RelativePermeability(prm)
    nw = FiniteStrainNewton(g, prm, Numerics(max_newton_iterations=100, skeleton="neo-hookean"), kr,
                            float(kr.mobility_total(1.0)), permeability=law)
    res = nw.solve(dt=1.0, P_old=0.0, u_old=np.zeros(N + 1), p_old=np.zeros(N),
                   S_old=np.ones(N), steady=True, fixed_S=True)
    assert res.converged
    assert abs(res.P_inj / c.delta_p - 1.0) < 2 * e
    # the last cell's J is the wall value plus half a cell of its gradient
    assert abs(res.J[-1] - c.J_wall) / (1.0 - c.J_wall) < 2 * e + 2.0 / N


def test_kozeny_carman_caps_the_flux_and_bounds_the_pressure_drop():
    """k(n) -> 0 at J = 1 - phi0: q_max = int k s'/(eta J) dJ / L0, drop -> -s(1 - phi0)."""
    from scipy.integrate import quad

    J_s = 1.0 - PRM.phi
    bound = -(PRM.G * (J_s**2 - 1.0) + PRM.lam * math.log(J_s)) / J_s

    def k(J):
        n = 1.0 - J_s / J
        return K0 * (1 - PRM.phi) ** 2 / PRM.phi**3 * n**3 / (1 - n) ** 2

    def ds(J):
        return PRM.G * (1 + 1 / J**2) + PRM.lam * (1 - math.log(J)) / J**2

    q_max = quad(lambda J: k(J) * ds(J) / (ETA * J), J_s, 1.0, epsrel=1e-12)[0] / L0
    drops = [fluid_driven_compression(q=f * q_max, L0=L0, lam=PRM.lam, G=PRM.G, phi0=PRM.phi,
                                      k0=K0, eta=ETA, permeability="kozeny-carman").delta_p
             for f in (0.5, 0.9, 0.99, 0.9999, 0.999999)]
    assert np.all(np.diff(drops) > 0) and drops[-1] < bound
    assert drops[-1] > 0.85 * bound
    with pytest.raises(ValueError, match="q = .* out of range"):
        fluid_driven_compression(q=1.01 * q_max, L0=L0, lam=PRM.lam, G=PRM.G, phi0=PRM.phi,
                                 k0=K0, eta=ETA, permeability="kozeny-carman")
