"""Stress-optic law, F calibration with its confidence interval, and the sign of delta sigma'."""

import numpy as np
import pandas as pd
import pytest

from photoporo.constitutive import delta_sigma_eff
from photoporo.exact import pressurised_cylinder
from photoporo.experiment import (
    calibrate_F,
    calibrate_from_frames,
    chain_anisotropy,
    chain_sign,
    delta_sigma_from_intensity,
    fit_F,
    particle_chain_anisotropy,
    particle_intensity,
    radial_bin_edges,
    synthetic,
    theoretical_delta_sigma,
)

K, NU, R = 200e3, 0.4, 0.053
F_TRUE = 5e-3  # [counts/Pa]


def test_theory_is_the_cylinder_with_the_paper_sign():
    r = np.linspace(4e-3, R, 50)
    th = theoretical_delta_sigma(r, P_inj_pa=5e3, r_inner_m=4e-3, R_m=R, K_pa=K, nu=NU)
    sol = pressurised_cylinder(r, P=5e3, r0=4e-3, R=R, K=K, nu=NU)
    np.testing.assert_allclose(th, delta_sigma_eff(sol.sigma_rr_eff, sol.sigma_tt_eff))
    assert np.all(th < 0)  # the radial compression dominates: radial chains, negative
    assert np.isnan(theoretical_delta_sigma(3e-3, P_inj_pa=5e3, r_inner_m=4e-3, R_m=R,
                                            K_pa=K, nu=NU))


def test_noise_free_profiles_give_F_exactly():
    """Profiles built from the bin-averaged theory itself: F back to round-off."""
    edges = radial_bin_edges(r_max_m=R, bin_width_m=2e-3)
    rows = []
    for f, (P, r0) in enumerate([(2e3, 4e-3), (5e3, 4.5e-3)]):
        lo, hi = edges[:-1], edges[1:]
        from photoporo.experiment import annulus_mean

        th = annulus_mean(lambda r, P=P, r0=r0: np.abs(theoretical_delta_sigma(
            r, P_inj_pa=P, r_inner_m=r0, R_m=R, K_pa=K, nu=NU)), np.maximum(lo, r0), hi)
        rows.append(pd.DataFrame({"frame": f, "r_lo_m": lo, "r_hi_m": hi,
                                  "intensity_mean": F_TRUE * th, "intensity_count": 100}))
    table = pd.DataFrame({"frame": [0, 1], "P_inj_pa": [2e3, 5e3], "r_inner_m": [4e-3, 4.5e-3]})
    cal = calibrate_F(pd.concat(rows), table, R_m=R, K_pa=K, nu=NU)
    assert cal.F_per_pa == pytest.approx(F_TRUE, rel=1e-10)
    assert cal.profiles.loc[cal.profiles["used"], "delta_sigma_measured_pa"].lt(0).all()


def test_F_within_its_confidence_interval_from_noisy_frames():
    """Synthetic calibration frames (3 pressures, noise 3 counts per pixel): the 95 % interval
    must hold the true F in about 95 % of 40 independent realisations (>= 33 of 40 has a
    false-alarm probability below 1 % for a correct interval) and in the seeded one shown."""
    hits = 0
    for seed in range(40):
        cal = synthetic.synthetic_calibration(
            pressures_pa=[2e3, 4e3, 6e3], inner_radii_m=[4e-3, 4.5e-3, 5e-3], F_per_pa=F_TRUE,
            pixel_size_m=5e-4, noise_std=3.0, rng=np.random.default_rng(seed))
        res = calibrate_from_frames(cal.darkfield, cal.table, centre_px=cal.centre_px,
                                    pixel_size_m=cal.pixel_size_m, R_m=R, K_pa=K, nu=NU,
                                    intercept=True)
        hits += res.ci_low_per_pa <= F_TRUE <= res.ci_high_per_pa
        if seed == 0:
            assert res.ci_low_per_pa <= F_TRUE <= res.ci_high_per_pa
            assert res.intercept == pytest.approx(10.0, abs=0.5)  # the camera's black level
            assert res.F_std_per_pa < 0.01 * F_TRUE
    assert hits >= 33


def test_fit_F_interval_and_errors(rng):
    th = np.linspace(100.0, 1000.0, 30)
    I_ = 0.01 * th + rng.normal(0, 0.5, th.size)
    fit = fit_F(I_, -th)  # the sign of delta sigma' does not matter
    assert fit["ci_low"] <= 0.01 <= fit["ci_high"]
    with pytest.raises(ValueError, match="usable points"):
        fit_F([1.0], [1.0])


