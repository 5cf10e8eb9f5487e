"""Case expansion and case ids (photoporo.sweeps.cases)."""

import dataclasses
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from photoporo import sweeps as sw
from photoporo.dataclass_fields import field_names
from photoporo.parameters import ML_PER_MIN, Numerics, Parameters

sys.path.insert(0, str(Path(__file__).parent))
from sweep_support import BASE, NUM, VARY  # noqa: E402


def test_grid_expansion_order_and_count():
    cases = sw.expand_cases(BASE, VARY, numerics=NUM, runner="r")
    assert len(cases) == 6
    assert [c.varied for c in cases[:3]] == [
        {"eta_o": 29.13, "Q": q} for q in VARY["Q"]]
    assert cases[4].params.eta_o == 291.3 and cases[4].params.Q == 50 * ML_PER_MIN
    # everything else is the base case
    assert cases[4].params.K == BASE.K and cases[4].numerics == NUM


def test_zip_list_and_numerics_variation():
    z = sw.expand_cases(BASE, {"Q": [1e-6, 2e-6], "cells": [20, 40]}, numerics=NUM,
                        runner="r", mode="zip")
    assert [(c.params.Q, c.numerics.cells) for c in z] == [(1e-6, 20), (2e-6, 40)]
    lst = sw.expand_cases(BASE, [{"Q": 1e-6}, {"eta_o": 10.0, "t_end": 1.0}, {"Q": 1e-6}],
                          numerics=NUM, runner="r")
    assert len(lst) == 2  # the duplicate is dropped
    assert lst[1].numerics.t_end == 1.0
    with pytest.raises(ValueError, match="needs lists of one length"):
        sw.expand_cases(BASE, {"Q": [1e-6, 2e-6], "cells": [20]}, numerics=NUM, runner="r",
                        mode="zip")


def test_unknown_names_are_rejected_with_the_valid_names():
    with pytest.raises(ValueError, match=r"unknown sweep name\(s\) etao; valid names are the "
                                         r"parameters Q, eta_w, eta_o, .* numerical settings "
                                         r"cells, t_end"):
        sw.sweep(BASE, {"etao": [1.0]}, numerics=NUM, runner=sw.demo_runner, workers=1)


def test_out_of_range_values_are_rejected_before_anything_runs(tmp_path):
    with pytest.raises(ValueError, match=r"eta_o = -1 Pa s is out of range"):
        sw.sweep(BASE, {"eta_o": [1.0, -1.0]}, numerics=NUM, runner=sw.demo_runner,
                 out_dir=tmp_path, workers=1)
    assert not (tmp_path / "cases").exists()


def test_case_id_depends_on_values_only_and_is_stable_across_processes():
    a = sw.case_id(BASE.replace(Q=1e-6, eta_o=10.0), NUM, "r")
    b = sw.case_id(Parameters(eta_o=10.0, Q=1e-6), Numerics(t_end=0.5, cells=20), "r")
    assert a == b and len(a) == 16
    assert sw.case_id(BASE.replace(Q=1e-6, eta_o=10.0), NUM, "other") != a
    assert sw.case_id(BASE.replace(Q=1e-6, eta_o=10.0 + 1e-12), NUM, "r") != a
    assert sw.case_id(BASE.replace(Q=1e-6, eta_o=10.0), NUM.replace(cells=21), "r") != a
    code = ("from photoporo import sweeps as sw; from photoporo.parameters import *;"
            "print(sw.case_id(Parameters(eta_o=10.0, Q=1e-6), Numerics(t_end=0.5, cells=20),"
            " 'r'))")
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, check=True).stdout.strip()
    assert out == a


# ---- identity: every input that changes a result changes the id (issue 12, section 5) ----
# settings valid only together with another one (Numerics validates the pair)
REQUIRES = {"permeability": {"mechanics": "finite-strain"},
            "grid_grading": {"mechanics": "finite-strain"}}
# fields whose default is None and whose valid range excludes the generic 0.01
NONE_ALTERNATIVE = {"grid_grading": 2.0}


def _changed_value(draw, cls, name):
    """A valid value of field ``name`` of ``cls`` other than its default."""
    field = next(f for f in dataclasses.fields(cls) if f.name == name)
    default = field.default
    if name == "output_times":
        return tuple(draw(st.lists(st.floats(0.0, NUM.t_end), min_size=1, max_size=4)))
    if isinstance(default, str):
        choices = sorted(set(re.findall(r"'([\w-]+)'", field.metadata.get("doc", ""))) - {default})
        assert choices, f"no alternative value of {name} found in its documentation"
        return draw(st.sampled_from(choices))
    if isinstance(default, bool):
        return not default
    if isinstance(default, int):
        return default + draw(st.sampled_from([-1, 1, 2, 7]))
    if name in NONE_ALTERNATIVE:
        return NONE_ALTERNATIVE[name] * draw(st.floats(1.0, 2.0))
    if default is None or default == 0.0:
        return draw(st.floats(1e-3, 0.1))
    factor = draw(st.floats(0.5, 2.0).filter(lambda f: f != 1.0))
    return default * factor


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(data=st.data())
def test_changing_any_field_of_parameters_or_numerics_changes_the_case_id(data):
    cls = data.draw(st.sampled_from([Parameters, Numerics]))
    name = data.draw(st.sampled_from(field_names(cls)))
    value = _changed_value(data.draw, cls, name)
    base = BASE if cls is Parameters else NUM
    try:
        changed = base.replace(**{name: value})
    except ValueError:
        assume(False)
    assume(getattr(changed, name) != getattr(base, name))
    ref = sw.case_id(BASE, NUM, "r")
    if cls is Parameters:
        assert sw.case_id(changed, NUM, "r") != ref, name
    else:
        assert sw.case_id(BASE, changed, "r") != ref, name


@pytest.mark.parametrize(("cls", "name"), [(Parameters, n) for n in field_names(Parameters)]
                         + [(Numerics, n) for n in field_names(Numerics)])
def test_every_field_changes_the_case_id(cls, name):
    """Each field once, with a fixed alternative value (the property test above draws them)."""
    field = next(f for f in dataclasses.fields(cls) if f.name == name)
    default = field.default
    base = BASE if cls is Parameters else NUM
    if name == "output_times":
        value = (0.1,)
    elif isinstance(default, str):
        value = sorted(set(re.findall(r"'([\w-]+)'", field.metadata.get("doc", ""))) - {default})[0]
    elif isinstance(default, int) and not isinstance(default, bool):
        value = default + 1
    elif name in NONE_ALTERNATIVE:
        value = NONE_ALTERNATIVE[name]
    elif default is None or default == 0.0:
        value = 0.01
    else:
        value = default * (1.1 if name in ("dt_max", "dt_growth") else 0.9)
    changed = base.replace(**{name: value, **REQUIRES.get(name, {})})
    assert getattr(changed, name) != getattr(base, name)
    ids = (sw.case_id(changed, NUM, "r") if cls is Parameters else sw.case_id(BASE, changed, "r"))
    assert ids != sw.case_id(BASE, NUM, "r")


def test_the_case_format_version_is_part_of_the_id():
    inputs = sw.case_inputs(BASE, NUM, "r")
    assert sw.cases.inputs_id(inputs) == sw.case_id(BASE, NUM, "r")
    assert sw.cases.inputs_id(inputs, sw.CASE_FORMAT + 1) != sw.case_id(BASE, NUM, "r")
