"""The run Dataset, summary.json, atomic files, validity reporting and typed errors."""

import json
import math

import numpy as np
import pytest

from photoporo import (
    ConvergenceError,
    ModelValidityWarning,
    Numerics,
    Parameters,
    read_run,
    simulate,
    summary,
    write_run,
)
from photoporo.results.dataset import SUMMARY_KEYS


@pytest.fixture(scope="module")
def small_run():
    return simulate(Parameters.paper(), Numerics(cells=20, t_end=2.5, output_interval=0.5))


def test_dataset_is_self_describing(small_run):
    ds = small_run
    assert set(ds.coords) >= {"t", "r", "r_node"}
    for name in ("p", "S_w", "u_r", "eps_kk", "sigma_rr_eff", "sigma_tt_eff", "delta_sigma_eff",
                 "P_inj", "V_w_injected", "V_w_pack", "V_w_produced", "V_o_produced"):
        assert name in ds
    for name, var in {**ds.data_vars, **ds.coords}.items():
        assert var.attrs.get("units") is not None, name
        assert var.attrs.get("long_name"), name
    assert ds.u_r.dims == ("t", "r_node") and ds.p.dims == ("t", "r")
    assert json.loads(ds.attrs["parameters"])["eta_o"] == 291.3
    assert json.loads(ds.attrs["numerics"])["cells"] == 20
    assert ds.attrs["photoporo_version"]
    assert math.isfinite(ds.attrs["breakthrough_time_s"])
    # boundary conditions hold in the output
    assert np.all(ds.u_r.isel(r_node=-1) == 0.0)
    assert float(ds.S_w.isel(t=0).max()) == 0.0


def test_effective_stress_consistency(small_run):
    """sigma' from the stored strains (eq. 12) and sigma'_t > sigma'_r everywhere."""
    prm = Parameters.paper()
    ds = small_run.isel(t=slice(1, None))
    np.testing.assert_allclose(ds.eps_kk, ds.eps_rr + ds.eps_tt, rtol=1e-10, atol=1e-14)
    s_rr = prm.lam * ds.eps_kk + 2 * prm.G * ds.eps_rr
    np.testing.assert_allclose(ds.sigma_rr_eff, s_rr, rtol=1e-10, atol=1e-9)
    assert bool((ds.sigma_tt_eff > ds.sigma_rr_eff).all())


def test_summary_keys(small_run):
    s = summary(small_run)
    for key in SUMMARY_KEYS:
        assert key in s
    assert s["peak_P_inj_Pa"] == pytest.approx(float(small_run.P_inj_series.max()))
    assert s["max_hoop_effective_stress_Pa"] == pytest.approx(
        float(small_run.sigma_tt_eff_port_series.max()))
    assert s["cells"] == 20 and s["steps"] > 10


def test_validity_of_the_small_strain_model_is_reported():
    with pytest.warns(ModelValidityWarning, match="strain magnitude"):
        ds = simulate(Parameters.paper(), Numerics(cells=20, t_end=0.5))
    s = summary(ds)
    assert s["max_abs_strain"] > 0.1
    assert any("small-strain" in w for w in s["validity_warnings"])


def test_netcdf_round_trip_and_nan_refusal(small_run, tmp_path):
    path = write_run(small_run, tmp_path / "run.nc")
    back = read_run(path)
    np.testing.assert_array_equal(back.p.values, small_run.p.values)
    assert back.attrs["breakthrough_time_s"] == small_run.attrs["breakthrough_time_s"]
    bad = small_run.copy(deep=True)
    bad["p"][1, 3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        write_run(bad, tmp_path / "bad.nc")
    assert not (tmp_path / "bad.nc").exists()
    assert not list(tmp_path.glob("*.part"))


def test_convergence_error_names_time_and_residual():
    num = Numerics(cells=10, t_end=0.1, max_newton_iterations=1, newton_tol=1e-30, dt_min=1e-6)
    with pytest.raises(ConvergenceError) as err:
        simulate(Parameters.paper(), num)
    assert err.value.time == 0.0
    assert "dt_min" in str(err.value) and "residual" in str(err.value)
