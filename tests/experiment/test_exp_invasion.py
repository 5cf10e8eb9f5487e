"""The invasion front from brightfield colour: light-blue water in the pores, black oil."""

import numpy as np
import pytest

from photoporo.experiment import invasion_front, synthetic


def test_circular_front_is_recovered(rng):
    """Water drawn in the pores within R_f: the mean front radius and sqrt(A/pi) within half a
    particle diameter of R_f (the smoothing at d/2 and the pore-scale raggedness)."""
    radii = [0.0, 8e-3, 14e-3]
    exp = synthetic.synthetic_experiment(synthetic.uniform_dilation(0.0), amplitudes=[0] * 3,
                                         invasion_radii_m=radii, pixel_size_m=2e-4,
                                         cell_radius_m=0.02, rng=rng)
    front = invasion_front(exp.brightfield, centre_px=exp.centre_px, pixel_size_m=2e-4,
                           frame_rate_hz=10.0, particle_diameter_m=2e-3)
    assert front.loc[0, "area_m2"] == 0.0
    for k in (1, 2):
        assert front.loc[k, "r_mean_m"] == pytest.approx(radii[k], abs=1e-3)
        assert front.loc[k, "r_equiv_m"] == pytest.approx(radii[k], abs=1e-3)
        assert radii[k] <= front.loc[k, "r_max_m"] <= radii[k] + 2e-3
    np.testing.assert_allclose(front["t_s"], [0.0, 0.1, 0.2])


def test_greyscale_frames_are_refused():
    with pytest.raises(ValueError, match="needs RGB brightfield"):
        invasion_front(np.zeros((1, 10, 10), np.uint8), centre_px=(5, 5), pixel_size_m=1e-4,
                       frame_rate_hz=1.0, particle_diameter_m=1e-3)
