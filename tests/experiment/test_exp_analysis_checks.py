"""The analysis reports what it loses, checks its answers and measures G2 (issues 8 and 12).

Known answers: the drained cylinder's eps_kk is uniform (u = A r + B/r: B/r is trace-free), so
the best-fit strain must return it everywhere (2 % on the median); G2 of a linear ramp of
slope s is s^2 exactly; G2 of a sampled cosine of amplitude A/2 and wavenumber k is
A^2 sin(k)^2 / 8 exactly (central differences); spreads use ddof = 1 (numpy's std).
"""

import json

import numpy as np
import pandas as pd
import pytest
from scipy import ndimage

from photoporo.cli import main
from photoporo.experiment import (
    analyze_experiment,
    best_fit_strain,
    calibrate_from_frames,
    find_centre,
    radial_average,
    radial_average_image,
    synthetic,
)
from photoporo.experiment.frames import write_frames
from photoporo.experiment.photoelastic.chains import smooth
from photoporo.experiment.photoelastic.intensity import squared_gradient

PX, D, RC = 1e-4, 2e-3, 0.012


def _flat_sequence(n_frames=3, R=RC, **kw):
    field = synthetic.CylinderField(P_pa=5e3, r0_m=6e-3, R_m=R, K_pa=200e3, nu=0.4)
    return synthetic.synthetic_experiment(
        field, amplitudes=np.linspace(0, 1, n_frames), pixel_size_m=PX, cell_radius_m=R,
        appearance="flat", rng=np.random.default_rng(21), **kw)


def test_lost_particle_is_counted_and_gap_flagged():
    exp = _flat_sequence()
    frames = exp.brightfield.copy()
    t1 = exp.truth[(exp.truth["frame"] == 1)].iloc[10]
    rows, cols = np.indices(frames.shape[1:])
    frames[1][np.hypot(cols - t1["x_px"], rows - t1["y_px"]) < 0.55 * D / PX] = 20
    res = analyze_experiment(frames, pixel_size_m=PX, frame_rate_hz=10, particle_diameter_m=D,
                             centre_px=exp.centre_px, memory=1)
    n = int((exp.truth["frame"] == 0).sum())
    per = {r["frame"]: r for r in res.meta["frames"]}
    assert per[0]["located"] == n and per[1]["located"] == n - 1
    assert per[1]["lost"] == 1 and per[2]["lost"] == 0
    assert res.meta["tracks_with_gaps"] == 1
    assert res.particles["track_gap"].sum() == 2  # the particle's two rows
    assert any(w.startswith("tracking") for w in res.meta["warnings"])


def test_eps_kk_of_the_cylinder_with_large_motion():
    """Uniform eps_kk of the cylinder recovered within 2 % (median over particles with a full
    neighbourhood), through a 0.45 d translation per frame."""
    step = 0.45 * D
    exp = _flat_sequence(R=0.02, translation_m=[[0, 0], [step, 0], [2 * step, 0]],
                         margin_px=50)
    res = analyze_experiment(exp.brightfield, pixel_size_m=PX, frame_rate_hz=10,
                             particle_diameter_m=D, centre_px=exp.centre_px)
    per = res.meta["frames"]
    assert all(f["linked"] >= 0.99 * per[0]["located"] for f in per)
    last = res.particles[res.particles["frame"] == 2]
    r = last["r_ref_m"].to_numpy()
    full = (r > 6e-3 + 3 * D) & (r < 0.02 - 3 * D)
    true = exp.truth[exp.truth["frame"] == 2]["eps_kk"].median()
    assert np.median(last["eps_kk"].to_numpy()[full]) == pytest.approx(true, rel=0.02)


def test_displacement_centre_checks_its_answer():
    rng = np.random.default_rng(1)
    X, Y = rng.uniform(0, 200, 300), rng.uniform(0, 200, 300)
    still = pd.DataFrame({"particle": np.r_[np.arange(300), np.arange(300)],
                          "frame": np.r_[np.zeros(300), np.ones(300)].astype(int),
                          "x_px": np.r_[X, X + rng.normal(0, 0.01, 300)],
                          "y_px": np.r_[Y, Y + rng.normal(0, 0.01, 300)]})
    with pytest.raises(ValueError, match="--centre"):
        find_centre(still, method="displacement", frame_shape=(200, 200))
    c = (350.0, 100.0)  # expansion about a point outside the 200 x 200 frame
    grow = still.copy()
    grow.loc[grow["frame"] == 1, "x_px"] = X + 0.01 * (X - c[0])
    grow.loc[grow["frame"] == 1, "y_px"] = Y + 0.01 * (Y - c[1])
    with pytest.raises(ValueError, match="outside the frame"):
        find_centre(grow, method="displacement", frame_shape=(200, 200))
    inside = still.copy()
    inside.loc[inside["frame"] == 1, "x_px"] = X + 0.01 * (X - 90)
    inside.loc[inside["frame"] == 1, "y_px"] = Y + 0.01 * (Y - 110)
    assert find_centre(inside, method="displacement", frame_shape=(200, 200)) == \
        pytest.approx((90, 110), abs=1e-6)


