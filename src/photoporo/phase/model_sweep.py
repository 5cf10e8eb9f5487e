"""The model sweep of Fig. 9b: its cases, and the hoop-stress fit and collapse analysis."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from photoporo.parameters import ML_PER_MIN
from photoporo.phase.fits import CollapseTest, PowerLawFit, collapse_test, fit_power_law
from photoporo.phase.laws import (
    EXPERIMENT_ETA_O,
    EXPERIMENT_Q_RANGE_ML_MIN,
    PAPER_POWER_A,
    PAPER_POWER_B,
)


def model_cases(*, q_points: int = 8, eta_o_Pa_s: tuple[float, ...] = EXPERIMENT_ETA_O,
                Q_range_mL_min: tuple[float, float] = EXPERIMENT_Q_RANGE_ML_MIN,
                t_end_factor: float = 2.5, outputs: int = 100) -> list[dict[str, float]]:
    """Cases of the Fig. 9b sweep: each oil viscosity x ``q_points`` log-spaced rates.

    The run length scales with the time to pressurise the injection system, which goes as 1/Q:
    t_end = ``t_end_factor`` x (100 mL/min / Q) [s] (2.5 s at Table 1's 100 mL/min, where the
    hoop stress at the port peaks at about 0.7 s), with ``outputs`` output intervals.

    Returns:
        A list of changes {eta_o [Pa s], Q [m^3/s], t_end [s], output_interval [s]} for
        :func:`photoporo.sweeps.sweep`.
    """
    if isinstance(q_points, bool) or not isinstance(q_points, int) or not 2 <= q_points <= 1000:
        msg = f"q_points = {q_points!r} is out of range; valid range is integers in [2, 1000]."
        raise ValueError(msg)
    if not (math.isfinite(t_end_factor) and t_end_factor > 0):
        msg = f"t_end_factor = {t_end_factor!r} is out of range; valid range is (0, inf)."
        raise ValueError(msg)
    lo, hi = Q_range_mL_min
    if not 0 < lo < hi:
        msg = (f"Q_range_mL_min = {Q_range_mL_min!r} is out of range; valid range is "
               "0 < low < high mL/min.")
        raise ValueError(msg)
    cases = []
    for eta in eta_o_Pa_s:
        for q_ml in np.geomspace(lo, hi, q_points):
            t_end = t_end_factor * 100.0 / float(q_ml)
            cases.append({"eta_o": float(eta), "Q": float(q_ml) * ML_PER_MIN, "t_end": t_end,
                          "output_interval": t_end / outputs})
    return cases


@dataclass(frozen=True)
class HoopStressAnalysis:
    """The Fig. 9b analysis of a sweep table.

    Attributes:
        fit: sigma~'_t,max = A q~^B over the usable cases.
        collapse: the test of whether Q and eta_o variation collapse on q~.
        fits_by_eta: fits over Q at each eta_o (eta_o [Pa s] -> fit), where >= 3 points.
        used: the cases fitted (status ok, the maximum reached before the end of the run).
        excluded: the other cases, with a column ``reason``.
    """

    fit: PowerLawFit
    collapse: CollapseTest | None
    fits_by_eta: dict[float, PowerLawFit]
    used: pd.DataFrame
    excluded: pd.DataFrame

    def to_dict(self) -> dict[str, Any]:
        return {
            "fit": self.fit.to_dict(),
            "paper": {"A": PAPER_POWER_A, "B": PAPER_POWER_B},
            "collapse": None if self.collapse is None else self.collapse.to_dict(),
            "fits_by_eta_o_Pa_s": {f"{k:g}": v.to_dict() for k, v in self.fits_by_eta.items()},
            "cases_used": int(len(self.used)),
            "cases_excluded": int(len(self.excluded)),
        }


def analyse_hoop_stress(table: pd.DataFrame, *, confidence: float = 0.95,
                        collapse_tolerance: float = 0.02) -> HoopStressAnalysis:
    """Fit sigma~'_t,max(q~) over a sweep table and test the collapse on q~ (Fig. 9b).

    A case is used when it ran (``status`` ok), has a finite positive hoop stress, and its
    maximum was reached strictly before ``t_end`` (else the run was too short to see it);
    ``max_hoop_effective_stress_time_s`` is used for that check when the table has it.

    Args:
        table: a table returned by :func:`photoporo.sweeps.sweep`.
        confidence: level of the intervals.
        collapse_tolerance: |b_Q - b_eta| below which the collapse counts as practical.
    """
    df = table.copy()
    reason = pd.Series("", index=df.index, dtype=object)
    reason[df["status"] != "ok"] = "run failed"
    sig = pd.to_numeric(df["sigma_tilde_t_max"], errors="coerce")
    reason[(reason == "") & ~(np.isfinite(sig) & (sig > 0))] = "no positive hoop stress"
    if "max_hoop_effective_stress_time_s" in df.columns:
        t_max = pd.to_numeric(df["max_hoop_effective_stress_time_s"], errors="coerce")
        at_end = t_max >= df["t_end"] * (1 - 1e-9)
        reason[(reason == "") & at_end] = "maximum at the end of the run (t_end too short)"
    used = df[reason == ""].copy()
    excluded = df[reason != ""].copy()
    excluded["reason"] = reason[reason != ""]
    fit = fit_power_law(used["q_tilde"], used["sigma_tilde_t_max"], confidence=confidence)
    fits_by_eta = {}
    for eta, g in used.groupby("eta_o"):
        if g["Q"].nunique() >= 3:
            fits_by_eta[float(eta)] = fit_power_law(g["q_tilde"], g["sigma_tilde_t_max"],
                                                    confidence=confidence)
    collapse = None
    if used["eta_o"].nunique() >= 2 and used["Q"].nunique() >= 2 and len(used) >= 4:
        collapse = collapse_test(used["eta_o"], used["Q"], used["sigma_tilde_t_max"],
                                 confidence=confidence, tolerance=collapse_tolerance)
    return HoopStressAnalysis(fit=fit, collapse=collapse, fits_by_eta=fits_by_eta, used=used,
                              excluded=excluded)
