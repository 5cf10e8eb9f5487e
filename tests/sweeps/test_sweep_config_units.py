"""Sweep TOML files: quantities with units (also in ranges), the deprecated Q_mL_min spelling,
and did-you-mean for misspelt names."""

import pytest

from photoporo import sweeps as sw
from photoporo.parameters import ML_PER_MIN, Numerics, Parameters

UNITS = """
[sweep]
runner = "demo"

[parameters]
K = "150 kPa"

[numerics]
cells = 20
t_end = "500 ms"

[vary]
eta_o = ["29.13 Pa*s", 97.1]
Q = { logspace = ["5 mL/min", "220 mL/min"], num = 3 }
"""


def test_unit_strings_in_parameters_numerics_lists_and_ranges(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(UNITS)
    cfg = sw.load_sweep_config(path)
    assert cfg.base.K == 150e3 and cfg.numerics.t_end == 0.5 and cfg.numerics.cells == 20
    assert cfg.vary["eta_o"] == [29.13, 97.1]
    q = [5e-6 / 60, (5 * 220) ** 0.5 * 1e-6 / 60, 220e-6 / 60]
    assert cfg.vary["Q"] == pytest.approx(q, rel=1e-12)


def test_the_old_q_ml_min_spelling_gives_the_same_cases(tmp_path):
    new = tmp_path / "new.toml"
    new.write_text(UNITS)
    old = tmp_path / "old.toml"
    old.write_text(UNITS.replace('Q = { logspace = ["5 mL/min", "220 mL/min"], num = 3 }',
                                 "Q_mL_min = { logspace = [5.0, 220.0], num = 3 }"))
    with pytest.warns(FutureWarning, match="Q_mL_min is deprecated"):
        cfg_old = sw.load_sweep_config(old)
    cfg_new = sw.load_sweep_config(new)
    ids = [[c.case_id for c in sw.expand_cases(c.base, c.vary, numerics=c.numerics, runner="r")]
           for c in (cfg_old, cfg_new)]
    assert ids[0] == ids[1]  # same SI floats, so the same case ids
    path = tmp_path / "cases.toml"
    path.write_text('[sweep]\nrunner = "demo"\n[[cases]]\nQ = "10 mL/min"\n')
    assert sw.load_sweep_config(path).vary == [{"Q": 10 * ML_PER_MIN}]


@pytest.mark.parametrize(("text", "match"), [
    ("[vary]\neta_0 = [1.0]\n", r"unknown sweep name\(s\) eta_0; .* Did you mean eta_o\?$"),
    ("[parameters]\nKK = 1.0\n", r"unknown Parameters name\(s\) KK; .* Did you mean K\?$"),
    ('[vary]\nK = ["200 mL"]\n', r"K = '200 mL' has the wrong dimension \(\[length\]\^3\); "
                                 r"expected a quantity in Pa"),
    ('[vary]\nQ = { logspace = ["5 mL/min", "2 kPa"], num = 3 }\n',
     r"Q = '2 kPa' has the wrong dimension"),
])
def test_bad_unit_or_name_is_one_line(tmp_path, text, match):
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=match) as err:
        sw.load_sweep_config(path)
    assert "\n" not in str(err.value)


def test_the_api_sweep_names_get_did_you_mean():
    with pytest.raises(ValueError, match=r"Did you mean cells\?$"):
        sw.expand_cases(Parameters.paper(), {"cels": [10]}, numerics=Numerics(), runner="r")


def test_the_api_sweep_converts_values_with_units_and_dedupes_spellings():
    cases = sw.expand_cases(Parameters.paper(), {"Q": ["50 mL/min", 50e-6 / 60]},
                            numerics=Numerics(), runner="r")
    assert len(cases) == 1  # the two spellings of one value: one case
    assert cases[0].varied == {"Q": 50e-6 / 60}  # the table shows SI
    cases = sw.expand_cases(Parameters.paper(), [{"K": "100 kPa"}], numerics=Numerics(),
                            runner="r")
    assert cases[0].params.K == 1e5 and cases[0].varied == {"K": 1e5}