def test_sign_is_left_unset_without_chains_and_same_files_for_darkfield():
    """One RGB camera: particles in red, photoelastic light in blue, the same frames given
    as brightfield and darkfield. Without a chain texture the automatic sign has no
    confidence: it (and delta sigma') must be NaN, not guessed."""
    R = 0.03  # the sign needs a pack many diameters wide (docs/experiment.md)
    field = synthetic.CylinderField(P_pa=20e3, r0_m=4e-3, R_m=R, K_pa=200e3, nu=0.4)
    exp = synthetic.synthetic_experiment(field, amplitudes=[0.0, 1.0], pixel_size_m=PX,
                                         cell_radius_m=R, F_per_pa=2e-3, chain_contrast=0.0,
                                         colour=False, appearance="flat",
                                         rng=np.random.default_rng(3))
    rgb = np.stack([exp.brightfield, np.zeros_like(exp.brightfield),
                    exp.darkfield[..., 2]], axis=-1)
    res = analyze_experiment(rgb, darkfield=rgb, channel="red", darkfield_channel="blue",
                             pixel_size_m=PX, frame_rate_hz=10, particle_diameter_m=D,
                             centre_px=exp.centre_px, F_per_pa=2e-3)
    last = res.particles[res.particles["frame"] == 1]
    assert last["sign"].isna().mean() > 0.7
    assert last["delta_sigma_eff_pa"].isna().mean() > 0.7
    assert (last["sign_confidence"] < 0.1).mean() > 0.7
    truth = exp.truth[exp.truth["frame"] == 1]
    from scipy.spatial import cKDTree

    _, idx = cKDTree(truth[["x_px", "y_px"]].to_numpy()).query(last[["x_px", "y_px"]].to_numpy())
    ok = np.isfinite(last["intensity"].to_numpy())
    assert np.corrcoef(last["intensity"].to_numpy()[ok],
                       truth["intensity"].to_numpy()[idx][ok])[0, 1] > 0.95


def test_squared_gradient_of_ramps_and_cosines():
    rows, cols = np.indices((52, 52), dtype=float)  # the slice [2:-2] holds 3 periods
    for th in (0.0, 0.4, np.pi / 4, 2.0):
        ramp = 3.0 * (np.cos(th) * cols + np.sin(th) * rows)
        assert np.allclose(squared_gradient(ramp)[2:-2, 2:-2], 9.0)  # any direction
    k, A = 2 * np.pi / 16, 40.0
    cosine = 0.5 * A * (1 + np.cos(k * cols))
    g2 = squared_gradient(cosine)[2:-2, 2:-2]
    assert g2.mean() == pytest.approx(A**2 * np.sin(k) ** 2 / 8, rel=1e-3)


def test_calibrate_G2_recovers_its_coefficient():
    """Calibration frames I = A(r)/2 (1 + cos k x) with A^2 = 8 F_G |delta sigma'| / sin(k)^2,
    so that G2 = F_G |delta sigma'| up to the (A'/A)^2 / k^2 terms (< 1.2 % at the inner
    radius, ~0.1 % in most bins): F_G within 3 %. (The field is continued flat past the
    membrane and the wall: a step there would add its own squared gradient to the edge bins,
    a real effect on real frames, see docs/experiment.md.)"""
    from photoporo.exact import pressurised_cylinder

    F_G, R, px, k = 0.05, 0.02, 1e-4, 2 * np.pi / 16
    shape, centre = synthetic.image_geometry(R, px)
    rows, cols = np.indices(shape, dtype=float)
    r = np.hypot(cols - centre[0], rows - centre[1]) * px
    frames, table = [], []
    for i, (P, r0) in enumerate([(5e3, 4e-3), (10e3, 5e-3), (15e3, 6e-3)]):
        sol = pressurised_cylinder(np.clip(r, r0, R), P=P, r0=r0, R=R, K=200e3, nu=0.4)
        ds = np.abs(sol.delta_sigma_eff)  # continued flat past r0 and R: no edge steps
        A = np.sqrt(8 * F_G * ds) / np.sin(k)
        frames.append(np.stack([0.5 * A * (1 + np.cos(k * cols))] * 3, axis=-1))
        table.append({"frame": i, "P_inj_pa": P, "r_inner_m": r0})
    cal = calibrate_from_frames(np.stack(frames), pd.DataFrame(table), centre_px=centre,
                                pixel_size_m=px, R_m=R, K_pa=200e3, nu=0.4,
                                bin_width_m=1e-3, measure="G2")
    assert cal.F_per_pa == pytest.approx(F_G, rel=0.03)
    with pytest.raises(ValueError, match="measure"):
        calibrate_from_frames(np.stack(frames), pd.DataFrame(table), centre_px=centre,
                              pixel_size_m=px, R_m=R, K_pa=200e3, nu=0.4, measure="G3")


