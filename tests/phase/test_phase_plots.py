"""The phase-diagram figures draw the laws they are given."""

import sys
from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd

from photoporo import phase as pdg
from photoporo.cli import run_command
from photoporo.phase import plots as phase_plots

sys.path.insert(0, str(Path(__file__).parent))
run = run_command


def test_figures_draw_the_laws():
    matplotlib.use("Agg")
    q = np.geomspace(0.05, 20, 6)
    table = pd.DataFrame({"q_tilde": q, "sigma_tilde_t_max": 0.5 * q**0.2,
                          "eta_o": [29.13] * 3 + [291.3] * 3})
    fit = pdg.fit_power_law(table["q_tilde"], table["sigma_tilde_t_max"])
    fig = phase_plots.plot_hoop_stress(table, fit)
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    paper = [ln for ln in ax.get_lines() if ln.get_label().startswith("paper")][0]
    x, y = paper.get_data()
    np.testing.assert_allclose(y, 0.73 * x**0.17, rtol=1e-12)
    fitted = [ln for ln in ax.get_lines() if ln.get_label().startswith("fit")][0]
    x, y = fitted.get_data()
    np.testing.assert_allclose(y, 0.5 * x**0.2, rtol=1e-9)
    res = pd.DataFrame({"C": [0.0, 0.02, 0.04], "q_tilde": [1.0, 2.0, 3.0],
                        "regime": ["fracturing", "fingering", "fingering"],
                        "correct": [True, True, False]})
    fig = phase_plots.plot_phase_diagram(res, fit_lin=(28.23, 0.37), fit_pow=(0.73, 0.17))
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert {"fingering", "fracturing", "misclassified"} <= set(labels)
    paper = [ln for ln in ax.get_lines() if ln.get_label().startswith("paper")][0]
    x, y = paper.get_data()
    np.testing.assert_allclose(y, (38.67 * x / 100 + 0.51) ** 6.0, rtol=1e-12)
