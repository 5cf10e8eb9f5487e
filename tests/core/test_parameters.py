"""Parameters and Numerics: validation messages, presets, derived quantities, TOML."""

import math
import tomllib

import pytest

from photoporo import ML_PER_MIN, Numerics, Parameters, load_toml, toml_template
from photoporo.dataclass_fields import from_mapping, parse_value


def test_paper_preset_is_table_1():
    p = Parameters.paper()
    assert p.Q == pytest.approx(100 * ML_PER_MIN)
    assert (p.eta_o, p.eta_w, p.k0) == (291.3, 1e-3, 1e-10)
    assert (p.K, p.M, p.nu, p.b, p.phi) == (200e3, 1.49e6, 0.4, 0.88, 0.4)
    assert (p.r0, p.R, p.h) == (4e-3, 5.3e-2, 1.92e-3)
    assert (p.c_sys, p.V_sys) == (6e-8, 30e-6)
    assert (p.S_wc, p.S_ro, p.a_w, p.a_o) == (0.2, 0.2, 2.0, 5.0)


def test_derived_quantities_against_hand_values():
    p = Parameters.paper()
    # K = lambda + 2G/3 and the undrained modulus of Table 1 (1.35 MPa)
    assert p.lam + 2 * p.G / 3 == pytest.approx(p.K, rel=1e-14)
    assert p.K_u == pytest.approx(1.35e6, rel=3e-3)
    # q~ = eta_o Q / (2 pi k0 M R) by hand
    q = 291.3 * (100e-6 / 60) / (2 * math.pi * 1e-10 * 1.49e6 * 0.053)
    assert p.q_tilde == pytest.approx(q, rel=1e-14)
    assert p.T_pe == pytest.approx(291.3 * 0.053**2 / (1e-10 * 1.49e6), rel=1e-14)


@pytest.mark.parametrize(
    ("field", "value", "fragment"),
    [
        ("nu", 0.5, "nu = 0.5 is out of range; valid range is (-1, 0.5)"),
        ("nu", -1.0, "valid range is (-1, 0.5)"),
        ("phi", 0.0, "phi = 0 is out of range; valid range is (0, 1)"),
        ("phi", 1.0, "valid range is (0, 1)"),
        ("b", 1.2, "b = 1.2 is out of range; valid range is [0, 1]"),
        ("Q", 0.0, "Q = 0 m^3/s is out of range; valid range is (0, inf) m^3/s"),
        ("K", -5.0, "K = -5 Pa is out of range"),
        ("eta_o", float("nan"), "eta_o = nan is not finite"),
        ("k0", float("inf"), "k0 = inf is not finite"),
        ("c_sys", -1e-9, "c_sys = -1e-09 1/Pa is out of range; valid range is [0, inf) 1/Pa"),
        ("S_wc", -0.1, "S_wc = -0.1 is out of range; valid range is [0, 1)"),
        ("r0", 0.06, "r0 = 0.06 m is out of range; valid range is (0, R) = (0, 0.053) m"),
        ("h", "thick", "h = 'thick' is not a number"),
    ],
)
def test_parameter_errors_name_field_value_and_range(field, value, fragment):
    with pytest.raises(ValueError) as err:
        Parameters.paper(**{field: value})
    msg = str(err.value)
    assert fragment in msg
    assert "\n" not in msg


def test_saturation_end_points_must_leave_a_mobile_range():
    with pytest.raises(ValueError, match=r"S_wc \+ S_ro = 1 is out of range"):
        Parameters.paper(S_wc=0.5, S_ro=0.5)


@pytest.mark.parametrize(
    ("field", "value", "fragment"),
    [
        ("cells", 2, "cells = 2 is out of range; valid range is [4, 10^6]"),
        ("cells", 10.5, "cells = 10.5 is not an integer"),
        ("t_end", 0.0, "t_end = 0 s is out of range"),
        ("dS_max", 1.5, "dS_max = 1.5 is out of range; valid range is (0, 1]"),
        # dt_max defaults to None (a fraction of the case's injection time): the upper bound is
        # checked in tests/sweeps/test_sweep_dt_max.py, the lower one here
        ("dt_initial", 1e-11, "dt_initial = 1e-11 s is out of range; valid range is [dt_min, "),
        ("coupling", "magic",
         "coupling = 'magic' is not valid; choose one of implicit, sequential"),
        ("injection_mobility", "oil", "choose one of water, cell"),
        ("water_storage", "x", "choose one of conservative, paper"),
        ("output_times", (0.5, 9.0), "output_times = 9 s is out of range; valid range is [0, 6] s"),
        ("max_newton_iterations", 0, "valid range is integers in [1, 1000]"),
    ],
)
def test_numerics_errors(field, value, fragment):
    with pytest.raises(ValueError) as err:
        Numerics(**{field: value})
    assert fragment in str(err.value)


def test_output_times_include_start_and_end_and_are_sorted():
    t = Numerics(t_end=1.0, output_times=(0.5, 0.2, 0.5)).times()
    assert list(t) == [0.0, 0.2, 0.5, 1.0]
    t = Numerics(t_end=6.0).times()
    assert t[0] == 0.0 and t[-1] == 6.0 and len(t) == 121
    # the paper's snapshot and profile times are output times by default
    for tt in (0.2, 1.2, 2.2, 3.2, 4.2, 0.75, 2.25, 5.25):
        assert min(abs(t - tt)) < 1e-12


def test_unknown_names_are_rejected_with_the_valid_list():
    with pytest.raises(ValueError) as err:
        from_mapping(Parameters, {"Q": 1e-6, "viscosity": 1.0})
    assert "unknown Parameters name(s) viscosity" in str(err.value)
    assert "eta_o" in str(err.value)
    with pytest.raises(ValueError, match="unknown Numerics name cels"):
        parse_value(Numerics, "cels", "10")


def test_toml_template_round_trips(tmp_path):
    text = toml_template()
    tomllib.loads(text)  # valid TOML
    path = tmp_path / "case.toml"
    path.write_text(text)
    params, numerics = load_toml(path)
    assert params == Parameters.paper()
    assert numerics == Numerics()
    for unit in ("[m^3/s]", "[Pa s]", "[m^2]", "[1/Pa]", "[m^3]", "[s]"):
        assert unit in text


def test_toml_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[parameters]\nQ = 1e-6\nmu = 3\n")
    with pytest.raises(ValueError, match="unknown Parameters name"):
        load_toml(bad)
    bad.write_text("[params]\nQ = 1\n")
    with pytest.raises(ValueError, match=r"unknown table \[params\]"):
        load_toml(bad)
    bad.write_text("Q = = 1\n")
    with pytest.raises(ValueError, match="is not valid TOML"):
        load_toml(bad)
    with pytest.raises(ValueError, match="does not exist"):
        load_toml(tmp_path / "missing.toml")
