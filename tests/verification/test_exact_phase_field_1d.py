"""Homogeneous tension of a phase-field bar: the closed forms against energy minimisation.

:mod:`photoporo.exact.phase_field_1d` gives the damaged branch in closed form from the
stationarity of the energy. The independent check here writes the energies out again (Wu 2017
for PF-CZM with linear softening, Pham et al. 2011 for AT1, Bourdin et al. 2000 for AT2),
minimises them over d numerically at prescribed strains (a grid search over d, then a bounded
Brent refinement, so a non-convex energy does not trap it), and finds the peak stress with a
bounded maximisation over the strain. Neither step uses a derivative of g.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

from photoporo.exact.phase_field_1d import (
    homogeneous_response,
    onset_strain,
    peak_stress,
    pfczm_a1,
    pfczm_band,
    ultimate_strain,
)

E, G_F, SIGMA_C = 1.0e6, 10.0, 1.0e4  # [Pa], [J/m^2], [Pa]
L_CH = E * G_F / SIGMA_C**2  # Irwin's length [m]: 0.1 m


def _energy(d, eps, model, ell):
    """psi(eps, d) [J/m^3] written from the models' definitions."""
    if model == "pf-czm":
        a1 = 4.0 * L_CH / (math.pi * ell)
        g = (1 - d) ** 2 / ((1 - d) ** 2 + a1 * d * (1 - 0.5 * d))
        diss = G_F / (math.pi * ell) * (2 * d - d * d)
    elif model == "at1":
        g, diss = (1 - d) ** 2, 3.0 * G_F / (8.0 * ell) * d
    else:
        g, diss = (1 - d) ** 2, G_F / (2.0 * ell) * d * d
    return g * 0.5 * E * eps**2 + diss, g


def _minimiser(eps, model, ell):
    """Damage d in [0, 1) minimising psi at the strain eps, and the stress there."""
    grid = np.linspace(0.0, 1.0 - 1e-9, 401)
    k = int(np.argmin(_energy(grid, eps, model, ell)[0]))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    res = minimize_scalar(lambda d: _energy(d, eps, model, ell)[0], bounds=(lo, hi),
                          method="bounded", options={"xatol": 1e-13})
    d = res.x if res.fun < _energy(grid[k], eps, model, ell)[0] else grid[k]
    return d, _energy(d, eps, model, ell)[1] * E * eps


def _numerical_peak(model, ell):
    """Max stress over the strain: bracketed on 200 log-spaced samples up to past the end of
    softening, then a bounded Brent maximisation inside the bracket (xatol 1e-12 of the
    scale)."""
    scale = math.sqrt(G_F / (ell * E))  # a strain scale of every model
    top = 4.0 * max(scale, SIGMA_C / E, 2.0 * G_F / (math.pi * ell * SIGMA_C))
    eps = np.geomspace(1e-2 * min(scale, SIGMA_C / E), top, 200)
    k = int(np.argmax([_minimiser(e, model, ell)[1] for e in eps]))
    lo, hi = eps[max(k - 1, 0)], eps[min(k + 1, eps.size - 1)]
    res = minimize_scalar(lambda e: -_minimiser(e, model, ell)[1], bounds=(lo, hi),
                          method="bounded", options={"xatol": 1e-12 * scale})
    return -res.fun


@pytest.mark.parametrize("ell_over_lch", [0.01, 0.1, 0.5])
def test_pfczm_peaks_at_sigma_c_whatever_the_length(ell_over_lch):
    """The numerical peak of the minimised energy's stress equals sigma_c to 1e-6 (the
    maximiser's tolerance on a kinked curve: the peak sits at the onset kink), at lengths
    from 1/100 to 1/2 of Irwin's length (a_1 from 127 to 2.5, all above the bound 2)."""
    ell = ell_over_lch * L_CH
    assert peak_stress(model="pf-czm", E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C) == SIGMA_C
    assert _numerical_peak("pf-czm", ell) == pytest.approx(SIGMA_C, rel=1e-6)
    assert onset_strain(model="pf-czm", E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C) == (
        pytest.approx(SIGMA_C / E, rel=1e-14))


def test_pfczm_too_long_a_length_breaks_below_sigma_c_by_global_minimisation():
    """For a_1 < 2 (here ell = 2 l_ch, a_1 = 0.64) the undamaged state is still a local
    minimum up to sigma_c, but the fully broken state (psi = G_f / (pi ell)) has less energy
    as soon as E eps^2 / 2 > G_f / (pi ell): an energy minimiser breaks at
    sqrt(2 E G_f / (pi ell)) = sigma_c sqrt(a_1 / 2) = 0.56 sigma_c (to 1e-6), not at sigma_c."""
    ell = 2.0 * L_CH
    a1 = pfczm_a1(E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C)
    assert _numerical_peak("pf-czm", ell) == pytest.approx(SIGMA_C * math.sqrt(a1 / 2.0),
                                                           rel=1e-6)
    eps = 0.999 * SIGMA_C / E  # d = 0 is a local minimum below the onset
    psi0 = _energy(0.0, eps, "pf-czm", ell)[0]
    assert all(_energy(dd, eps, "pf-czm", ell)[0] > psi0 for dd in (1e-6, 1e-4, 1e-3))


