"""The phase diagram from plane-model simulations: cases over (q~, sigma~'_c), the crossover.

Each case is one plane run (``geometry="plane"``, ``fracture="phase-field"``) at the paper's
300 kcSt oil, its rate Q setting q~ = eta_o Q / (2 pi k0 M R) and its strength
sigma_c = sigma~'_c K; the run is classified by its ``pattern`` (photoporo.plane.metrics:
a broken band from the port longer than 5 grain diameters is fracturing). The simulated
crossover is fitted as sigma~'_c* = A q~^B through the boundary points (for each strength,
the geometric mean of the largest fingering and the smallest fracturing q~), to be drawn on
Fig. 10's axes beside the paper's crossover q~ = (38.67 C + 0.51)^6.0 and the radial model's
own sigma~'_t,max(q~) = A q~^B (its Fig. 9b sweep at the same oil, :func:`radial_cases`).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from photoporo.parameters import ML_PER_MIN, Parameters
from photoporo.phase.fits import PowerLawFit, fit_power_law
from photoporo.phase.laws import (
    EXPERIMENT_ETA_O,
    EXPERIMENT_Q_RANGE_ML_MIN,
    PAPER_LINEAR_ALPHA,
    PAPER_LINEAR_BETA,
)
from photoporo.phase.model_sweep import model_cases

#: the range of sigma~'_c = 28.23 C + 0.37 over the experiments' C in [0, 4.6 %]
SIGMA_TILDE_RANGE = (PAPER_LINEAR_BETA, PAPER_LINEAR_ALPHA * 0.046 + PAPER_LINEAR_BETA)


def plane_cases(base: Parameters, *, q_points: int = 5, sigma_points: int = 4,
                t_end_factor: float = 1.0, outputs: int = 10,
                sigma_range: tuple[float, float] = SIGMA_TILDE_RANGE) -> list[dict[str, float]]:
    """Cases of the simulated phase diagram: ``q_points`` log-spaced rates over 5-220 mL/min at
    300 kcSt, times ``sigma_points`` strengths sigma~'_c = sigma_c / K [-] evenly over
    ``sigma_range`` (default :data:`SIGMA_TILDE_RANGE`, the experiments').

    t_end = ``t_end_factor`` x (100 mL/min / Q) [s]. Returns a list of changes
    {eta_o [Pa s], Q [m^3/s], sigma_c [Pa], t_end [s], output_interval [s]}.
    """
    for name, v in (("q_points", q_points), ("sigma_points", sigma_points)):
        if isinstance(v, bool) or not isinstance(v, int) or not 2 <= v <= 100:
            msg = f"{name} = {v!r} is out of range; valid range is integers in [2, 100]."
            raise ValueError(msg)
    if not (math.isfinite(t_end_factor) and t_end_factor > 0):
        msg = f"t_end_factor = {t_end_factor!r} is out of range; valid range is (0, inf)."
        raise ValueError(msg)
    s_lo, s_hi = (float(v) for v in sigma_range)
    if not (math.isfinite(s_lo) and math.isfinite(s_hi) and 0 < s_lo < s_hi):
        msg = (f"sigma_range = {tuple(sigma_range)!r} is out of range; valid range is "
               "0 < low < high (sigma_c / K).")
        raise ValueError(msg)
    cases = []
    lo, hi = EXPERIMENT_Q_RANGE_ML_MIN
    for s in np.linspace(s_lo, s_hi, sigma_points):
        for q_ml in np.geomspace(lo, hi, q_points):
            t_end = t_end_factor * 100.0 / float(q_ml)
            cases.append({"eta_o": EXPERIMENT_ETA_O[-1], "Q": float(q_ml) * ML_PER_MIN,
                          "sigma_c": float(s) * base.K, "t_end": t_end,
                          "output_interval": t_end / outputs})
    return cases


#: rates of the radial model's sweep drawn beside the plane runs (at least this many)
RADIAL_Q_POINTS = 8


def radial_cases(q_points: int = RADIAL_Q_POINTS) -> list[dict[str, float]]:
    """The radial model's Fig. 9b cases at the plane runs' oil (300 kcSt) over the same rates.

    Its maximum hoop effective stress at the port, sigma~'_t,max(q~) = A q~^B, is the radial
    model's own crossover: it predicts fracturing where sigma~'_c < sigma~'_t,max(q~). At least
    :data:`RADIAL_Q_POINTS` rates (a radial run costs a fraction of a second), with the run
    length of :func:`photoporo.phase.model_sweep.model_cases` (long enough to see the peak).
    """
    return model_cases(q_points=max(int(q_points), RADIAL_Q_POINTS),
                       eta_o_Pa_s=(EXPERIMENT_ETA_O[-1],))


def crossover_points(table: pd.DataFrame) -> pd.DataFrame:
    """Boundary points (q~*, sigma~'_c) of a classified sweep table (columns q_tilde,
    sigma_tilde_c, pattern; rows with status != ok ignored)."""
    df = table[table["status"] == "ok"]
    rows = []
    for s, g in df.groupby("sigma_tilde_c"):
        fing = g.loc[g["pattern"] == "fingering", "q_tilde"]
        frac = g.loc[g["pattern"] == "fracturing", "q_tilde"]
        if len(fing) and len(frac) and frac.min() > fing.max():
            rows.append({"sigma_tilde_c": float(s),
                         "q_tilde_star": float(math.sqrt(fing.max() * frac.min()))})
    return pd.DataFrame(rows, columns=["sigma_tilde_c", "q_tilde_star"])


def fit_crossover(points: pd.DataFrame) -> PowerLawFit | None:
    """sigma~'_c* = A q~*^B through the boundary points (None with fewer than 3)."""
    if len(points) < 3:
        return None
    return fit_power_law(points["q_tilde_star"], points["sigma_tilde_c"])
