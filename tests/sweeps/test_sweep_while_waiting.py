"""``sweep(while_waiting=...)``: called once in this process while worker processes run."""

import os

import pytest

from photoporo import Parameters
from photoporo import sweeps as sw


def _calls():
    calls = []

    def note():
        calls.append(os.getpid())

    return calls, note


def test_called_once_while_the_pool_runs_and_the_table_is_unchanged():
    vary = {"Q": [1e-7 * k for k in range(1, 9)]}
    calls, note = _calls()
    with_hook = sw.sweep(Parameters.paper(), vary, runner=sw.DemoRunner(), workers=2,
                         quiet=True, while_waiting=note)
    assert calls == [os.getpid()]  # once, in this process (not in a worker)
    assert with_hook.attrs["executor"].startswith("processes x2")
    plain = sw.sweep(Parameters.paper(), vary, runner=sw.DemoRunner(), workers=1, quiet=True)
    cols = [c for c in plain.columns if c not in ("elapsed_s",)]
    assert with_hook[cols].equals(plain[cols])


def test_not_called_when_the_cases_run_here():
    calls, note = _calls()
    sw.sweep(Parameters.paper(), {"Q": [1e-7, 2e-7]}, runner=sw.DemoRunner(), workers=1,
             quiet=True, while_waiting=note)
    assert calls == []


def test_an_error_in_the_hook_reaches_the_caller():
    def boom():
        raise RuntimeError("hook failed")

    with pytest.raises(RuntimeError, match="hook failed"):
        sw.sweep(Parameters.paper(), {"Q": [1e-7 * k for k in range(1, 5)]},
                 runner=sw.DemoRunner(), workers=2, quiet=True, while_waiting=boom)
