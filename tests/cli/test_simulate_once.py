"""``photoporo simulate`` checks plausibility once and computes the summary once (issue 20)."""

from __future__ import annotations

import pytest

from photoporo.cli import main

FAST = ["--cells", "8", "--t-end", "0.05", "--no-figures", "--quiet"]


@pytest.fixture
def calls(monkeypatch):
    import photoporo.precheck as precheck
    import photoporo.results as results

    n = {"plausibility": 0, "summary": 0}
    plausibility, summary = precheck.plausibility, results.summary

    def counted_plausibility(params):
        n["plausibility"] += 1
        return plausibility(params)

    def counted_summary(ds):
        n["summary"] += 1
        return summary(ds)

    monkeypatch.setattr(precheck, "plausibility", counted_plausibility)
    monkeypatch.setattr(results, "summary", counted_summary)
    return n


def test_a_run_computes_its_summary_once(tmp_path, calls):
    assert main(["simulate", *FAST, "--out", str(tmp_path / "o")]) == 0
    assert (tmp_path / "o" / "summary.json").is_file()
    assert calls == {"plausibility": 1, "summary": 1}


def test_an_implausible_case_is_checked_and_reported_once(tmp_path, calls, capsys):
    """Q = 100 m^3/s (meant mL/min): one check, one warning line before the run fails."""
    assert main(["simulate", *FAST, "--set", "Q=100", "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert calls["plausibility"] == 1
    assert err.count("did you mean 100 mL/min") == 1
    assert err.index("did you mean") < err.index("photoporo: error:")
