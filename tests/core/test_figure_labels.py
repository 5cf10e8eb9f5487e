"""Labels a reviewer checks: units on the fit-profile axes, the legend of Fig. 7's right panel."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd


def test_fit_profile_axes_carry_each_parameters_unit_and_few_ticks():
    from photoporo.fit.plots import figure_profiles

    prs = []
    for name, best in (("M", 1.49e6), ("k0", 1e-10), ("c_sys", 6e-8)):
        v = best * np.linspace(0.7, 1.4, 7)
        d = ((v / best - 1) / 0.1) ** 2
        prs.append(SimpleNamespace(name=name, values=v, delta_chi2=d, quadratic=d))
    fig = figure_profiles(prs)
    fig.canvas.draw()
    labels = [ax.get_xlabel() for ax in fig.axes]
    assert labels == ["M [Pa]", "k0 [m$^2$]", "c_sys [1/Pa]"]
    for ax in fig.axes:
        assert ax.get_xscale() == "linear"
        lo, hi = ax.get_xlim()
        ticks = [t for t in ax.get_xticklabels()
                 if t.get_text() and lo <= t.get_position()[0] <= hi]
        boxes = [t.get_window_extent() for t in ticks]
        assert len(ticks) <= 5
        assert all(a.x1 < b.x0 for a, b in zip(boxes, boxes[1:], strict=False))  # no overlap


def test_calibration_figure_explains_its_solid_and_dashed_lines():
    from photoporo.experiment.plotting import plot_calibration

    r = np.linspace(5e-3, 15e-3, 5)
    prof = pd.concat([pd.DataFrame({"frame": f, "used": True, "P_inj_pa": 5e3 * f, "r_m": r,
                                    "intensity_mean": f / r, "delta_sigma_measured_pa": -f / r,
                                    "delta_sigma_theory_pa": -f / r}) for f in (1, 2)])
    fig = plot_calibration(SimpleNamespace(profiles=prof, F_per_pa=5e-3, F_std_per_pa=1e-5))
    legend = fig.axes[1].get_legend()
    texts = [t.get_text() for t in legend.get_texts()]
    assert any("measured" in t for t in texts) and any("theory" in t for t in texts)
    styles = {h.get_linestyle() for h in legend.legend_handles}
    assert styles == {"-", "--"}
