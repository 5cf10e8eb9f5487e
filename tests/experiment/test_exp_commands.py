"""The analyze, calibrate and compare commands, end to end on small synthetic files."""

import json

import imageio.v3 as iio
import numpy as np
import pandas as pd
import pytest
import xarray as xr

from photoporo.cli import run_command
from photoporo.exact import pressurised_cylinder
from photoporo.experiment import synthetic
from photoporo.experiment.frames import write_frames

PX, D, RC = 1e-4, 2e-3, 0.015


_run = run_command


def _analyze_args(frames, out, *extra):
    return ["analyze", str(frames), "--pixel-size-m", str(PX), "--frame-rate-hz", "10",
            "--particle-diameter-m", str(D), "--out", str(out), "--quiet", *extra]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    root = tmp_path_factory.mktemp("exp")
    field = synthetic.CylinderField(P_pa=20e3, r0_m=4e-3, R_m=RC, K_pa=200e3, nu=0.4)
    exp = synthetic.synthetic_experiment(field, amplitudes=[0.0, 0.5, 1.0], pixel_size_m=PX,
                                         cell_radius_m=RC, F_per_pa=2e-3,
                                         invasion_radii_m=[0, 6e-3, 9e-3],
                                         rng=np.random.default_rng(5))
    write_frames(root / "bright", exp.brightfield)
    write_frames(root / "dark", exp.darkfield)
    return root, exp


def test_analyze_writes_tables_and_figures(files):
    root, exp = files
    out = root / "out"
    cx, cy = exp.centre_px
    assert _run(_analyze_args(root / "bright", out, "--centre", f"{cx},{cy}", "--darkfield",
                              str(root / "dark"), "--F-per-pa", "2e-3", "--invasion",
                              "--cell-radius-m", str(RC))) == 0
    meta = json.loads((out / "analysis.json").read_text())
    assert meta["n_frames"] == 3 and meta["sampling_radius_m"] == pytest.approx(3 * D)
    p = pd.read_csv(out / "particles.csv")
    for col in ("u_r_m", "eps_kk", "D2_min_m2", "intensity", "delta_sigma_eff_pa", "sign"):
        assert col in p.columns
    # the cylinder's delta sigma' is negative (radial chains): the automatic sign finds it
    last = p[p["frame"] == 2]
    assert (last["sign"] == -1).mean() > 0.9
    # u_r against the truth, matched by reference position (sub-pixel)
    truth = exp.truth[exp.truth["frame"] == 2]
    from scipy.spatial import cKDTree

    _, idx = cKDTree(truth[["X_m", "Y_m"]].to_numpy()).query(last[["X_m", "Y_m"]].to_numpy())
    assert np.sqrt(np.mean((last["u_r_m"].to_numpy() - truth["u_r_m"].to_numpy()[idx])
                           ** 2)) < 0.1 * PX
    for name in ("radial.csv", "stress_radial.csv", "invasion.csv", "fig5a_u_r_field.png",
                 "fig6b_eps_kk_radial.png", "fig8b_delta_sigma_radial.png", "fig_invasion.png"):
        assert (out / name).is_file(), name
    inv = pd.read_csv(out / "invasion.csv")
    assert inv.loc[2, "r_mean_m"] == pytest.approx(9e-3, abs=1e-3)


def test_compare_with_a_model_run(files, tmp_path):
    root, exp = files
    out = root / "out_cmp_src"
    _run(_analyze_args(root / "bright", out))
    r, rn, t = np.linspace(4e-3, RC, 20), np.linspace(4e-3, RC, 21), np.linspace(0, 0.3, 7)

    def sol(x, ti):
        return pressurised_cylinder(x, P=20e3 * min(ti / 0.2, 1.0), r0=4e-3, R=RC, K=200e3,
                                    nu=0.4)

    ds = xr.Dataset({
        "u_r": (("t", "r_node"), np.array([sol(rn, ti).u_r for ti in t])),
        "eps_kk": (("t", "r"), np.array([sol(r, ti).eps_kk for ti in t])),
        "delta_sigma_eff": (("t", "r"), np.array([sol(r, ti).delta_sigma_eff for ti in t])),
        "P_inj": (("t",), 20e3 * np.minimum(t / 0.2, 1.0))},
        coords={"t": t, "r": r, "r_node": rn}, attrs={"R": RC, "r0": 4e-3})
    ds.to_netcdf(tmp_path / "run.nc")
    cmp = tmp_path / "cmp"
    assert _run(["compare", str(out), str(tmp_path / "run.nc"), "--out", str(cmp),
                 "--quiet"]) == 0
    prof = pd.read_csv(cmp / "model_profiles.csv")
    # the model at t = 0.1 s (frame 1) is the cylinder at half pressure, interpolated in t
    m = prof[(prof["frame"] == 1) & prof["u_r_m"].notna()]
    np.testing.assert_allclose(m["u_r_m"], sol(m["r_m"].to_numpy(), 0.1).u_r, rtol=1e-10)
    assert (cmp / "fig5b_u_r_compare.png").is_file()
    with pytest.raises(ValueError, match="no experiment time"):
        _run(["compare", str(out), str(tmp_path / "run.nc"), "--out", str(cmp),
              "--time-offset-s", "10", "--quiet"])


