"""Plane model, the damage split (issue 18: "the stiffness degraded by damage in tension only").

References, all independent of photoporo.plane.split's formulas:
1. fully damaged (g = 0) uniaxial compression keeps the undamaged Hooke stress (closed form
   lambda tr I + 2 G eps), in any orientation;
2. fully damaged tension (both principal strains >= 0) carries no stress;
3. mixed and pure-shear states: the stress is the derivative of Miehe's energy, written here
   from numpy's 3 x 3 eigenvalues (eps_zz = 0), by central finite differences;
4. the lagged stiffness C (:func:`spectral_moduli`) reproduces the stress at its strain and is
   its finite-difference tangent away from the kinks;
5. the anisotropic operator with isotropic C is the isotropic one, and its consistency error
   on a homogeneous Cartesian strain with an anisotropic stiffness falls at an observed order.
"""

from __future__ import annotations

import numpy as np
import pytest

from photoporo.parameters import Parameters
from photoporo.plane.grid import PolarGrid
from photoporo.plane.mechanics import MechanicsOperators
from photoporo.plane.split import isotropic_voigt, spectral_moduli, spectral_stress

LAM, G = 2.0e5, 6.0e4  # [Pa]
ANGLES = np.linspace(0.0, np.pi, 7)


def _rotated(e11, e22, a):
    """(eps_rr, eps_tt, gamma) of principal strains e11 (along angle a from r), e22."""
    c, s = np.cos(a), np.sin(a)
    return (c * c * e11 + s * s * e22, s * s * e11 + c * c * e22, 2.0 * c * s * (e11 - e22))


def _hooke(err, ett, gam):
    tr = err + ett
    return LAM * tr + 2 * G * err, LAM * tr + 2 * G * ett, G * gam


def _energy_by_hand(g, err, ett, gam):
    """Miehe's psi = g psi+ + psi- from the eigenvalues of the 3-D plane-strain tensor."""
    eps = np.array([[err, 0.5 * gam, 0.0], [0.5 * gam, ett, 0.0], [0.0, 0.0, 0.0]])
    ev = np.linalg.eigvalsh(eps)
    tr = np.trace(eps)
    pos = 0.5 * LAM * max(tr, 0.0) ** 2 + G * np.sum(np.maximum(ev, 0.0) ** 2)
    neg = 0.5 * LAM * min(tr, 0.0) ** 2 + G * np.sum(np.minimum(ev, 0.0) ** 2)
    return g * pos + neg


@pytest.mark.parametrize("a", ANGLES)
@pytest.mark.parametrize("e22", [0.0, -0.2e-2, -1.5e-2])
def test_broken_pack_keeps_full_stiffness_in_compression(a, e22):
    """g = 0, uniaxial (e22 = 0) or biaxial compression in any orientation: the stress is
    Hooke's lambda tr I + 2 G eps (1e-12). Strictly compressive states (e22 < 0) also keep
    the undamaged stiffness in the lagged C; e22 = 0 is the kink of <e>_+, where C is either
    side's (the stress is continuous there)."""
    eps = _rotated(-1e-2, e22, a)
    got = spectral_stress(LAM, G, 0.0, *eps)
    np.testing.assert_allclose(got, _hooke(*eps), rtol=0, atol=1e-12 * LAM * 1e-2)
    if e22 < 0.0:
        C = spectral_moduli(LAM, G, np.array([0.0]), *(np.array([x]) for x in eps))
        C11, C12, C13, C22, C23, C33 = C[:, 0]
        Cm = np.array([[C11, C12, C13], [C12, C22, C23], [C13, C23, C33]])
        iso = np.array([[LAM + 2 * G, LAM, 0.0], [LAM, LAM + 2 * G, 0.0], [0.0, 0.0, G]])
        np.testing.assert_allclose(Cm, iso, rtol=0, atol=1e-9 * LAM)


@pytest.mark.parametrize("a", ANGLES)
@pytest.mark.parametrize("e22", [0.0, 0.4e-2])
def test_broken_pack_carries_nothing_in_tension(a, e22):
    """g = 0, uniaxial (e22 = 0) or biaxial tension: sigma' = 0; the Amor split would keep
    nothing either, but the same strain with g = 1 gives Hooke's stress (1e-12)."""
    eps = _rotated(1e-2, e22, a)
    assert np.max(np.abs(spectral_stress(LAM, G, 0.0, *eps))) < 1e-12 * LAM * 1e-2
    np.testing.assert_allclose(spectral_stress(LAM, G, 1.0, *eps), _hooke(*eps),
                               atol=1e-12 * LAM * 1e-2)


