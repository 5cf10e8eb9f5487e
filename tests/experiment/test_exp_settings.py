"""AnalysisSettings: frozen, validated (one-line errors naming field, value, valid range), the
CLI's copies of the defaults equal to the dataclasses', and built by ``photoporo analyze``."""

import dataclasses

import pytest

from photoporo.cli.analyze_options import MAX_STEP_D, PEGS_DEFAULTS, RIM_DEFAULTS
from photoporo.experiment.detection.rim import RimSettings
from photoporo.experiment.photoelastic.pegs import PegsSettings
from photoporo.experiment.settings import AnalysisSettings

BASE = {"pixel_size_m": 1e-4, "frame_rate_hz": 10.0, "particle_diameter_m": 2e-3}


def test_cli_defaults_are_the_dataclasses():
    assert RIM_DEFAULTS == dataclasses.asdict(RimSettings())
    assert PEGS_DEFAULTS == dataclasses.asdict(PegsSettings())
    assert MAX_STEP_D == AnalysisSettings(**BASE).max_step_d


def test_settings_are_frozen_and_normalised():
    s = AnalysisSettings(**{**BASE, "particle_diameter_m": "0.003,0.002"}, sign=-1,
                         snapshot_frames=[0, 2], centre_px=(10, 20))
    assert s.particle_diameter_m == (0.002, 0.003)
    assert s.sign == -1.0 and s.snapshot_frames == (0, 2) and s.centre_px == (10.0, 20.0)
    assert s.mean_diameter_m == pytest.approx(0.0025)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.memory = 3
    d = s.to_dict()
    assert d["rim"] == dataclasses.asdict(RimSettings()) and d["pegs"]["subtract_weight"] == 0.5
    assert dataclasses.replace(s, memory=2).memory == 2


@pytest.mark.parametrize("field, value, valid", [
    ("pixel_size_m", 0.0, "(0, inf)"), ("frame_rate_hz", -1.0, "(0, inf)"),
    ("particle_diameter_m", "a,b", "positive numbers"), ("memory", -1, ">= 0"),
    ("memory", 1.5, ">= 0"), ("max_step_d", 0.0, "(0, inf)"), ("channel", "pink", "gray"),
    ("detector", "magic", "rim"), ("darkfield_channel", "auto", "blue"),
    ("intensity_radius_fraction", 1.2, "(0, 1]"), ("imaging", "side", "lightfield"),
    ("F_per_pa", -2.0, "(0, inf)"), ("sign", 2, "'auto', +1 or -1"),
    ("darkfield_background_frame", -1, ">= 0"), ("bin_width_m", 0.0, "(0, inf)"),
    ("packing_fraction", 0.0, "(0, 1]"), ("workers", 0, ">= 1"),
    ("centre_method", "guess", "pack"), ("centre_px", (1.0,), "two finite numbers"),
    ("snapshot_frames", [-1], ">= 0"), ("rim", {"min_rim_support": 0.2}, "RimSettings"),
    ("pegs", None, "PegsSettings"), ("minmass", -5.0, "[0, inf)")])
def test_bad_field_is_a_one_line_error_naming_it(field, value, valid):
    with pytest.raises(ValueError) as e:
        AnalysisSettings(**{**BASE, field: value})
    msg = str(e.value)
    assert msg.startswith(field + " = ") and valid in msg and "\n" not in msg, msg


def test_analyze_experiment_takes_settings_or_keywords_not_both():
    from photoporo.experiment import analyze_experiment

    with pytest.raises(ValueError, match="together"):
        analyze_experiment(None, AnalysisSettings(**BASE), memory=2)
    with pytest.raises(ValueError, match="memory = -3"):
        analyze_experiment(None, **BASE, memory=-3)
    with pytest.raises(ValueError, match="settings = "):
        analyze_experiment(None, {"memory": 2})


def test_cli_builds_the_settings_and_names_the_option(tmp_path):
    import argparse

    from photoporo.cli.analyze_options import add_analyze_arguments, analysis_settings

    ap = argparse.ArgumentParser()
    add_analyze_arguments(ap)
    args = ap.parse_args(["f", "--pixel-size-m", "1e-4", "--frame-rate-hz", "5",
                          "--particle-diameter-m", "2e-3", "--max-step-d", "0.3",
                          "--pegs-subtract-channel", "none", "--pegs-contrast-limits",
                          "0,1", "--imaging", "lightfield", "--min-rim-support", "0.4",
                          "--out", str(tmp_path)])
    s = analysis_settings(args)
    assert s.max_step_d == 0.3 and s.imaging == "lightfield"
    assert s.pegs == PegsSettings(subtract_channel=None, contrast_limits=(0.0, 1.0))
    assert s.rim.min_rim_support == 0.4
    for opt, val, name in (("--max-step-d", "-1", "--max-step-d = -1.0"),
                           ("--pegs-subtract-weight", "-2", "--pegs-subtract-weight = -2.0"),
                           ("--pegs-contrast-limits", "0.9,0.1", "--pegs-contrast-limits"),
                           ("--intensity-radius-fraction", "2",
                            "--intensity-radius-fraction = 2.0")):
        bad = ap.parse_args(["f", "--pixel-size-m", "1e-4", "--frame-rate-hz", "5",
                             "--particle-diameter-m", "2e-3", opt, val, "--out", "o"])
        with pytest.raises(ValueError) as e:
            analysis_settings(bad)
        assert str(e.value).startswith(name), str(e.value)


def test_analyze_help_lists_the_new_options_with_defaults():
    import argparse

    from photoporo.cli.analyze_options import add_analyze_arguments

    ap = argparse.ArgumentParser()
    add_analyze_arguments(ap)
    text = " ".join(ap.format_help().split())
    for opt in ("--max-step-d", "--imaging", "--pegs-force-channel", "--pegs-subtract-channel",
                "--pegs-subtract-weight", "--pegs-contrast-limits", "--search-range-m",
                "--memory"):
        assert opt in text
    assert "(default 0.5)" in text and "(default 0.01,0.99)" in text
    assert "(default green)" in text and "(default red)" in text