def test_compare_refuses_a_run_of_another_cell_or_rescales_it(files, tmp_path):
    """A run of the paper's cell (R = 0.053 m) against a 0.015 m experiment: refused, naming
    both radii and the options; ``--rescale`` scales the model's lengths by 0.015 / 0.053
    (checked against the cylinder formula at the scaled radii); a results folder is a run."""
    root, _ = files
    out = root / "out_cmp_geom"
    _run(_analyze_args(root / "bright", out, "--cell-radius-m", str(RC)))
    R_run = 0.053
    rn, t = np.linspace(4e-3, R_run, 21), np.linspace(0, 0.3, 7)
    r = 0.5 * (rn[1:] + rn[:-1])

    def sol(x, ti):
        return pressurised_cylinder(x, P=20e3 * min(ti / 0.2, 1.0), r0=4e-3, R=R_run, K=200e3,
                                    nu=0.4)

    ds = xr.Dataset({
        "u_r": (("t", "r_node"), np.array([sol(rn, ti).u_r for ti in t])),
        "eps_kk": (("t", "r"), np.array([sol(r, ti).eps_kk for ti in t]))},
        coords={"t": t, "r": r, "r_node": rn}, attrs={"R": R_run, "r0": 4e-3})
    folder = tmp_path / "paper"
    folder.mkdir()
    ds.to_netcdf(folder / "run.nc")
    cmp = tmp_path / "cmp"
    with pytest.raises(ValueError, match=r"cell_radius_m = 0.015 m differs from the run's "
                                         r"R = 0.053 m.*--rescale.*--allow-geometry-mismatch"):
        _run(["compare", str(out), str(folder), "--out", str(cmp), "--quiet"])
    assert not cmp.exists()  # nothing written
    assert _run(["compare", str(out), str(folder), "--out", str(cmp), "--quiet",
                 "--rescale"]) == 0
    prof = pd.read_csv(cmp / "model_profiles.csv")
    m = prof[(prof["frame"] == 1) & prof["u_r_m"].notna()]
    k = RC / R_run
    np.testing.assert_allclose(m["r_m"], rn * k, rtol=1e-12)
    np.testing.assert_allclose(m["u_r_m"], k * sol(m["r_m"].to_numpy() / k, 0.1).u_r,
                               rtol=1e-10)
    assert _run(["compare", str(out), str(folder / "run.nc"), "--out", str(tmp_path / "c2"),
                 "--quiet", "--allow-geometry-mismatch"]) == 0
    with pytest.raises(ValueError, match="is a folder without run.nc"):
        _run(["compare", str(out), str(tmp_path), "--out", str(cmp), "--quiet"])


def test_calibrate_command(tmp_path):
    cal = synthetic.synthetic_calibration(pressures_pa=[2e3, 4e3, 6e3],
                                          inner_radii_m=[4e-3, 4.5e-3, 5e-3], F_per_pa=5e-3,
                                          pixel_size_m=5e-4, rng=np.random.default_rng(1))
    write_frames(tmp_path / "cal", cal.darkfield)
    cal.table.to_csv(tmp_path / "table.csv", index=False)
    cx, cy = cal.centre_px
    assert _run(["calibrate", str(tmp_path / "cal"), "--table", str(tmp_path / "table.csv"),
                 "--pixel-size-m", "5e-4", "--centre", f"{cx},{cy}", "--intercept",
                 "--out", str(tmp_path / "o"), "--quiet"]) == 0
    res = json.loads((tmp_path / "o" / "calibration.json").read_text())
    assert res["ci_low_per_pa"] <= 5e-3 <= res["ci_high_per_pa"]
    assert (tmp_path / "o" / "fig7_calibration.png").is_file()


def test_bad_input_is_a_one_line_value_error(files, tmp_path):
    root, _ = files
    cases = {}
    cases["missing folder"] = (_analyze_args(tmp_path / "nope", tmp_path / "o"), "nope")
    bad = tmp_path / "bad"
    bad.mkdir()
    iio.imwrite(bad / "f0.png", np.zeros((40, 40), np.uint8))
    (bad / "f1.png").write_bytes(b"garbage")
    cases["unreadable"] = (_analyze_args(bad, tmp_path / "o"), "unreadable")
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    iio.imwrite(mixed / "f0.png", np.zeros((40, 40), np.uint8))
    iio.imwrite(mixed / "f1.png", np.zeros((41, 40), np.uint8))
    cases["mixed"] = (_analyze_args(mixed, tmp_path / "o"), "same size")
    blank = tmp_path / "blank"
    blank.mkdir()
    for i in range(2):
        iio.imwrite(blank / f"f{i}.png", np.zeros((60, 60), np.uint8))
    cases["blank"] = (_analyze_args(blank, tmp_path / "o"), "no particles found")
    cases["centre"] = (_analyze_args(root / "bright", tmp_path / "o", "--centre", "1;2"),
                       "--centre")
    cases["sign"] = (_analyze_args(root / "bright", tmp_path / "o", "--sign", "up"), "--sign")
    cases["table"] = (["calibrate", str(root / "dark"), "--table", str(tmp_path / "t.csv"),
                       "--pixel-size-m", "1e-4", "--out", str(tmp_path / "o")], "--table")
    cases["parquet"] = (_analyze_args(root / "bright", tmp_path / "o", "--format", "parquet"),
                        "parquet")
    for name, (argv, match) in cases.items():
        if name == "parquet":
            pytest.importorskip("pandas")
            try:
                import pyarrow  # noqa: F401

                continue
            except ImportError:
                pass
        with pytest.raises(ValueError, match=match) as info:
            _run(argv)
        assert "\n" not in str(info.value), name
