"""Property tests of the fuzz campaign's kinds of hostile input (issue 20, section 6).

Each kind once silently changed meaning or failed badly: a decimal comma (``1,5`` read as 15),
a list (``[1, 2]`` read as its last element), a 100,000-character number (pint parsing for
minutes), an invisible format character, a setting given twice with different values (the
later silently won, unchecked), a 20,000-deep TOML (RecursionError), a byte-order mark, a long
legal folder name (staging names over 255 bytes). For every generated value the reading either
refuses it with a one-line ValueError naming the setting, or (BOM, long names) accepts it with
the same meaning as the plain input.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from photoporo.cli import main
from photoporo.cli.options import case_from_args
from photoporo.dataclass_fields import parse_value
from photoporo.io.casefile import load_toml
from photoporo.io.results_folder import transaction
from photoporo.parameters import Numerics, Parameters

SETTINGS = settings(max_examples=60, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])
FLOAT_FIELDS = ("K", "Q", "M", "r0", "h", "eta_o")
NUMERIC_FIELDS = ("output_interval", "dt_initial", "dt_max", "coupling_tol")
digits = st.integers(0, 999).map(str)


def _refused(cls, name: str, text: str) -> str:
    with pytest.raises(ValueError) as info:
        parse_value(cls, name, text)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(f"{name} = ")
    return msg


@SETTINGS
@given(st.sampled_from(FLOAT_FIELDS), digits, digits, st.sampled_from(["", " mL/min", " kPa"]))
def test_a_decimal_comma_is_refused(name, a, b, unit):
    msg = _refused(Parameters, name, f"{a},{b}{unit}")
    assert "comma" in msg


@SETTINGS
@given(st.sampled_from(FLOAT_FIELDS + NUMERIC_FIELDS),
       st.lists(st.floats(1e-3, 1e3), min_size=1, max_size=4),
       st.sampled_from(["[{}]", "{{{}}}", "[{}", "{}]"]))
def test_a_list_is_refused_not_reduced_to_one_element(name, values, form):
    cls = Parameters if name in FLOAT_FIELDS else Numerics
    _refused(cls, name, form.format(", ".join(map(repr, values))))


@SETTINGS
@given(st.sampled_from(FLOAT_FIELDS + NUMERIC_FIELDS), st.integers(101, 200_000),
       st.sampled_from("1x.e-"))
def test_a_very_long_value_is_refused_at_once(name, length, ch):
    cls = Parameters if name in FLOAT_FIELDS else Numerics
    start = time.perf_counter()
    msg = _refused(cls, name, "1" + ch * (length - 1))
    assert time.perf_counter() - start < 0.5  # was: over 60 s inside pint
    assert len(msg) < 300 and "characters long" in msg


@SETTINGS
@given(st.sampled_from(FLOAT_FIELDS), st.floats(1e-3, 1e3),
       st.characters(categories=["Cf", "Cc", "Zl", "Zp"]), st.booleans())
def test_an_invisible_character_is_refused(name, value, ch, before):
    text = f"{ch}{value!r} Pa" if before else f"{value!r} Pa{ch}"
    if not text.strip():
        return
    msg = _refused(Parameters, name, text)
    assert "invisible character" in msg or "not a valid" in msg


def _args(sets, **flags):
    return argparse.Namespace(config=None, set=sets, cells=flags.get("cells"),
                              t_end=flags.get("t_end"), max_wall_s=None)


@SETTINGS
@given(st.sampled_from(["K", "t_end", "dS_max", "Q"]), st.floats(0.01, 0.9),
       st.floats(0.01, 0.9))
def test_a_setting_given_twice_with_different_values_is_refused(name, a, b):
    sets = [f"{name}={a!r}", f"{name}={b!r}"]
    if a == b:
        case_from_args(_args(sets))  # the same value twice is harmless
        return
    with pytest.raises(ValueError, match=f"^{name} is given twice with different values"):
        case_from_args(_args(sets))


@SETTINGS
@given(st.floats(0.0, 10.0), st.floats(0.01, 10.0))
def test_set_t_end_beside_the_t_end_flag_must_agree(a, b):
    if a == b:
        assert case_from_args(_args([f"t_end={a!r}"], t_end=b))[1].t_end == b
        return
    with pytest.raises(ValueError, match="--t-end"):
        case_from_args(_args([f"t_end={a!r}"], t_end=b))


@settings(max_examples=8, deadline=None, derandomize=True)
@given(st.integers(500, 30_000), st.sampled_from(["[", "{ a = "]))
def test_a_deeply_nested_case_file_is_bad_input(depth, opener):
    closer = "]" if opener == "[" else " }"
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "deep.toml"
        path.write_text("[parameters]\nK = " + opener * depth + "1" + closer * depth + "\n")
        with pytest.raises(ValueError) as info:
            load_toml(path)
        assert "\n" not in str(info.value)


@SETTINGS
@given(st.sampled_from(["\n", "\r\n"]), st.booleans(), st.sampled_from(["50 mL/min", "1e-6"]))
def test_a_byte_order_mark_and_crlf_mean_the_same_case(newline, bom, q):
    text = newline.join(["[parameters]", f'Q = "{q}"', "[numerics]", "cells = 30", ""])
    with tempfile.TemporaryDirectory() as d:
        plain, odd = Path(d) / "a.toml", Path(d) / "b.toml"
        plain.write_text(text.replace("\r\n", "\n"), encoding="utf-8")
        odd.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.encode())
        assert load_toml(odd) == load_toml(plain)


@settings(max_examples=12, deadline=None, derandomize=True)
@given(st.integers(1, 250), st.sampled_from("ab-_.é"))
def test_every_legal_folder_name_gets_staging_names_under_255_bytes(length, ch):
    name = ("r" + ch * 250)[:length]
    if len(name.encode()) > 255 or name in (".", ".."):
        return
    with tempfile.TemporaryDirectory() as d:
        folder = Path(d) / name
        with transaction(folder) as txn:
            (txn.stage / "run.nc").write_text("x")
            assert all(len(n.encode()) <= 255 for n in os.listdir(d))
        assert os.listdir(d) == [name]


@pytest.mark.parametrize("argv", [
    ["fit", "trace.csv", "--workers", "0", "--out", "o"],
    ["fit", "trace.csv", "--profile-points", "-1", "--out", "o"],
    ["simulate", "--cells", "0", "--out", "o"],
    ["simulate", "--set", "K=1e-3 Pa\u202e", "--out", "o"],
    ["simulate", "--set", "output_interval=1,5", "--out", "o"],
    ["simulate", "--set", "t_end=0", "--t-end", "6", "--out", "o"],
])
def test_the_campaign_inputs_are_one_line_exit_2(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and err.startswith("photoporo: error")
    assert sorted(os.listdir(tmp_path)) == []  # nothing written, not even a lock file
