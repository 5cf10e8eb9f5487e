"""Plane model, the damage law (issue 18, test 4).

1. Homogeneous uniaxial tension: sigma = g(d) E0 eps with d the homogeneous solution of the
   PF-CZM damage equation; the response peaks at sigma_c whatever the length ell (Wu 2017's
   design: a1 = 4 E0 G_f / (pi ell sigma_c^2)), then softens to zero.
2. The pressurised hole (drained, clamped outer wall): damage starts at the port pressure at
   which the largest principal stress reaches sigma_c. On the grid the driving force is read at
   the first cell centres, half a cell from r0, so the discrete onset pressure converges to the
   Lame value at first order in dr.
"""

from __future__ import annotations

import numpy as np
import pytest

from photoporo.exact.michell import michell_annulus
from photoporo.plane.damage import CohesiveDamage, principal_max, sigma_c_from_polymer
from photoporo.plane.grid import PolarGrid
from photoporo.plane.mechanics import MechanicsOperators, solve_static

E0, SIGMA_C = 1.2e5, 3.0e4  # [Pa]


@pytest.mark.parametrize("ell", [0.5e-3, 1e-3, 2e-3, 4e-3])
def test_homogeneous_tension_peaks_at_sigma_c(ell):
    """max over a strain sweep of g(d(eps)) E0 eps equals sigma_c to 1e-6 relative.

    G_f is held fixed (its smallest valid value for the largest ell), so a1 changes eightfold
    across the lengths. The sweep steps the strain by 1e-7 of the peak strain near the peak,
    so the sampled maximum is below the true one by at most ~1e-7 relative; 1e-6 leaves room
    for the bisection tolerance of the local damage (1e-13).
    """
    G_f = 0.5 * np.pi * 4e-3 * SIGMA_C**2 / E0
    law = CohesiveDamage(E0=E0, sigma_c=SIGMA_C, G_f=G_f, ell=ell)
    eps_c = SIGMA_C / E0
    eps = eps_c * np.concatenate([np.linspace(0.0, 0.999, 200),
                                  np.linspace(0.999, 1.001, 20001), np.linspace(1.001, 30.0, 2000)])
    H = law.history(np.zeros_like(eps), E0 * eps)
    d = law.local_damage(H)
    sigma = law.g(d) * E0 * eps
    assert abs(sigma.max() / SIGMA_C - 1.0) < 1e-6
    assert np.all(d[eps < eps_c] == 0.0)  # no damage before the strength is reached
    assert np.all(np.diff(d) >= 0.0)
    assert sigma[-1] < 0.05 * SIGMA_C  # softened


def test_history_makes_damage_irreversible():
    """Unloading keeps H and hence d (the history field never decreases)."""
    law = CohesiveDamage(E0=E0, sigma_c=SIGMA_C, G_f=1.0, ell=1e-4)
    H1 = law.history(np.array([law.H0]), np.array([2.0 * SIGMA_C]))
    H2 = law.history(H1, np.array([0.1 * SIGMA_C]))
    assert H2[0] == H1[0] and law.local_damage(H2)[0] == law.local_damage(H1)[0] > 0.0


def _onset_pressure(n: int, lam: float, G: float) -> float:
    r0, R = 4e-3, 5.3e-2
    g = PolarGrid(r0, R, n, 8)
    ops = MechanicsOperators(g)
    u = solve_static(ops, np.full(g.size, lam), np.full(g.size, G), P_theta=np.ones(g.M))
    err, ett, gam = ops.strains(u)
    ekk = err + ett
    s1 = principal_max(lam * ekk + 2 * G * err, lam * ekk + 2 * G * ett, G * gam)
    return SIGMA_C / s1.max()  # linear: damage starts when P s1(P = 1) reaches sigma_c


def test_pressurised_hole_starts_to_damage_at_the_lame_pressure():
    """Onset pressure -> sigma_c / sigma_tt^Lame(r0; P = 1), first order in dr.

    Measured: relative errors 0.396, 0.197, 0.098, 0.049, 0.025 at 32, 64, 128, 256, 512 radial
    cells (order 1.00): the driving force is read half a cell from the port, where the hoop
    stress of the Lame solution A + B/r^2 is smaller by ~ dr/r0 (dr/r0 = 0.19 at 64 cells: the
    preview grid delays the onset at the port by ~20 %). Asserted: order >= 0.95 on each
    refinement over 64, 128, 256 cells and the finest error < 6 %.
    """
    lam, G = 2.0e5, 6.0e4
    exact = michell_annulus(np.array([4e-3]), np.array([0.0]), r0=4e-3, R=5.3e-2, p0=1.0,
                            p2=0.0, lam=lam, G=G)
    P_lame = SIGMA_C / float(exact["sigma_tt"][0])
    errs = np.array([abs(_onset_pressure(n, lam, G) / P_lame - 1.0) for n in (64, 128, 256)])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(orders >= 0.95), (errs, orders)
    assert errs[-1] < 0.06


def test_sigma_c_from_polymer_is_the_papers_fit():
    """sigma~'_c = 28.23 C + 0.37 (Fig. 9c): C = 4.4 % at K = 200 kPa gives 322.4 kPa."""
    assert sigma_c_from_polymer(0.044, 2.0e5) == pytest.approx(2.0e5 * (28.23 * 0.044 + 0.37))
    with pytest.raises(ValueError, match="C = 4.4 is out of range"):
        sigma_c_from_polymer(4.4, 2.0e5)
