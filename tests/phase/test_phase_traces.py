"""Pressure traces: reading them and finding the fracture onset."""

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from photoporo import phase as pdg

sys.path.insert(0, str(Path(__file__).parent))
from phase_support import fingering_trace, fracture_trace  # noqa: E402


def test_onset_found_within_tolerance_on_noisy_traces(rng):
    """Stated tolerance: |P^frac - P_f| <= 2 % P_f and |t - t_f| <= 0.1 s, for 1 kPa white
    noise and +-30 kPa spikes at 100 Hz (the cusp is rounded by the 0.13 s smoothing window,
    which biases P^frac low by ~0.5 %)."""
    errors = []
    for _ in range(50):
        t, P = fracture_trace(rng)
        on = pdg.detect_fracture_onset(t, P)
        assert on.found
        errors.append(on.pressure_Pa / 150e3 - 1)
        assert abs(on.time_s - 1.5) <= 0.1
        assert on.noise_Pa == pytest.approx(1e3, rel=0.35)
    assert np.max(np.abs(errors)) <= 0.02


@pytest.mark.parametrize("t_f", [0.8, 3.0])
def test_onset_picks_the_first_peak_not_a_later_plateau_bump(rng, t_f):
    t, P = fracture_trace(rng, t_f=t_f, P_f=100e3)
    # a later, smaller bump on the plateau (a second fracture branch)
    P = P + 8e3 * np.exp(-((t - 5.0) / 0.15) ** 2)
    on = pdg.detect_fracture_onset(t, P)
    # at t_f = 3 s the rise is flat near the top (P within 1 % of P_f for 0.3 s), so only the
    # pressure and "before the later bump" are well defined
    assert abs(on.time_s - t_f) <= 0.3
    assert on.pressure_Pa == pytest.approx(100e3, rel=0.02)


def test_no_onset_in_a_fingering_trace(rng):
    for _ in range(20):
        t, P = fingering_trace(rng)
        assert not pdg.detect_fracture_onset(t, P).found


def test_onset_on_nonuniform_sampling(rng):
    t, P = fracture_trace(rng, spikes=0)
    keep = np.sort(rng.choice(t.size, t.size // 2, replace=False))
    on = pdg.detect_fracture_onset(t[keep], P[keep])
    assert on.pressure_Pa == pytest.approx(150e3, rel=0.02)


def test_select_option_is_validated():
    with pytest.raises(ValueError, match=r"select = 'last' is not valid; choose one of"):
        pdg.detect_fracture_onset(np.arange(10.0), np.arange(10.0), select="last")


def test_read_pressure_trace_with_named_columns(tmp_path):
    df = pd.DataFrame({"t [s]": [0.3, 0.1, 0.2, 0.4, 0.5, 0.6], "p [Pa]": [3, 1, 2, 4, 5, "x"]})
    path = tmp_path / "trace.csv"
    df.to_csv(path, index=False)
    tr = pdg.read_pressure_trace(path, time_column="t [s]", pressure_column="p [Pa]")
    assert list(tr.columns) == ["time_s", "pressure_Pa"]
    np.testing.assert_allclose(tr["time_s"], [0.1, 0.2, 0.3, 0.4, 0.5])
    np.testing.assert_allclose(tr["pressure_Pa"], [1, 2, 3, 4, 5])
    with pytest.raises(ValueError, match=r"pressure_column = 'P' is not a column of trace.csv; "
                                         r"valid columns are t \[s\], p \[Pa\]"):
        pdg.read_pressure_trace(path, time_column="t [s]", pressure_column="P")
    with pytest.raises(ValueError, match="does not exist"):
        pdg.read_pressure_trace(tmp_path / "missing.csv")
