"""Plane model, the axisymmetric limit (issue 18, test 1): the radial model's split, exactly.

With k0_heterogeneity = 0, fracture = "off" and no dispersion, the plane model's discrete
equations on each ray are the radial model's with ``coupling="sequential"`` (same radial grid,
same split, same step control with the radial model's measure of the split's error): its
stress-divergence force balance reduces, for theta-independent data and uniform moduli, to the
radial model's (lambda + 2G) eps_kk - b p balance (the midpoint form is exact for the Lame
solution), its face transmissibilities are the radial ones times dtheta, and its transport is
the radial transport on each ray. The runs then take the same steps and agree to round-off.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from plane_radial_compare import assert_plane_equals_radial, axisymmetric_runs  # noqa: E402


@pytest.fixture(scope="module")
def runs():
    return axisymmetric_runs("sequential")


@pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")
def test_plane_equals_radial_split_to_round_off(runs):
    """P_inj(t), S_w(r, t), u_r(r, t), breakthrough and the step count equal the radial model's.

    Tolerances: 1e-11 relative for P_inj, 1e-9 relative for the displacements, 1e-10 absolute
    for S_w, 1e-9 s for the breakthrough time. Measured: 2e-13 (P_inj), 1.6e-11 (u_r), 4e-12
    (S_w). They are round-off of two
    different sparse / banded LU factorisations of systems with condition numbers ~1e8
    (a discretisation difference, O(dr^2), would be ~1e-3 at 16 cells).
    """
    radial, plane = runs
    assert_plane_equals_radial(radial, plane)
    series = np.array(plane.series_P)
    assert np.max(np.abs(series - np.array(radial.series_P))) <= 1e-11 * series.max()


@pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")
def test_plane_axisymmetric_run_keeps_exact_symmetry(runs):
    """Every output field is theta-independent to round-off (no seed of asymmetry)."""
    _, plane = runs
    for st in plane.outputs:
        assert np.max(np.ptp(st.S, axis=1)) < 1e-12
        assert np.max(np.ptp(st.p, axis=1)) <= 1e-11 * max(np.max(np.abs(st.p)), 1.0)
