"""The neo-Hookean skeleton and the porosity laws: limits, derivatives, ranges."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from photoporo.constitutive import effective_stresses
from photoporo.model.hyperelastic import cauchy_effective, piola_total, piola_total_derivatives
from photoporo.model.porosity import current_porosity, permeability_factor

LAM, G, B = 171e3, 42.9e3, 0.88


def test_small_strain_limit_is_the_linear_law():
    """|sigma'_neo-Hookean - sigma'_linear| / |sigma'_linear| ~ strain (slope 1 +- 0.05)."""
    d = []
    for e in (1e-2, 1e-3, 1e-4):
        er, et = -e, 0.5 * e
        lin = np.array(effective_stresses(er + et, er, et, LAM, G))
        fs = np.array(cauchy_effective(1 + er, 1 + et, LAM, G))
        d.append(np.max(np.abs(fs - lin)) / np.max(np.abs(lin)))
    slopes = np.diff(np.log(d)) / np.diff(np.log([1e-2, 1e-3, 1e-4]))
    assert np.all(np.abs(slopes - 1.0) < 0.05)


@settings(max_examples=50, deadline=None)
@given(lr=st.floats(0.3, 3.0), lt=st.floats(0.3, 3.0), p=st.floats(-1e5, 1e5))
def test_derivatives_match_central_differences(lr, lt, p):
    """Analytic partials against central differences (step 1e-6): agreement to 1e-6."""
    d = piola_total_derivatives(lr, lt, p, LAM, G, B)
    h, hp = 1e-6, 1e-2
    num = []
    for k in range(2):
        def f(a, b, c, k=k):
            return piola_total(a, b, c, LAM, G, B)[k]
        num += [(f(lr + h, lt, p) - f(lr - h, lt, p)) / (2 * h),
                (f(lr, lt + h, p) - f(lr, lt - h, p)) / (2 * h),
                (f(lr, lt, p + hp) - f(lr, lt, p - hp)) / (2 * hp)]
    scale = LAM + 2 * G + abs(p)
    assert np.allclose(d, num, rtol=1e-6, atol=1e-6 * scale)


def test_piola_is_cauchy_times_the_other_stretch():
    lr, lt, p = 0.7, 1.6, 3e4
    s_rr, s_tt = cauchy_effective(lr, lt, LAM, G)
    PrR, PtT = piola_total(lr, lt, p, LAM, G, B)
    assert PrR == pytest.approx(lt * (s_rr - B * p), rel=1e-13)
    assert PtT == pytest.approx(lr * (s_tt - B * p), rel=1e-13)


@given(J=st.floats(0.6 + 1e-9, 10.0))
def test_incompressible_grains_keep_the_porosity_in_range(J):
    n = current_porosity(J, 0.0, 0.4, 1.0, 1e30)
    assert 0.0 < n < 1.0
    assert n == pytest.approx(1.0 - 0.6 / J, rel=1e-12)


def test_kozeny_carman_is_normalised_and_its_derivative_is_right():
    f, df = permeability_factor(np.array([0.4, 0.3]), 0.4, "kozeny-carman")
    assert f[0] == pytest.approx(1.0, rel=1e-14)
    h = 1e-7
    fp, _ = permeability_factor(np.array([0.3 + h]), 0.4, "kozeny-carman")
    fm, _ = permeability_factor(np.array([0.3 - h]), 0.4, "kozeny-carman")
    assert df[1] == pytest.approx((fp[0] - fm[0]) / (2 * h), rel=1e-6)
    with pytest.raises(ValueError, match="permeability = 'x' is not valid"):
        permeability_factor(0.3, 0.4, "x")


def test_fluid_content_and_current_porosity_at_a_finite_pore_pressure():
    """phi_L = phi0 + b (J - 1) + p/M and n = phi_L / J by hand: phi0 = 0.4, b = 0.8,
    M = 2 MPa, J = 1.05, p = 100 kPa give phi_L = 0.4 + 0.04 + 0.05 = 0.49 and n = 0.49/1.05
    (round-off only: 1e-14). The other tests use p = 0 or M -> inf, where the storage term p/M
    vanishes (a mutation test dropped it unseen)."""
    from photoporo.model.porosity import lagrangian_porosity

    assert lagrangian_porosity(1.05, 1e5, 0.4, 0.8, 2e6) == pytest.approx(0.49, rel=1e-14)
    assert current_porosity(1.05, 1e5, 0.4, 0.8, 2e6) == pytest.approx(0.49 / 1.05, rel=1e-14)


