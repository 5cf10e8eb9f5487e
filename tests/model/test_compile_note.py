"""The first run on a machine says, on stderr, that it compiles (terminal or not; not --quiet)."""

from __future__ import annotations

import sys

import pytest

from photoporo.model import engine_numba


@pytest.fixture
def cold_cache(monkeypatch, tmp_path):
    """numba's cache as on a new machine: the kernel's index file does not exist."""
    monkeypatch.setattr(engine_numba, "_NOTE_DONE", False)
    cache = engine_numba.kn.newton._cache._cache_file
    monkeypatch.setattr(cache, "_index_path", str(tmp_path / "missing.nbi"))


def test_the_note_is_printed_when_stderr_is_not_a_terminal(cold_cache, capsys, monkeypatch):
    monkeypatch.delenv("PHOTOPORO_QUIET", raising=False)
    assert not sys.stderr.isatty()  # pytest captures it: not a terminal
    engine_numba.compile_note()
    engine_numba.compile_note()  # once per process
    err = capsys.readouterr().err
    assert err.count("compiling the numba kernel") == 1 and len(err.splitlines()) == 1


def test_quiet_silences_the_note(cold_cache, capsys, monkeypatch):
    monkeypatch.setenv("PHOTOPORO_QUIET", "1")
    engine_numba.compile_note()
    assert capsys.readouterr().err == ""


def test_a_warm_cache_prints_nothing(capsys, monkeypatch):
    monkeypatch.setattr(engine_numba, "_NOTE_DONE", False)
    monkeypatch.delenv("PHOTOPORO_QUIET", raising=False)
    from photoporo import Numerics, Parameters
    from photoporo.model.time_loop import Simulator

    Simulator(Parameters.paper(), Numerics(cells=10, t_end=0.01)).run()  # compiled and cached
    monkeypatch.setattr(engine_numba, "_NOTE_DONE", False)
    engine_numba.compile_note()
    assert "compiling" not in capsys.readouterr().err


def test_the_cli_quiet_flag_sets_and_restores_the_variable(monkeypatch, tmp_path):
    """--quiet holds PHOTOPORO_QUIET=1 while the command runs (its workers inherit it)."""
    import os

    from photoporo import cli

    seen = []
    monkeypatch.delenv("PHOTOPORO_QUIET", raising=False)
    args = cli.build_parser().parse_args(["simulate", "--quiet", "--out", str(tmp_path / "x")])
    args.func = lambda a: seen.append(os.environ.get("PHOTOPORO_QUIET")) or 0
    assert cli._call(args) == 0
    assert seen == ["1"] and "PHOTOPORO_QUIET" not in os.environ
