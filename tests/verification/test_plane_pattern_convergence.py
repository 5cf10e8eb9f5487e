"""Plane model, pattern statistics under refinement at fixed physical lengths (issue 18, test 6).

The cases are examples/plane_model.py's (one definition, imported here): a small cell
(r0 = 2 mm, R = 20 mm) with the heterogeneity correlation length, the dispersivity and the
damage length all fixed at 3 mm, k0_heterogeneity = 0.5, on 8 x 16, 16 x 32 and 32 x 64
cells (dr and dtheta halved together). The fingering case (fracture off) is measured at
breakthrough, the fracturing case (sigma_c = 20 kPa) at t = 0.3 s.

Convergence criterion (no exact value exists): the change between successive grids falls,
|x2 - x3| < |x1 - x2|, for the continuous statistics (breakthrough time, invaded area,
fracture length), the relative change between the two finest grids is below a stated bound,
and integer finger counts agree on the two finest grids. The observed orders are reported in
docs/plane_model.md. Slow: ~10 min of CPU (the 32 x 64 runs take ~1000 steps).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from photoporo.model import simulate
from photoporo.parameters import Numerics
from photoporo.plane.statistics import statistics_at, statistics_at_breakthrough

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "plane_model.py"


def _example():
    spec = importlib.util.spec_from_file_location("plane_model_example", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _rows(case: str):
    ex = _example()
    prm = ex.convergence_params(case)
    rows = []
    for N, M in ex.CONV_GRIDS:
        ds = simulate(prm, Numerics(cells=N, cells_theta=M, geometry="plane",
                                    coupling="sequential", t_end=ex.CONV_CASES[case],
                                    output_interval=0.01))
        rows.append(statistics_at_breakthrough(ds) if case == "fingering"
                    else statistics_at(ds, ex.T_FRACTURE))
    return rows


def _converging(rows, key, rel_bound):
    x = [row[key] for row in rows]
    d1, d2 = abs(x[0] - x[1]), abs(x[1] - x[2])
    msg = f"{key}: {x}"
    assert d2 < d1 or d2 == d1 == 0.0, msg
    assert d2 <= rel_bound * abs(x[2]), msg


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")
def test_fingering_statistics_converge_at_fixed_lengths():
    """Breakthrough time and invaded area at breakthrough: changes fall, the last below 3 %;
    the finger count agrees on the two finest grids."""
    rows = _rows("fingering")
    _converging(rows, "breakthrough_time_s", 0.03)
    _converging(rows, "invaded_area_m2", 0.03)
    assert rows[1]["finger_count"] == rows[2]["finger_count"], rows


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")
def test_fracturing_statistics_converge_at_fixed_lengths():
    """Fracture length and invaded area at t = 0.3 s: changes fall, the last below 15 % (the
    fracture length is counted in whole cells, a first-order quantisation of dr)."""
    rows = _rows("fracturing")
    assert all(row["fracture_length_m"] > 0.0 for row in rows), rows
    _converging(rows, "fracture_length_m", 0.15)
    _converging(rows, "invaded_area_m2", 0.15)
    assert rows[1]["finger_count"] == rows[2]["finger_count"], rows
