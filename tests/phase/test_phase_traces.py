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
    tr = pdg.read_pressure_trace(path, time_column="t [s]", pressure_column="p [Pa]",
                                 strict=False)
    assert list(tr.columns) == ["time_s", "pressure_Pa"]
    np.testing.assert_allclose(tr["time_s"], [0.1, 0.2, 0.3, 0.4, 0.5])
    np.testing.assert_allclose(tr["pressure_Pa"], [1, 2, 3, 4, 5])
    with pytest.raises(ValueError, match=r"pressure_column = 'P' is not a column of trace.csv; "
                                         r"valid columns are t \[s\], p \[Pa\]"):
        pdg.read_pressure_trace(path, time_column="t [s]", pressure_column="P")
    with pytest.raises(ValueError, match="does not exist"):
        pdg.read_pressure_trace(tmp_path / "missing.csv")


@pytest.mark.parametrize("offset", [-0.4, -0.3, 0.3, 0.45])
def test_onset_parabolic_refinement_on_a_sharp_coarsely_sampled_peak(offset):
    """A parabolic peak whose vertex falls between two samples (dt = 0.1 s) is located by the
    three-point refinement to within 0.2 dt of the exact vertex t_f.

    Without the refinement the error would be |offset| >= 0.3 dt, with its sign reversed
    about 2 |offset| >= 0.6 dt; 0.2 dt is below both. (Noise-free: the only errors are the
    smoothing's and the refinement's.) The refined height is at least the highest sample's.
    """
    dt = 0.1
    t = np.arange(0.0, 6.0, dt)
    t_f = 3.0 + offset * dt
    P = 150e3 - 40e3 * (t - t_f) ** 2
    on = pdg.detect_fracture_onset(t, P, window_s=5 * dt)
    assert on.found
    assert abs(on.time_s - t_f) < 0.2 * dt
    _, smooth, _, _ = pdg.smooth_trace(t, P, window_s=5 * dt)
    assert on.pressure_Pa >= smooth.max() - 1e-9 * 150e3


# ---- the one trace reader: units, sigma, checks ----------------------------------------------
def _write(tmp_path, text, name="trace.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize(("header", "t_factor", "p_factor"), [
    ("t_s,P_inj_Pa", 1.0, 1.0),
    ("t_ms,P_inj_kPa", 1e-3, 1e3),
    ("t_min,P_inj_psi", 60.0, 6894.757293168361),  # 1 psi = 6894.757... Pa (exact by definition)
    ("time_s,P_inj_bar", 1.0, 1e5),
    ("t [s],pressure [MPa]", 1.0, 1e6),
])
def test_units_from_the_header(tmp_path, header, t_factor, p_factor):
    rows = "\n".join(f"{k},{10 * k}" for k in range(1, 7))
    tr = pdg.read_pressure_trace(_write(tmp_path, f"# a comment\n{header}\n{rows}\n"))
    np.testing.assert_allclose(tr["time_s"], np.arange(1, 7) * t_factor, rtol=1e-12)
    np.testing.assert_allclose(tr["pressure_Pa"], 10 * np.arange(1, 7) * p_factor, rtol=1e-12)
    assert list(tr.columns) == ["time_s", "pressure_Pa"]


def test_tsv_sigma_column_and_unit_options(tmp_path):
    rows = "\n".join(f"{k}\t{k}\t0.5" for k in range(1, 7))
    path = _write(tmp_path, f"t_ms\tP_inj_kPa\tsigma_kPa\n{rows}\n", "trace.tsv")
    tr = pdg.read_pressure_trace(path)
    np.testing.assert_allclose(tr["sigma_Pa"], 500.0)
    np.testing.assert_allclose(tr["pressure_Pa"], np.arange(1, 7) * 1e3)
    tr = pdg.read_pressure_trace(path, time_unit="s", pressure_unit="Pa")
    np.testing.assert_allclose(tr["time_s"], np.arange(1, 7))
    np.testing.assert_allclose(tr["sigma_Pa"], 0.5)
    rows = "\n".join(f"{k},{k}" for k in range(1, 7))
    tr = pdg.read_pressure_trace(_write(tmp_path, f"time,pressure\n{rows}\n"),
                                 time_column="time", pressure_column="pressure",
                                 pressure_unit="kPa")
    np.testing.assert_allclose(tr["pressure_Pa"], np.arange(1, 7) * 1e3)


@pytest.mark.parametrize(("text", "match"), [
    ("t_s,P_inj_Pa\n" + "".join(f"{k},1\n" for k in (1, 2, 3, 3, 4, 5)),
     r"time does not increase at row 4 \(3 s after 3 s\)"),
    ("t_s,P_inj_Pa\n" + "".join(f"{k},1\n" for k in (1, 2, 4, 3, 5, 6)),
     r"time does not increase at row 4"),
    ("t_s,P_inj_Pa\n1,1\n2,nan\n3,1\n4,1\n5,1\n6,1\n", r"row 2 holds a value that is not a "),
    ("t_s,P_inj_Pa\n1,1\n2,2\n3,3\n", r"has 3 numeric rows; valid range is at least 5"),
    ("t_s,P_inj_furlong\n" + "".join(f"{k},1\n" for k in range(6)),
     r"pressure unit = 'furlong' is not a unit of pressure"),
    ("t_kPa,P_inj_Pa\n" + "".join(f"{k},1\n" for k in range(6)),
     r"time unit = 'kPa' is not a unit of time"),
    ("t_s,P_inj_Pa,P_inj_Pa\n" + "".join(f"{k},1,1\n" for k in range(6)), r"duplicated"),
    ("a,b\n" + "".join(f"{k},1\n" for k in range(6)), r"has no time \(t_s, t_ms, \.\.\.\) col"),
    ("t_s,P_inj_Pa,sigma_Pa\n" + "".join(f"{k},1,0\n" for k in range(1, 7)),
     r"sigma = 0 Pa in row 1 is out of range"),
])
def test_bad_traces_one_line(tmp_path, text, match):
    with pytest.raises(ValueError, match=match) as exc:
        pdg.read_pressure_trace(_write(tmp_path, text))
    assert "\n" not in str(exc.value)