def _cubic_neighbourhood_answer(X, Y, a, r_s):
    """eps_xx of the best fit of u_x = a X^3 around each particle, from the neighbour
    moments: slope = 3 a X0^2 + a M4 / M2 with M_k = sum dX^k (for a neighbour set symmetric
    enough that the odd moments and cross terms vanish they are exact; computed here from
    the real neighbours by least squares of the exact cubic on the offsets)."""
    from scipy.spatial import cKDTree

    P = np.c_[X, Y]
    tree = cKDTree(P)
    out = np.full(len(X), np.nan)
    for i, nb in enumerate(tree.query_ball_point(P, r_s)):
        nb = [j for j in nb if j != i]
        dX = P[nb] - P[i]
        dx = dX.copy()
        dx[:, 0] += a * (X[nb] ** 3 - X[i] ** 3)
        J, *_ = np.linalg.lstsq(dX, dx, rcond=None)
        out[i] = J[0, 0] - 1.0
    return out


def test_default_sampling_radius_is_three_diameters():
    """Best-fit strain of u_x = a X^3: the default must equal the answer for r_s = 3 d
    (semi-analytic, from the neighbours), which a 2 d default would miss by far more than
    the tolerance."""
    rng = np.random.default_rng(0)
    pack = synthetic.disk_packing(cell_radius_m=0.02, particle_diameter_m=D, port_radius_m=0,
                                  rng=rng)
    X, Y = pack["X_m"].to_numpy(), pack["Y_m"].to_numpy()
    a = 200.0  # [1/m^2]
    disp = pd.DataFrame({"particle": pack["particle"], "frame": 1, "X_m": X, "Y_m": Y,
                         "x_m": X + a * X**3, "y_m": Y})
    got = best_fit_strain(disp, particle_diameter_m=D)["eps_xx"].to_numpy()
    want3 = _cubic_neighbourhood_answer(X, Y, a, 3 * D)
    want2 = _cubic_neighbourhood_answer(X, Y, a, 2 * D)
    ok = np.isfinite(got) & np.isfinite(want3)
    assert np.allclose(got[ok], want3[ok], rtol=1e-8, atol=1e-12)
    # the test can fail: r_s = 2 d gives a different answer by orders above the tolerance
    assert np.max(np.abs(want2[ok] - want3[ok])) > 1e3 * 1e-8 * np.max(np.abs(want3[ok]))


def test_radial_spread_uses_ddof_one():
    rng = np.random.default_rng(2)
    df = pd.DataFrame({"frame": 0, "r_m": rng.uniform(0, 0.01, 500),
                       "v": rng.normal(size=500)})
    edges = np.linspace(0, 0.01, 6)
    out = radial_average(df, ["v"], bin_edges_m=edges)
    b = np.searchsorted(edges, df["r_m"], side="right") - 1
    for k in range(5):
        assert out["v_std"].iloc[k] == pytest.approx(np.std(df["v"][b == k], ddof=1))
    img = rng.normal(size=(41, 41))
    prof = radial_average_image(img, centre_px=(20, 20), pixel_size_m=1.0,
                                bin_edges_m=[0, 5, 10, 15])
    rr = np.hypot(*(np.indices(img.shape) - 20))
    for k, (lo, hi) in enumerate([(0, 5), (5, 10), (10, 15)]):
        sel = (rr >= lo) & (rr < hi)
        assert prof["value_std"].iloc[k] == pytest.approx(np.std(img[sel], ddof=1))


def test_wide_smoothing_matches_the_gaussian_filter():
    """Block-averaged smoothing against scipy's exact Gaussian: interior error < 0.5 % of
    the field's maximum for sigma = 10 and 40 px (the O((f / sigma)^2) interpolation term)."""
    rng = np.random.default_rng(0)
    img = ndimage.gaussian_filter(rng.normal(size=(400, 400)), 3) + (
        np.indices((400, 400))[0] > 200)
    for s in (10.0, 40.0):
        ref = ndimage.gaussian_filter(img, s, mode="constant")
        err = np.abs(smooth(img, s) - ref)[120:-120, 120:-120].max()
        assert err < 5e-3 * np.abs(ref).max()


def _cli(args):
    return main([str(a) for a in args])


def test_cli_reports_counts_and_rejects_bad_input(tmp_path, capsys):
    exp = _flat_sequence(n_frames=2)
    write_frames(tmp_path / "bright", exp.brightfield)
    base = ["analyze", tmp_path / "bright", "--pixel-size-m", PX, "--frame-rate-hz", 10,
            "--out", tmp_path / "out"]
    assert _cli([*base, "--particle-diameter-m", D]) == 0
    out = capsys.readouterr().out
    assert "located" in out and "lost" in out
    meta = json.loads((tmp_path / "out" / "analysis.json").read_text())
    assert meta["frames"][1]["linked"] == meta["frames"][0]["located"]
    assert meta["detector"] == "template" and "plausibility" in meta
    for bad in (["--particle-diameter-m", "0.002,x"], ["--particle-diameter-m", "0.002,-1"],
                ["--particle-diameter-m", D, "--darkfield-channel", "violet"]):
        assert _cli([*base, *bad]) == 2
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and "error" in err