def test_particle_intensity_and_F_from_particles(rng):
    """Per-disk means of a synthetic darkfield equal the drawn I = F |delta sigma'| to the
    pixel noise / sqrt(pixels), and F fitted on particles holds the truth in its CI."""
    field = synthetic.CylinderField(P_pa=10e3, r0_m=4e-3, R_m=0.02, K_pa=K, nu=NU)
    exp = synthetic.synthetic_experiment(field, amplitudes=[1.0], pixel_size_m=1e-4,
                                         cell_radius_m=0.02, F_per_pa=F_TRUE, rng=rng)
    t = exp.truth
    got = particle_intensity(exp.darkfield, t, particle_diameter_m=2e-3, pixel_size_m=1e-4)
    err = got["intensity"].to_numpy() - t["intensity"].to_numpy()
    assert np.abs(err).max() < 1.0  # noise 1 count, ~110 pixels, uint8 rounding
    # the drawn stress each disk carries (|delta sigma'| times its chain-texture factor)
    fit = fit_F(got["intensity"], t["intensity"] / F_TRUE)
    assert fit["ci_low"] <= F_TRUE <= fit["ci_high"]


@pytest.mark.parametrize("orientation, expected", [("circumferential", 1.0), ("radial", -1.0)])
def test_sign_from_stripe_textures(orientation, expected, rng):
    shape, c = (241, 241), (120.0, 120.0)
    tex = 100 * synthetic.stripe_texture(shape, c, orientation=orientation, wavelength_px=10)
    a = chain_anisotropy(tex + rng.normal(0, 5, shape), centre_px=c, gradient_sigma_px=2,
                         integration_sigma_px=10, mask=np.ones(shape, bool))
    rows, cols = np.indices(shape)
    ring = (np.hypot(rows - c[1], cols - c[0]) > 25) & (np.hypot(rows - c[1], cols - c[0]) < 95)
    assert np.mean(chain_sign(a[ring]) == expected) > 0.99


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_sign_from_particle_force_chains(sign, rng):
    """Disks lit by rings (circumferential chains) or spokes (radial chains) of contrast 0.5
    under a 1/r^2 envelope: the particle's sign is right for >= 95 % of the particles away
    from the port and the wall (measured 100 %)."""
    px, d, Rc = 1e-4, 2e-3, 0.025
    pack = synthetic.disk_packing(cell_radius_m=Rc, rng=rng)
    shape, c = synthetic.image_geometry(Rc, px)
    X, Y = pack["X_m"].to_numpy(), pack["Y_m"].to_numpy()
    xp, yp = synthetic.metres_to_pixels(X, Y, centre_px=c, pixel_size_m=px)
    r = np.hypot(X, Y)
    inten = 100 * (4e-3 / r) ** 2 * synthetic.chain_texture(
        X, Y, np.full(r.shape, sign), wavelength_m=3 * d, cell_radius_m=Rc)
    img = synthetic.render_darkfield(xp, yp, inten, shape=shape, particle_diameter_px=d / px,
                                     rng=rng)[..., 2].astype(float)
    a = particle_chain_anisotropy(img, pd.DataFrame({"x_px": xp, "y_px": yp}), centre_px=c,
                                  particle_diameter_px=d / px)
    inner = (r > 8e-3) & (r < Rc - 4e-3)
    assert np.mean(chain_sign(a[inner]) == sign) >= 0.95


def test_delta_sigma_from_intensity():
    np.testing.assert_allclose(delta_sigma_from_intensity([29.0, 58.0], F_per_pa=0.29e-3,
                                                          sign=[1, -1]), [1e5, -2e5])
    with pytest.raises(ValueError, match="F_per_pa = 0"):
        delta_sigma_from_intensity(1.0, F_per_pa=0)
    with pytest.raises(ValueError, match="sign is not valid"):
        delta_sigma_from_intensity(1.0, F_per_pa=1.0, sign=2.0)


def test_calibration_table_errors():
    prof = pd.DataFrame({"frame": [0], "r_lo_m": [0.01], "r_hi_m": [0.011],
                         "intensity_mean": [1.0], "intensity_count": [3]})
    with pytest.raises(ValueError, match="lacks column"):
        calibrate_F(prof, pd.DataFrame({"frame": [0]}), R_m=R, K_pa=K, nu=NU)
    with pytest.raises(ValueError, match="share no frame"):
        calibrate_F(prof, pd.DataFrame({"frame": [5], "P_inj_pa": [1.0], "r_inner_m": [4e-3]}),
                    R_m=R, K_pa=K, nu=NU)
