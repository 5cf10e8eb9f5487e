"""Plane model, pattern statistics under refinement at fixed physical lengths (issue 18, test 6).

The cases are examples/plane_model.py's (one definition, imported here): a small cell
(r0 = 2 mm, R = 20 mm) with the heterogeneity correlation length, the dispersivity and the
damage length all fixed at 3 mm, k0_heterogeneity = 0.5, on 8 x 16, 16 x 32 and 32 x 64
cells (dr and dtheta halved together). The fingering case (fracture off) is measured at
breakthrough, the fracturing case (sigma_c = 20 kPa) at t = 0.3 s.

Convergence criterion (no exact value exists): for each continuous statistic the change
between successive grids falls, |x2 - x3| < |x1 - x2|, at an observed order
p = log2(|x1 - x2| / |x2 - x3|) above 0.5 (the schemes are first order: upwind transport,
a fracture length counted in whole cells); integer finger counts agree on the two finest
grids. The fingering case converges. The fracturing case does not on these grids, under either
damage split, once its split error is time-converged (strict xfails with the numbers): a
finding reported in docs/plane_model.md. Its invaded area at t = 0.3 s is reported there, not
asserted. Slow: ~10 min of CPU.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pytest

from photoporo.model import simulate
from photoporo.plane.statistics import statistics_at, statistics_at_breakthrough

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "plane_model.py"


def _example():
    spec = importlib.util.spec_from_file_location("plane_model_example", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


#: the split's error tolerance of the fracturing runs: time-converged. The fracture length of
#: the coarsest grid (8 x 16, volumetric-deviatoric split) is 4.5 mm at coupling_tol = 0.005,
#: 0.0025 and 0.001; at the default 0.01 it is 2.25 mm, a time-step error that made the
#: lengths look convergent (2.25, 4.5, 5.6 mm).
FRACTURE_COUPLING_TOL = 0.0025


def _rows(case: str, split: str | None = None, grids=None, **numerics):
    ex = _example()
    prm = ex.convergence_params(case)
    if split is not None:
        prm = prm.replace(damage_split=split)
    rows = []
    for N, M in grids or ex.CONV_GRIDS:
        ds = simulate(prm, ex.convergence_numerics(N, M, ex.CONV_CASES[case], **numerics))
        rows.append(statistics_at_breakthrough(ds) if case == "fingering"
                    else statistics_at(ds, ex.T_FRACTURE))
    return rows


def _converging(rows, key):
    x = [row[key] for row in rows]
    d1, d2 = abs(x[0] - x[1]), abs(x[1] - x[2])
    msg = f"{key}: {x}"
    assert 0.0 < d2 < d1, msg
    assert math.log2(d1 / d2) > 0.5, msg


@pytest.mark.slow
@pytest.mark.timeout(3600)  # minutes of CPU, above the suite's 300 s default
@pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")
def test_fingering_statistics_converge_at_fixed_lengths():
    """Breakthrough time and invaded area at breakthrough converge; the finger count agrees
    on the two finest grids."""
    rows = _rows("fingering")
    _converging(rows, "breakthrough_time_s")
    _converging(rows, "invaded_area_m2")
    assert rows[1]["finger_count"] == rows[2]["finger_count"], rows


@pytest.mark.slow
@pytest.mark.timeout(3600)  # minutes of CPU, above the suite's 300 s default
@pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")
@pytest.mark.parametrize("split", [
    pytest.param("volumetric-deviatoric", marks=pytest.mark.xfail(strict=True, reason=(
        "a finding (docs/plane_model.md, verification 6): time-converged (coupling_tol = "
        "0.0025), the fracture length at 0.3 s is 4.5, 4.5, 5.625 mm on 8 x 16, 16 x 32, "
        "32 x 64 cells: not converged on these grids"))),
    pytest.param("spectral", marks=pytest.mark.xfail(strict=True, reason=(
        "a finding (docs/plane_model.md, 'The damage split'): with the spectral split the "
        "crack opens and the fracture length at 0.3 s grows under refinement, 4.5, 5.6, 7.3 mm "
        "on 8 x 16, 16 x 32, 32 x 64 cells (coupling_tol = 0.01): not converged on these "
        "grids"))),
])
def test_fracturing_statistics_converge_at_fixed_lengths(split):
    """The fracture length at t = 0.3 s converges (a broken band on every grid); the finger
    count agrees on the two finest grids. Measured for both damage splits with a time-
    converged split error (:data:`FRACTURE_COUPLING_TOL`): neither converges on these grids
    (strict xfails, so that a change is noticed). At the default tolerance the
    volumetric-deviatoric split's lengths looked convergent only through the coarsest grid's
    time-step error."""
    rows = _rows("fracturing", split, coupling_tol=FRACTURE_COUPLING_TOL)
    assert all(row["fracture_length_m"] > 0.0 for row in rows), rows
    _converging(rows, "fracture_length_m")
    assert rows[1]["finger_count"] == rows[2]["finger_count"], rows


@pytest.mark.slow
@pytest.mark.timeout(7200)  # about an hour of CPU, most of it the 64 x 128 grid
@pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")
def test_fracture_length_converges_on_grids_resolving_ell():
    """The fracturing case with the default (spectral) split on grids that resolve the damage
    length (ell / dr = 2.7, 5.3, 10.7: examples/plane_model.py RESOLVED_GRIDS), the split's
    error time-converged: the fracture length at 0.3 s converges at the same criterion, and
    the finger counts agree on the two finest grids. Measured (docs/plane_model.md): 5.625,
    7.3125, 7.03125 mm. The grids were chosen after the coarser three-grid test failed."""
    ex = _example()
    rows = _rows("fracturing", grids=ex.RESOLVED_GRIDS, coupling_tol=ex.RESOLVED_COUPLING_TOL)
    assert all(row["fracture_length_m"] > 0.0 for row in rows), rows
    _converging(rows, "fracture_length_m")
    assert rows[1]["finger_count"] == rows[2]["finger_count"], rows