@pytest.mark.parametrize("model", ["at1", "at2"])
def test_at1_at2_peaks_depend_on_the_length(model):
    """AT1 and AT2 peak at sqrt(3 E G_f / (8 ell)) and (3 sqrt 3 / 16) sqrt(E G_f / ell): the
    minimised energy gives them to 1e-6 at two lengths a factor 4 apart (peak ratio 2)."""
    peaks = []
    for ell in (0.01, 0.04):
        exact = peak_stress(model=model, E=E, G_f=G_F, ell=ell)
        assert _numerical_peak(model, ell) == pytest.approx(exact, rel=1e-6)
        peaks.append(exact)
    assert peaks[0] / peaks[1] == pytest.approx(2.0, rel=1e-14)


@pytest.mark.parametrize(("model", "ell"), [("pf-czm", 0.01), ("pf-czm", 0.05), ("at1", 0.02),
                                            ("at2", 0.02)])
def test_branch_is_the_energy_minimiser(model, ell):
    """At the closed form's strain eps(d) the numerical minimiser returns d to 1e-6 and the
    stress to 1e-6: a minimum is flat to second order, so a minimiser of the energy finds d
    only to about sqrt(eps_machine) = 1.5e-8 (measured: stress to 4e-8), far below the O(1)
    error of a wrong branch."""
    sigma_c = SIGMA_C if model == "pf-czm" else None
    d = np.array([0.05, 0.2, 0.5, 0.8, 0.95])
    br = homogeneous_response(d, model=model, E=E, G_f=G_F, ell=ell, sigma_c=sigma_c)
    for di, ei, si in zip(d, br["strain"], br["stress"], strict=True):
        dn, sn = _minimiser(ei, model, ell)
        assert dn == pytest.approx(di, abs=1e-6)
        assert sn == pytest.approx(si, rel=1e-6)


@pytest.mark.parametrize("model", ["at1", "at2"])
def test_energy_equals_the_work_of_the_stress_at_order_two(model):
    """psi along the branch equals the work int sigma d(eps) from eps = 0 (elastic, then on the
    branch): the trapezoidal work on 3 refinements converges to the closed form's psi at
    observed order 2 (within 0.1), which fails if eps(d) is not stationary. The grid is
    uniform in d for AT1 and in sqrt(d) for AT2, whose strain grows like sqrt(d)."""
    errors = []
    for n in (200, 400, 800):
        s = np.linspace(0.0, 1.0, n + 1)
        d = 0.9 * (s if model == "at1" else s**2)
        br = homogeneous_response(d, model=model, E=E, G_f=G_F, ell=0.01)
        work = 0.5 * E * br["strain"][0] ** 2 + np.sum(
            0.5 * (br["stress"][1:] + br["stress"][:-1]) * np.diff(br["strain"]))
        errors.append(abs(work - br["energy"][-1]) / br["energy"][-1])
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.1), (errors, orders)


@pytest.mark.parametrize("ell_over_lch", [0.01, 0.3, 2.0])
def test_pfczm_branch_is_linear_softening_and_holds_the_energy(ell_over_lch):
    """With linear softening the PF-CZM branch is a straight line from (sigma_c / E, sigma_c) to
    (2 G_f / (pi ell sigma_c), 0) to round-off (1e-12), and the trapezoidal work along it is
    then exact: it equals psi = g E eps^2 / 2 + G_f alpha / (pi ell) to 1e-12."""
    ell = ell_over_lch * L_CH
    d = np.linspace(0.0, 0.99, 34)
    br = homogeneous_response(d, model="pf-czm", E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C)
    e0, eu = SIGMA_C / E, 2.0 * G_F / (math.pi * ell * SIGMA_C)
    line = SIGMA_C * (eu - br["strain"]) / (eu - e0)
    assert np.max(np.abs(br["stress"] - line)) < 1e-12 * SIGMA_C
    work = 0.5 * E * e0**2 + np.sum(0.5 * (br["stress"][1:] + br["stress"][:-1])
                                    * np.diff(br["strain"]))
    assert work == pytest.approx(br["energy"][-1], rel=1e-12)


def test_pfczm_snap_back_bound_and_ultimate_strain():
    """The PF-CZM branch strain grows with d only if a_1 >= 2: at a_1 = 2.1 it is monotone, at
    a_1 = 1.9 it first decreases (d(eps^2)/dd at d = 0 has the sign of 2 a_1 - 4). At d -> 1 the
    strain tends to 2 G_f / (pi ell sigma_c) (at 1 - d = 1e-6 to 1e-5 relative: the next
    term is O(1 - d))."""
    d = np.linspace(0.0, 0.999, 2000)
    for a1, monotone in ((2.1, True), (1.9, False)):
        ell = 4.0 * L_CH / (math.pi * a1)
        assert pfczm_a1(E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C) == pytest.approx(a1)
        eps = homogeneous_response(d, model="pf-czm", E=E, G_f=G_F, ell=ell,
                                   sigma_c=SIGMA_C)["strain"]
        assert bool(np.all(np.diff(eps) > 0.0)) is monotone
    ell = 0.01
    end = homogeneous_response(1.0 - 1e-6, model="pf-czm", E=E, G_f=G_F, ell=ell,
                               sigma_c=SIGMA_C)
    assert end["strain"] == pytest.approx(
        ultimate_strain(E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C), rel=1e-5)
    assert end["stress"] < 1e-5 * SIGMA_C


