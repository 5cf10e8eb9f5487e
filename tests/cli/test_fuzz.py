"""Property-based fuzz of ``photoporo simulate``: ``--set`` values and case TOML documents.

For any input: the exit code is 0, 1 or 2; a failure prints exactly one error line on stderr
(after, at most, the one-line plausibility warnings printed before a run), never a traceback;
no numpy RuntimeWarning escapes; and every file a successful run wrote is free of NaN (netCDF
fields and attributes, strict JSON). The runs are in-process through
:func:`photoporo.cli.main` (a few hundred examples in seconds) with a step budget standing in
for the step controller's own (a run the fuzzer makes crawl ends as a ConvergenceError, exit 1),
and a few real subprocess runs check the same from outside.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import netCDF4
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import photoporo.model
from photoporo.cli import main
from photoporo.model import ConvergenceError
from photoporo.parameters import Numerics, Parameters

BASE = ["--cells", "8", "--t-end", "0.05", "--quiet"]
STEP_BUDGET = 400
NAMES = ([f.name for f in dataclasses.fields(Parameters)]
         + [f.name for f in dataclasses.fields(Numerics)])
SETTINGS = settings(max_examples=150, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])

values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(min_value=1e-12, max_value=1e6).map(repr),
    st.integers(-10, 60).map(str),
    st.sampled_from(["true", "false", "", " ", "1e400", "-0", "0x10", "1,2", "0.01,0.02",
                     "[1]", "nan", "-inf", "implicit", "sequential", "water", "cell", "paper",
                     "conservative", "1_000", "٣"]),
    st.text(max_size=8),
)
names = st.one_of(st.sampled_from(NAMES), st.sampled_from(["", "nope", "Q ", "q", "a\nb"]),
                  st.text(max_size=6))


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else
                                             "-inf" if v == -math.inf else repr(v))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)  # JSON's escapes are valid in TOML basic strings
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


scalars = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                    st.floats(min_value=1e-9, max_value=1e4), st.integers(-5, 50),
                    st.booleans(), st.text(max_size=5))
toml_values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=3), st.dictionaries(st.sampled_from(NAMES[:5]), inner, max_size=2)),
    max_leaves=4)
tables = st.dictionaries(st.one_of(st.sampled_from(NAMES), st.text(max_size=4)), toml_values,
                         max_size=3)


@st.composite
def toml_documents(draw) -> str:
    lines = []
    for key, value in draw(st.dictionaries(st.sampled_from(NAMES[:4]), toml_values,
                                           max_size=2)).items():
        lines.append(f"{key} = {_toml_value(value)}")
    for table in draw(st.lists(st.sampled_from(["parameters", "numerics", "other"]),
                               max_size=2, unique=True)):
        header = f"[[{table}]]" if draw(st.booleans()) and draw(st.booleans()) else f"[{table}]"
        lines.append(header)
        for key, value in draw(tables).items():
            lines.append(f"{json.dumps(key)} = {_toml_value(value)}")
    if draw(st.integers(0, 9)) == 0:
        lines.append(draw(st.text(max_size=20)))  # raw noise: often not TOML at all
    return "\n".join(lines) + "\n"


@pytest.fixture
def step_budget(monkeypatch):
    """Stop any run after STEP_BUDGET accepted steps with a ConvergenceError (exit 1)."""
    real = photoporo.model.simulate

    def budgeted(params, numerics, progress=None):
        count = [0]

        def counting(t: float) -> None:
            count[0] += 1
            if count[0] > STEP_BUDGET:
                msg = f"fuzz step budget of {STEP_BUDGET} steps reached at t = {t:g} s"
                raise ConvergenceError(msg, time=t, residual=math.nan)
            if progress is not None:
                progress(t)

        return real(params, numerics, progress=counting)

    monkeypatch.setattr(photoporo.model, "simulate", budgeted)


def _no_nan_in(folder: Path) -> None:
    with netCDF4.Dataset(folder / "run.nc") as nc:
        for name, var in nc.variables.items():
            assert np.all(np.isfinite(var[:])), name
        for name in nc.ncattrs():
            v = nc.getncattr(name)
            if isinstance(v, float | np.floating):
                assert math.isfinite(v), name

    def bad(token):
        raise AssertionError(f"{token} in summary.json")

    json.loads((folder / "summary.json").read_text(), parse_constant=bad)


class _Runner:
    def __init__(self, root: Path) -> None:
        self.root = root
        self.n = 0
        self.codes: dict[int, int] = {}

    def __call__(self, argv: list[str]) -> int:
        self.n += 1
        out = self.root / f"o{self.n}"
        err = io.StringIO()
        with warnings.catch_warnings(record=True) as caught, contextlib.redirect_stderr(err), \
                contextlib.redirect_stdout(io.StringIO()):
            warnings.simplefilter("always")
            code = main([*argv, "--out", str(out)])
        text = err.getvalue()
        self.codes[code] = self.codes.get(code, 0) + 1
        assert code in (0, 1, 2), (argv, code, text)
        assert "Traceback" not in text and "RuntimeWarning" not in text, (argv, text)
        assert not [w for w in caught if issubclass(w.category, RuntimeWarning)], (
            argv, [str(w.message) for w in caught])
        if code == 0:
            _no_nan_in(out)
            assert all(line.startswith("photoporo: warning: ") for line in text.splitlines())
        else:
            # one error line, last; before it at most the warnings printed ahead of a run
            # (plausibility: a likely unit mistake), one line each
            lines = text.splitlines()
            assert text.endswith("\n") and lines[-1].startswith("photoporo: error: "), (
                argv, text)
            assert all(line.startswith("photoporo: warning: ") for line in lines[:-1]), (
                argv, text)
            assert not out.exists()
        return code


@pytest.fixture
def runner(tmp_path, step_budget):
    return _Runner(tmp_path)


@SETTINGS
@given(name=names, value=values)
def test_fuzz_set_values(runner, name, value):
    runner(["simulate", *BASE, "--no-figures", "--set", f"{name}={value}"])


@SETTINGS
@given(pairs=st.lists(st.tuples(st.sampled_from(NAMES), values), min_size=2, max_size=3))
def test_fuzz_several_set_values(runner, pairs):
    argv = ["simulate", *BASE, "--no-figures"]
    for name, value in pairs:
        argv += ["--set", f"{name}={value}"]
    runner(argv)


@pytest.mark.slow  # 8-9 s; the default set keeps a faster test of the same kind
@SETTINGS
@given(doc=toml_documents())
def test_fuzz_case_toml_documents(runner, doc, tmp_path):
    cfg = tmp_path / f"case{runner.n}.toml"
    cfg.write_text(doc, encoding="utf-8", errors="surrogatepass")
    runner(["simulate", "--config", str(cfg), *BASE, "--no-figures"])


@pytest.mark.parametrize("argv", [
    ["--set", "Q=true"],
    # the default set keeps two real processes; the in-process fuzz covers these messages
    pytest.param(["--set", "bad\nname\x1b=1"], marks=pytest.mark.slow),
    pytest.param(["--set", "output_interval=1e-9"], marks=pytest.mark.slow),
    ["--config", "{cfg}"],
])
def test_fuzz_real_processes(argv, tmp_path):
    """The same properties from outside: a real ``photoporo`` process and its stderr."""
    cfg = tmp_path / "case.toml"
    cfg.write_text("[[parameters]]\nQ = 1e-6\n[numerics]\noutput_times = [[0.1]]\n")
    argv = [a.replace("{cfg}", str(cfg)) for a in argv]
    proc = subprocess.run([sys.executable, "-m", "photoporo", "simulate", *BASE, *argv,
                           "--out", str(tmp_path / "o")], capture_output=True, text=True,
                          check=False)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("photoporo: error: ")
    assert "Traceback" not in proc.stderr and not (tmp_path / "o").exists()
