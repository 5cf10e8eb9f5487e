"""The full-size synthetic case (paper's pack, 0.1 mm/px): slow, deselected by default."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from photoporo.experiment import (
    best_fit_strain,
    displacements,
    link_particles,
    locate_particles,
    synthetic,
)


@pytest.mark.slow
def test_full_size_sequence():
    """~2,200 disks, 1077 x 1077 px, 8 frames of the cylinder field: every particle tracked
    through every frame, u_r within 0.1 px rms, eps_kk within 5e-4 rms where the
    neighbourhood is complete (the position noise of ~0.03 px gives ~2e-4)."""
    d, R, px, n = 2e-3, 0.053, 1e-4, 8
    field = synthetic.CylinderField(P_pa=10e3, r0_m=4e-3, R_m=R, K_pa=200e3, nu=0.4)
    exp = synthetic.synthetic_experiment(field, amplitudes=np.linspace(0, 1, n),
                                         pixel_size_m=px, cell_radius_m=R, colour=False,
                                         rng=np.random.default_rng(11))
    feats = locate_particles(exp.brightfield, particle_diameter_m=d, pixel_size_m=px)
    tracks = link_particles(feats, search_range_px=0.4 * d / px)
    n_true = int((exp.truth["frame"] == 0).sum())
    assert tracks.groupby("particle").size().eq(n).sum() == n_true
    disp = displacements(tracks, centre_px=exp.centre_px, pixel_size_m=px,
                         frame_rate_hz=exp.frame_rate_hz)
    st = best_fit_strain(disp, particle_diameter_m=d)
    truth = exp.truth[exp.truth["frame"] == n - 1].reset_index(drop=True)
    last = disp[disp["frame"] == n - 1].merge(st, on=["particle", "frame"])
    _, idx = cKDTree(truth[["X_m", "Y_m"]].to_numpy()).query(last[["X_m", "Y_m"]].to_numpy())
    tt = truth.iloc[idx]
    err = (last["u_r_m"].to_numpy() - tt["u_r_m"].to_numpy()) / px
    assert np.sqrt(np.mean(err**2)) < 0.1
    r = np.hypot(tt["X_m"], tt["Y_m"]).to_numpy()
    full = (r > 4e-3 + 3 * d) & (r < R - 3 * d)
    e = last["eps_kk"].to_numpy()[full] - tt["eps_kk"].to_numpy()[full]
    assert np.sqrt(np.mean(e**2)) < 5e-4
