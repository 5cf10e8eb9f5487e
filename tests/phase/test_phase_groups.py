"""Dimensionless groups and the paper's constants, by hand."""

import math

import pytest

from photoporo import phase as pdg


def test_q_tilde_of_table_1_matches_parameters_property():
    from photoporo.parameters import Parameters

    p = Parameters.paper()
    assert pdg.q_tilde(p.eta_o, p.Q, p.k0, p.M, p.R) == pytest.approx(p.q_tilde, rel=1e-15)
    # by hand: 291.3 * (100e-6/60) / (2 pi 1e-10 1.49e6 0.053)
    assert float(pdg.q_tilde(291.3, 100e-6 / 60, 1e-10, 1.49e6, 0.053)) == pytest.approx(
        291.3 * 100e-6 / 60 / (2 * math.pi * 1e-10 * 1.49e6 * 0.053), rel=1e-14)


def test_oil_viscosities_of_the_experiments():
    assert pdg.EXPERIMENT_ETA_O == pytest.approx((29.13, 97.1, 291.3), rel=1e-12)


def test_capillary_number_by_hand():
    # eta Q L / (gamma h d^2) with round numbers
    assert pdg.capillary_number(100.0, 1e-6, 0.1, 0.02, 2e-3, 2e-3) == pytest.approx(
        100.0 * 1e-6 * 0.1 / (0.02 * 2e-3 * 4e-6), rel=1e-14)
    from photoporo.parameters import Parameters

    p = Parameters.paper()
    ca = pdg.capillary_number_of(p, 0.035)
    assert ca == pytest.approx(291.3 * (100e-6 / 60) * 0.106 / (0.035 * 1.92e-3 * 4e-6),
                               rel=1e-12)
    assert 1e5 < ca < 1e7  # the paper's "Ca* ~ 10^6"
    with pytest.raises(ValueError, match=r"gamma = 0.0 is out of range; valid range is"):
        pdg.capillary_number(1.0, 1.0, 1.0, 0.0, 1.0, 1.0)
