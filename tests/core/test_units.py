"""photoporo.units: quantities with units converted once to SI, wrong dimensions, did-you-mean.

Expected values are the SI conversions done by hand (1 mL/min = 1e-6 m^3 / 60 s, 1 kPa =
1e3 Pa, 1 cP = 1e-3 Pa s, 1 darcy = 9.869233e-13 m^2), never the package's own output.
"""

import math

import pint
import pytest

from photoporo import ML_PER_MIN, Numerics, Parameters
from photoporo.dataclass_fields import from_mapping, parse_value
from photoporo.io.casefile import load_toml, sweep_entry
from photoporo.units import did_you_mean, to_si, ureg


@pytest.mark.parametrize(("name", "text", "si"), [
    ("Q", "100 mL/min", 100e-6 / 60),
    ("Q", "100 ml/min", 100e-6 / 60),
    ("Q", "1.5 mL/s", 1.5e-6),
    ("K", "200 kPa", 200e3),
    ("M", "1.49 MPa", 1.49e6),
    ("eta_o", "300000 cP", 300.0),
    ("eta_w", "1 mPa*s", 1e-3),
    ("k0", "100 darcy", 100 * 9.869233e-13),
    ("r0", "4 mm", 4e-3),
    ("R", "5.3 cm", 5.3e-2),
    ("V_sys", "30 mL", 30e-6),
    ("c_sys", "6e-5 1/kPa", 6e-8),
    ("phi", "40 %", 0.4),
])
def test_unit_strings_in_the_api_convert_to_si(name, text, si):
    p = Parameters.paper(**{name: text})
    assert getattr(p, name) == pytest.approx(si, rel=1e-6)
    assert isinstance(getattr(p, name), float)


def test_a_bare_number_stays_si_and_a_unit_string_gives_the_same_float():
    """Exact fractions in the registry: one rounding, so the case (and a sweep id) is identical."""
    assert Parameters(Q="100 mL/min") == Parameters.paper()
    assert Parameters.paper(Q="100 mL/min").Q == 100 * ML_PER_MIN
    assert Parameters.paper(Q=1e-6).Q == 1e-6
    assert Parameters.paper(Q="1e-6").Q == 1e-6  # a number as text: SI
    assert Numerics(t_end="2 min").t_end == 120.0
    assert Numerics(output_times=["0.5 s", "1 s"], t_end=2.0).output_times == (0.5, 1.0)


def test_pint_quantities_of_the_package_or_any_registry():
    assert Parameters.paper(Q=ureg.Quantity(50, "mL/min")).Q == pytest.approx(50e-6 / 60,
                                                                             rel=1e-15)
    other = pint.UnitRegistry()
    assert Parameters.paper(K=other.Quantity(200.0, "kPa")).K == 200e3
    assert Parameters.paper(h=1.92 * other.mm).h == pytest.approx(1.92e-3, rel=1e-15)


@pytest.mark.parametrize(("name", "value", "fragment"), [
    ("K", "200 mL/min", "K = '200 mL/min' has the wrong dimension ([length]^3 [time]^-1); "
                        "expected a quantity in Pa"),
    ("Q", "100 kPa", "Q = '100 kPa' has the wrong dimension"),
    ("r0", "4 s", "expected a quantity in m ([length])"),
    ("phi", "4 mm", "expected a quantity in 1"),
    ("h", "thick", "h = 'thick' is not a number or a quantity with a unit"),
])
def test_wrong_dimension_is_one_line_naming_field_value_and_unit(name, value, fragment):
    with pytest.raises(ValueError) as err:
        Parameters.paper(**{name: value})
    msg = str(err.value)
    assert fragment in msg
    assert "\n" not in msg


def test_wrong_dimension_of_a_quantity_object():
    with pytest.raises(ValueError, match=r"K = '2 milliliter minute\^-1' has the wrong "
                                         r"dimension"):
        Parameters.paper(K=ureg.Quantity(2, "mL/min"))


def test_parse_value_of_set_accepts_units_and_names_errors():
    assert parse_value(Parameters, "Q", "100 mL/min") == 100 * ML_PER_MIN
    assert parse_value(Parameters, "K", "200 kPa") == 200e3
    assert parse_value(Numerics, "output_times", "0.5 s, 1500 ms") == (0.5, 1.5)
    assert parse_value(Numerics, "cells", "20") == 20
    with pytest.raises(ValueError, match="Q = 'fast' is not a valid float or a quantity"):
        parse_value(Parameters, "Q", "fast")
    with pytest.raises(ValueError, match="t_end = '1 kPa' has the wrong dimension"):
        parse_value(Numerics, "t_end", "1 kPa")