@pytest.mark.parametrize("g", [0.0, 0.3, 1.0])
@pytest.mark.parametrize("state", [
    (1e-2, -1e-2, 0.0),  # pure shear in principal axes
    (0.0, 0.0, 2e-2),  # pure engineering shear
    (2e-3, -5e-3, 3e-3),  # mixed, tr < 0, one principal strain positive
    (6e-3, -2e-3, -4e-3),  # mixed, tr > 0
    (-3e-3, -1e-3, 1e-3),  # both compressive
])
def test_stress_is_the_derivative_of_the_energy(g, state):
    """sigma'_rr, sigma'_tt, sigma'_rt = d psi / d(eps_rr, eps_tt, gamma) by central
    differences of the hand-written energy (step 1e-8; O(h^2) error ~ 1e-10 relative)."""
    h = 1e-8
    got = np.array(spectral_stress(LAM, G, g, *state))
    fd = []
    for k in range(3):
        dp, dm = list(state), list(state)
        dp[k] += h
        dm[k] -= h
        fd.append((_energy_by_hand(g, *dp) - _energy_by_hand(g, *dm)) / (2 * h))
    scale = LAM * 1e-2
    np.testing.assert_allclose(got, fd, rtol=0, atol=1e-6 * scale)


@pytest.mark.parametrize("state", [(2e-3, -5e-3, 3e-3), (6e-3, -2e-3, -4e-3),
                                   (1e-2, -0.8e-2, 0.0)])  # off the kinks tr = 0, e_i = 0
def test_lagged_stiffness_reproduces_the_stress_and_is_its_tangent(state):
    """C eps = sigma'(eps) (1e-12) and C = d sigma' / d eps by central differences (1e-6)."""
    g = 0.05
    arr = tuple(np.array([x]) for x in state)
    C11, C12, C13, C22, C23, C33 = spectral_moduli(LAM, G, np.array([g]), *arr)[:, 0]
    Cm = np.array([[C11, C12, C13], [C12, C22, C23], [C13, C23, C33]])
    sig = np.array(spectral_stress(LAM, G, g, *state))
    np.testing.assert_allclose(Cm @ np.array(state), sig, atol=1e-12 * LAM * 1e-2)
    h = 1e-9
    J = np.empty((3, 3))
    for k in range(3):
        dp, dm = list(state), list(state)
        dp[k] += h
        dm[k] -= h
        J[:, k] = (np.array(spectral_stress(LAM, G, g, *dp))
                   - np.array(spectral_stress(LAM, G, g, *dm))) / (2 * h)
    np.testing.assert_allclose(Cm, J, atol=1e-6 * LAM)
    assert np.all(np.linalg.eigvalsh(Cm) > 0.0)


def test_voigt_operator_with_isotropic_stiffness_is_the_isotropic_operator():
    g = PolarGrid(4e-3, 5.3e-2, 10, 8)
    ops = MechanicsOperators(g)
    rng = np.random.default_rng(0)
    lam, Gc = rng.uniform(1e5, 2e5, g.size), rng.uniform(1e4, 6e4, g.size)
    diff = ops.stiffness_voigt(isotropic_voigt(lam, Gc)) - ops.stiffness(lam, Gc)
    assert abs(diff).max() == 0.0


def _patch_residual(n: int) -> float:
    """Largest interior balance residual of u = E x (a homogeneous Cartesian strain) with the
    lagged spectral stiffness at that strain (g = 0.05: anisotropic, theta-dependent in the
    polar frame), over the row scale |sigma| dr r."""
    r0, R = 1.0, 2.0
    gr = PolarGrid(r0, R, n, 2 * n)
    ops = MechanicsOperators(gr)
    Exx, Eyy, Exy = 3e-3, -5e-3, 1e-3
    rad = gr.radial
    # displacements at the staggered points: u_r at (r_node[i], theta_j), u_theta at
    # (r_c[i], theta_j + dtheta / 2)
    th_c = (np.arange(gr.M) + 0.5) * gr.dtheta  # theta_c (grid.py)
    N, M = gr.N, gr.M

    def ux_uy(r, t):
        x, y = r * np.cos(t), r * np.sin(t)
        return Exx * x + Exy * y, Exy * x + Eyy * y

    rn = rad.r_node[:N, None]
    ux, uy = ux_uy(rn, th_c[None, :])
    ur = ux * np.cos(th_c) + uy * np.sin(th_c)
    tf = th_c[None, :] + 0.5 * gr.dtheta
    ux, uy = ux_uy(rad.r[:, None], tf)
    ut = -ux * np.sin(tf) + uy * np.cos(tf)
    u = np.concatenate([ur.ravel(), ut.ravel()])
    # the exact polar strain at the cell centres
    tc = np.broadcast_to(th_c[None, :], (N, M)).ravel()
    c, s = np.cos(tc), np.sin(tc)
    err = c * c * Exx + s * s * Eyy + 2 * c * s * Exy
    ett = s * s * Exx + c * c * Eyy - 2 * c * s * Exy
    gam = 2 * ((Eyy - Exx) * c * s + (c * c - s * s) * Exy)
    C = spectral_moduli(LAM, G, np.full(gr.size, 0.05), err, ett, gam)
    res = (ops.stiffness_voigt(C) @ u).reshape(2, N, M)
    sig = np.max(np.abs(spectral_stress(LAM, G, 0.05, err, ett, gam)))
    inner = slice(2, N - 2)
    scale = sig * rad.dr[inner, None] * rad.r[inner, None]
    return float(np.max(np.abs(res[:, inner]) / scale))


