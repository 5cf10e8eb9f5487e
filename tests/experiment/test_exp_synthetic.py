"""The ground-truth generator: a packing like the paper's, fields with exact strains."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from photoporo.experiment import synthetic


def test_paper_packing(rng):
    """About 2,300 disks of d = 2 mm in the 10.6 cm cell at packing fraction 0.83, none
    overlapping, none in the port or past the wall."""
    d, R, r0 = 2e-3, 0.053, 4e-3
    p = synthetic.disk_packing(cell_radius_m=R, particle_diameter_m=d, port_radius_m=r0,
                               rng=rng)
    assert 2100 <= len(p) <= 2450
    pts = p[["X_m", "Y_m"]].to_numpy()
    dist, _ = cKDTree(pts).query(pts, k=2)
    assert dist[:, 1].min() >= d * (1 - 1e-12)
    r = np.hypot(*pts.T)
    assert r.min() >= r0 + d / 2 and r.max() <= R - d / 2
    inner = (r > 0.015) & (r < 0.04)
    phi = inner.sum() * np.pi * d**2 / 4 / (np.pi * (0.04**2 - 0.015**2))
    assert phi == pytest.approx(0.83, abs=0.03)


def test_cylinder_field_strain_is_its_displacement_gradient():
    f = synthetic.CylinderField(P_pa=5e3, r0_m=4e-3, R_m=0.053, K_pa=200e3, nu=0.4)
    X, Y, h = np.array([0.01, -0.02, 0.013]), np.array([0.005, 0.011, -0.03]), 1e-7
    exx, exy, eyy = f.strain(X, Y)
    uxp, uyp = f.displacement(X + h, Y)
    uxm, uym = f.displacement(X - h, Y)
    vxp, vyp = f.displacement(X, Y + h)
    vxm, vym = f.displacement(X, Y - h)
    np.testing.assert_allclose(exx, (uxp - uxm) / (2 * h), rtol=1e-6)
    np.testing.assert_allclose(eyy, (vyp - vym) / (2 * h), rtol=1e-6)
    np.testing.assert_allclose(exy, 0.5 * ((vxp - vxm) + (uyp - uym)) / (2 * h), rtol=1e-6)
    ux, _ = f.displacement(np.array([0.053]), np.array([0.0]))
    assert ux[0] == pytest.approx(0.0, abs=1e-15)  # fixed outer wall


def test_truth_table_and_frames(rng):
    exp = synthetic.synthetic_experiment(synthetic.uniform_dilation(1e-3), amplitudes=[0, 1],
                                         pixel_size_m=2e-4, cell_radius_m=0.01, F_per_pa=1e-2,
                                         rng=rng)
    assert exp.brightfield.dtype == np.uint8 and exp.brightfield.shape[-1] == 3
    last = exp.truth[exp.truth["frame"] == 1]
    np.testing.assert_allclose(last["eps_kk"], 2e-3)
    np.testing.assert_allclose(last["u_r_m"], 1e-3 * np.hypot(last["X_m"], last["Y_m"]))
    assert exp.darkfield is not None and np.isnan(exp.truth["delta_sigma_eff_pa"]).all()