@pytest.mark.parametrize(("typo", "meant"), [
    ("eta_0", "eta_o"), ("etao", "eta_o"), ("eta_oil", "eta_o"), ("ko", "k0"), ("phy", "phi"),
    ("Swc", "S_wc"), ("csys", "c_sys"), ("r_0", "r0"), ("q", "Q"),
])
def test_did_you_mean(typo, meant):
    names = list(Parameters.__dataclass_fields__)
    assert did_you_mean(typo, names) == f"did you mean {meant}?"


def test_no_suggestion_for_a_name_far_from_all():
    assert did_you_mean("xyzzy", list(Parameters.__dataclass_fields__)) == ""


def test_misspelt_names_in_the_api_and_case_files_get_did_you_mean(tmp_path):
    with pytest.raises(ValueError, match=r"unknown Parameters name\(s\) eta_0; valid names are "
                                         r"Q, .*\. Did you mean eta_o\?$"):
        Parameters.paper(eta_0=3.0)
    with pytest.raises(ValueError, match=r"Did you mean Q\? \(give Q=\"100 mL/min\"\)"):
        from_mapping(Parameters, {"Q_mL_min": 100})
    case = tmp_path / "case.toml"
    case.write_text('[parameters]\netao = 3.0\n')
    with pytest.raises(ValueError, match=r"etao in case.toml; .* Did you mean eta_o\?"):
        load_toml(case)
    case.write_text('[paramters]\nK = 1.0\n')
    with pytest.raises(ValueError, match=r"unknown table \[paramters\].*Did you mean parameters"):
        load_toml(case)


def test_case_file_with_unit_strings(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text('[parameters]\nQ = "50 mL/min"\nK = "0.2 MPa"\neta_o = 291.3\n'
                    '[numerics]\nt_end = "1.5 s"\ncells = 30\n')
    p, n = load_toml(case)
    assert p.Q == pytest.approx(50e-6 / 60, rel=1e-15) and p.K == 200e3 and p.eta_o == 291.3
    assert n.t_end == 1.5 and n.cells == 30
    case.write_text('[parameters]\nK = "200 mL"\n')
    with pytest.raises(ValueError, match="K = '200 mL' has the wrong dimension"):
        load_toml(case)


def test_sweep_entry_converts_values_lists_and_ranges():
    assert sweep_entry("Q", "100 mL/min") == ("Q", 100 * ML_PER_MIN)
    name, spec = sweep_entry("Q", {"logspace": ["5 mL/min", "220 mL/min"], "num": 3})
    assert name == "Q" and spec["num"] == 3
    assert spec["logspace"] == pytest.approx([5e-6 / 60, 220e-6 / 60], rel=1e-15)
    assert sweep_entry("K", [1e5, "200 kPa"]) == ("K", [1e5, 200e3])
    assert sweep_entry("cells", [20, 40]) == ("cells", [20, 40])  # integers untouched
    assert sweep_entry("coupling", "implicit") == ("coupling", "implicit")


def test_deprecated_q_ml_min_maps_to_the_same_conversion():
    with pytest.warns(FutureWarning, match="Q_mL_min is deprecated"):
        old = sweep_entry("Q_mL_min", {"logspace": [5.0, 220.0], "num": 3})
    new = sweep_entry("Q", {"logspace": ["5 mL/min", "220 mL/min"], "num": 3})
    assert old == new
    with pytest.warns(FutureWarning):
        assert sweep_entry("Q_mL_min", 10.0) == ("Q", 10 * ML_PER_MIN)


def test_to_si_leaves_non_text_values_to_the_validation():
    assert to_si("Q", 1e-6, "m^3/s") == 1e-6
    assert to_si("Q", None, "m^3/s") is None
    assert math.isnan(to_si("Q", "nan", "m^3/s"))  # a bare number as text
    with pytest.raises(ValueError, match="Q = nan is not finite"):
        Parameters.paper(Q="nan")
    with pytest.raises(ValueError, match="Q = 'nan mL/min' is not a number or a quantity"):
        Parameters.paper(Q="nan mL/min")


def test_the_template_shows_the_usual_unit_and_loads_back(tmp_path):
    from photoporo.io.casefile import toml_template

    text = toml_template()
    assert ('Q = 1.6666666666666667e-06  # [m^3/s] water injection flow rate '
            '(= "100 mL/min")') in text
    assert '(= "200 kPa")' in text and '(= "30 mL")' in text
    path = tmp_path / "case.toml"
    path.write_text(text)
    assert load_toml(path) == (Parameters.paper(), Numerics())