def test_anisotropic_operator_is_consistent_at_an_observed_order():
    errs = np.array([_patch_residual(n) for n in (16, 32, 64)])
    orders = np.log2(errs[:-1] / errs[1:])
    print(errs, orders)
    assert np.all(orders > 0.9), (errs, orders)


def test_damage_split_is_validated():
    assert Parameters.paper().damage_split == "spectral"
    with pytest.raises(ValueError, match="damage_split = 'amor' is not valid; choose one of "
                       "spectral, volumetric-deviatoric"):
        Parameters.paper(damage_split="amor")


def _small_fracturing_run(split: str):
    """examples/plane_damage_split.py's case (sigma_c = 20 kPa, r0 = 2 mm, R = 20 mm) on
    8 x 16 cells to t = 0.15 s."""
    import importlib.util
    from pathlib import Path

    from photoporo.parameters import Numerics
    from photoporo.plane.run import run_plane

    path = Path(__file__).resolve().parents[2] / "examples" / "plane_damage_split.py"
    spec = importlib.util.spec_from_file_location("plane_damage_split_example", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    prm = mod.case_params(split)
    rec = run_plane(prm, Numerics(cells=8, cells_theta=16, geometry="plane",
                                  coupling="sequential", t_end=0.15, output_interval=0.15))
    return prm, rec.outputs[-1]


@pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")
def test_broken_cells_open_and_water_enters_with_the_spectral_split():
    """The broken cells (d >= 0.95) have eps_kk > 0 under the spectral split and < 0 under
    Amor's (the finding, docs/plane_model.md). Reference for "water enters": a shut port
    would raise P_inj at Q / (c_sys V_sys); Amor's P_inj is within 10 % of that line (the
    port is as good as shut), the spectral split's at least 20 % below it (~2 s)."""
    for split, opens in (("spectral", True), ("volumetric-deviatoric", False)):
        prm, st = _small_fracturing_run(split)
        broken = st.d >= 0.95
        assert broken.any(), split
        eps = st.eps[broken]
        assert (np.all(eps > 0.0) if opens else np.all(eps < 0.0)), (split, eps)
        shut = prm.Q * st.t / (prm.c_sys * prm.V_sys)
        assert (st.P < 0.8 * shut) if opens else (st.P > 0.9 * shut), (split, st.P, shut)


def test_lagged_stiffness_reproduces_the_stress_on_random_states():
    """C(eps) eps = sigma'(eps) to 1e-12 on 1000 random strains and degradations, and C is
    positive definite."""
    rng = np.random.default_rng(1)
    err, ett, gam = rng.normal(scale=1e-2, size=(3, 1000))
    g = rng.uniform(0.0, 1.0, 1000) ** 3 + 1e-3
    C11, C12, C13, C22, C23, C33 = spectral_moduli(LAM, G, g, err, ett, gam)
    sig = np.array(spectral_stress(LAM, G, g, err, ett, gam))
    lag = np.array([C11 * err + C12 * ett + C13 * gam, C12 * err + C22 * ett + C23 * gam,
                    C13 * err + C23 * ett + C33 * gam])
    assert np.max(np.abs(lag - sig)) < 1e-12 * np.max(np.abs(sig))
    Cm = np.moveaxis(np.array([[C11, C12, C13], [C12, C22, C23], [C13, C23, C33]]), -1, 0)
    assert np.all(np.linalg.eigvalsh(Cm) > 0.0)
