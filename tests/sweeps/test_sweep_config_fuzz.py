"""Property-based fuzz of sweep TOML documents (issue 12, section 4): whatever the document,
:func:`load_sweep_config` returns a config or raises ValueError with a one-line message."""

from unittest import mock

from hypothesis import given, settings
from hypothesis import strategies as st

from photoporo import sweeps as sw

NAMES = ["Q", "Q_mL_min", "eta_o", "K", "nu", "S_wc", "cells", "t_end", "output_times",
         "coupling", "dt_max", "etao"]
scalars = (st.booleans() | st.integers(-3, 300) | st.floats(allow_nan=True)
           | st.sampled_from(["paper", "demo", "grid", "zip", "implicit", ".", "", "x\ny"]))
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=3)
                      | st.dictionaries(st.sampled_from(["values", "logspace", "linspace", "num",
                                                         "start"]), inner, max_size=3),
                      max_leaves=6)
table = st.dictionaries(st.sampled_from(NAMES), values, max_size=3)
sweep_table = st.dictionaries(st.sampled_from(["base", "mode", "runner", "keep_datasets",
                                               "demo_delay_s", "workers"]), values, max_size=3)
document = st.fixed_dictionaries({}, optional={
    "sweep": sweep_table | values, "parameters": table | values, "numerics": table | values,
    "vary": table | values, "cases": st.lists(table, max_size=3) | values,
    "sweeps": values})


@settings(max_examples=60, deadline=None)  # its counterexample is pinned below
@given(doc=document)
def test_any_document_is_a_config_or_a_one_line_value_error(doc):
    with mock.patch("photoporo.io.casefile.read_toml_file", return_value=doc):
        try:
            cfg = sw.load_sweep_config("fuzz.toml")
        except ValueError as exc:
            assert "\n" not in str(exc).strip(), str(exc)
            assert str(exc) == str(exc).strip()
        else:
            assert isinstance(cfg, sw.SweepConfig)


def test_a_grid_too_large_is_refused_before_it_is_built():
    import pytest

    from photoporo.parameters import Numerics, Parameters

    with pytest.raises(ValueError, match=r"the sweep has 1,000,000 cases \(1000 x 1000\); valid "
                                         r"range is at most 100,000 cases"):
        sw.expand_cases(Parameters.paper(), {"eta_o": list(range(1, 1001)),
                                             "K": list(range(1, 1001))},
                        numerics=Numerics(), runner="r")


def test_a_base_file_named_with_a_newline_gives_a_one_line_error():
    """Hypothesis found it: a control character in a path must not split the message."""
    doc = {"parameters": [], "sweep": {"base": "x\ny"}}
    with mock.patch("photoporo.io.casefile.read_toml_file", return_value=doc):
        try:
            sw.load_sweep_config("fuzz.toml")
        except ValueError as exc:
            assert "\n" not in str(exc), str(exc)
            assert "'x\\ny'" in str(exc)
        else:  # pragma: no cover
            raise AssertionError("a [parameters] array of tables was accepted")