J_C = 1.0 - 0.4 / B  # Table 1: the Ehlers-Eipper compaction point, 0.545


def test_compaction_point_follows_the_porosity_law():
    from photoporo.model.porosity import compaction_point, lagrangian_porosity
    assert float(compaction_point(0.4, 0.88)) == pytest.approx(0.5454545454545454, rel=1e-15)
    assert float(compaction_point(0.4, 1.0)) == pytest.approx(0.6, rel=1e-15)
    Jn = float(compaction_point(0.4, 0.88, 2e5, 1.49e6))
    assert lagrangian_porosity(Jn, 2e5, 0.4, 0.88, 1.49e6) == pytest.approx(0.0, abs=1e-15)
    assert Jn < J_C  # a pore pressure holds the pores open below the drained point


def test_ehlers_eipper_small_strain_limit_is_the_linear_law():
    """|sigma'_EE - sigma'_linear| / |sigma'_linear| ~ strain (slope 1 +- 0.05)."""
    d = []
    for e in (1e-2, 1e-3, 1e-4):
        er, et = -e, 0.5 * e
        lin = np.array(effective_stresses(er + et, er, et, LAM, G))
        fs = np.array(cauchy_effective(1 + er, 1 + et, LAM, G, J_C))
        d.append(np.max(np.abs(fs - lin)) / np.max(np.abs(lin)))
    slopes = np.diff(np.log(d)) / np.diff(np.log([1e-2, 1e-3, 1e-4]))
    assert np.all(np.abs(slopes - 1.0) < 0.05)


@settings(max_examples=50, deadline=None)
@given(lr=st.floats(0.3, 3.0), lt=st.floats(0.3, 3.0), p=st.floats(-1e5, 1e5))
def test_ehlers_eipper_derivatives_match_central_differences(lr, lt, p):
    """As for neo-Hookean, away from the singularity (J >= J_c + 0.05): agreement 1e-6."""
    from hypothesis import assume
    assume(lr * lt > J_C + 0.05)
    d = piola_total_derivatives(lr, lt, p, LAM, G, B, J_C)
    h, hp = 1e-7, 1e-2
    num = []
    for k in range(2):
        def f(a, b, c, k=k):
            return piola_total(a, b, c, LAM, G, B, J_C)[k]
        num += [(f(lr + h, lt, p) - f(lr - h, lt, p)) / (2 * h),
                (f(lr, lt + h, p) - f(lr, lt - h, p)) / (2 * h),
                (f(lr, lt, p + hp) - f(lr, lt, p - hp)) / (2 * hp)]
    scale = np.max(np.abs(d)) + LAM + 2 * G + abs(p)
    assert np.allclose(d, num, rtol=1e-6, atol=1e-6 * scale)


def test_ehlers_eipper_stress_is_the_derivative_of_its_energy_and_diverges_at_J_c():
    """tau = J dU/dJ (central differences of U, 1e-8); U and -tau -> infinity as J -> J_c+;
    the stress of the energy written separately in exact/ (complex step) is the model's."""
    from photoporo.exact.finite_strain import _energy_gradient
    from photoporo.model.hyperelastic import kirchhoff_volumetric, volumetric_energy
    J = np.array([0.6, 0.8, 1.0, 1.3, 2.0])
    h = 1e-6
    dU = (volumetric_energy(J + h, LAM, J_C) - volumetric_energy(J - h, LAM, J_C)) / (2 * h)
    tau, _ = kirchhoff_volumetric(J, LAM, J_C)
    assert np.allclose(J * dU, tau, rtol=1e-8, atol=1e-8 * LAM)
    for eps in (1e-2, 1e-4, 1e-6):
        assert volumetric_energy(J_C + eps, LAM, J_C) > LAM * 0.2 * np.log(1e-2 / eps)
        assert kirchhoff_volumetric(J_C + eps, LAM, J_C)[0] < -0.2 * LAM * 1e-2 / eps
    lr, lt = 0.7, 1.2
    Wr, Wt = _energy_gradient(lr, lt, LAM, G, J_C)
    PrR, PtT = piola_total(lr, lt, 0.0, LAM, G, B, J_C)
    assert (Wr, Wt) == (pytest.approx(PrR, rel=1e-13), pytest.approx(PtT, rel=1e-13))
