"""Figs. 9c and 10 for a talk: legends in C [%] like the axis; Fig. 10's y-axis from the data."""

from __future__ import annotations

import numpy as np
import pandas as pd

from photoporo import phase
from photoporo.phase import plots


def test_fig9c_legend_coefficients_are_per_percent():
    C = np.array([0.005, 0.02, 0.046])
    fit = phase.fit_linear(C, 28.23 * C + 0.37 + np.array([1e-3, -1e-3, 5e-4]))
    fig = plots.plot_tensile_strength(C, 28.23 * C + 0.37, fit)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    paper = next(s for s in labels if s.startswith("paper"))
    assert paper == "paper 0.2823 C[%] + 0.37"  # 28.23 per unit fraction = 0.2823 per percent
    fitted = next(s for s in labels if s.startswith("fit"))
    assert "C[%]" in fitted and f"{fit.alpha / 100:.4g}" in fitted


def test_fig10_y_axis_follows_the_data_not_a_steep_crossover():
    table = pd.DataFrame({"C": [0.0, 0.01, 0.03], "q_tilde": [0.1, 1.0, 10.0],
                          "regime": ["fracturing", "fingering", "fingering"]})
    q = np.geomspace(0.1, 10, 8)
    fit_pow = phase.fit_power_law(q, 0.73 * q ** 0.07 * (1 + 1e-3 * np.sin(q)))  # 1/B = 14
    C = np.array([0.0, 0.02, 0.046])
    fit_lin = phase.fit_linear(C, 28.23 * C + 0.37 + np.array([1e-3, -1e-3, 1e-3]))
    assert phase.crossover(0.046, fit_lin, fit_pow) > 1e5  # the line itself goes far up
    fig = plots.plot_phase_diagram(table, fit_lin=fit_lin, fit_pow=fit_pow)
    lo, hi = fig.axes[0].get_ylim()
    assert np.isclose(lo, 0.1 / 10**0.5) and np.isclose(hi, 10 * 10**0.5)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(s.startswith("paper (0.3867 C[%] + 0.51)^6.0") for s in labels)
