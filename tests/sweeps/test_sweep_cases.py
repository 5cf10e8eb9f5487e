"""Case expansion and case ids (photoporo.sweeps.cases)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from photoporo import sweeps as sw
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