def _g_pfczm(d, ell):
    a1 = 4.0 * L_CH / (math.pi * ell)
    return (1 - d) ** 2 / ((1 - d) ** 2 + a1 * d * (1 - 0.5 * d))


@pytest.mark.parametrize("s", [0.2, 0.7])
def test_pfczm_band_solves_the_damage_equation_at_order_two(s):
    """The closed-form band satisfies c (alpha'(d) - 2 ell^2 d'') + g'(d) sigma^2 / (2 E g^2)
    = 0 inside |x| < pi ell / 2: its residual, with d'' and g' by central differences (steps
    h and 1e-5), falls at observed order 2 (within 0.1) over three halvings of h, relative to
    the size c alpha' of the terms; a wrong profile would leave an O(1) residual."""
    ell, sigma = 0.01, s * SIGMA_C
    c = G_F / (math.pi * ell)
    x = np.linspace(-0.45, 0.45, 19) * math.pi * ell
    res = []
    for h in ell * np.array([0.02, 0.01, 0.005]):
        d = pfczm_band(x, sigma=sigma, E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C)["d"]
        dp = pfczm_band(x + h, sigma=sigma, E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C)["d"]
        dm = pfczm_band(x - h, sigma=sigma, E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C)["d"]
        d2 = (dp - 2 * d + dm) / h**2
        gp = (_g_pfczm(d + 1e-5, ell) - _g_pfczm(d - 1e-5, ell)) / 2e-5
        r = c * (2 - 2 * d - 2 * ell**2 * d2) + gp * sigma**2 / (2 * E * _g_pfczm(d, ell) ** 2)
        res.append(np.max(np.abs(r)) / (2 * c))
    orders = np.log2(np.array(res[:-1]) / np.array(res[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.1), (res, orders)


@pytest.mark.parametrize("ell", [0.002, 0.01, 0.05])
def test_pfczm_band_opening_is_the_linear_traction_separation_law(ell):
    """The opening int sigma/E (1/g - 1) dx over the band, by adaptive quadrature (tolerance
    1e-12), equals (2 G_f / sigma_c)(1 - sigma / sigma_c) to 1e-9 (measured 4e-16) at every
    ell (the law does not depend on the regularisation), and at sigma -> 0 the band dissipates
    int c (alpha + ell^2 d'^2) dx = G_f (to 1e-6, the last 1e-6 of stress left)."""
    for s in (0.1, 0.5, 0.9):
        sigma = s * SIGMA_C

        def strain_excess(x, sigma=sigma):
            d = pfczm_band(x, sigma=sigma, E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C)["d"]
            return sigma / E * (1.0 / _g_pfczm(d, ell) - 1.0)

        half = 0.5 * math.pi * ell
        w = 2.0 * quad(strain_excess, 0.0, half, epsabs=0.0, epsrel=1e-12, limit=200)[0]
        assert w == pytest.approx(2.0 * G_F / SIGMA_C * (1.0 - s), rel=1e-9)
    c, sigma, h = G_F / (math.pi * ell), 1e-6 * SIGMA_C, 1e-7 * ell

    def dissipation(x):
        d = pfczm_band(x, sigma=sigma, E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C)["d"]
        dd = (pfczm_band(x + h, sigma=sigma, E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C)["d"]
              - pfczm_band(x - h, sigma=sigma, E=E, G_f=G_F, ell=ell, sigma_c=SIGMA_C)["d"])
        return c * (2 * d - d * d + ell**2 * (dd / (2 * h)) ** 2)

    total = 2.0 * quad(dissipation, h, 0.5 * math.pi * ell - h, limit=200)[0]
    assert total == pytest.approx(G_F, rel=1e-6)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"model": "at3"}, "model = 'at3' is not valid"),
    ({"E": 0.0}, "E = 0.0 Pa"),
    ({"ell": -1.0}, "ell = -1.0 m"),
    ({"G_f": float("inf")}, "G_f = inf J/m"),
    ({"sigma_c": None}, "sigma_c = None Pa"),
    ({"d": 1.0}, "the damage must lie in"),
])
def test_bad_input_names_the_parameter(kwargs, match):
    args = {"d": 0.5, "model": "pf-czm", "E": E, "G_f": G_F, "ell": 0.01,
            "sigma_c": SIGMA_C} | kwargs
    with pytest.raises(ValueError, match=match):
        homogeneous_response(args.pop("d"), **args)


def test_band_refuses_a_stress_above_the_strength():
    with pytest.raises(ValueError, match="sigma = 20000.0 Pa is not valid"):
        pfczm_band(0.0, sigma=2.0 * SIGMA_C, E=E, G_f=G_F, ell=0.01, sigma_c=SIGMA_C)
