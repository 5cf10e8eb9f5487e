"""Figures of the phase-diagram analysis (the paper's Figs. 9b, 9c and 10).

Every function builds and returns a :class:`matplotlib.figure.Figure` without showing it
(Agg-safe: it uses :class:`~matplotlib.figure.Figure` directly, never pyplot); save it with
:func:`photoporo.io.files.save_figure_atomic`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from photoporo import phase as pdg


def plot_hoop_stress(table: pd.DataFrame, fit: pdg.PowerLawFit | None = None, *,
                     group_column: str = "eta_o", group_label: str = "eta_o = {:.4g} Pa s",
                     show_paper: bool = True) -> Figure:
    """Fig. 9b: sigma~'_t,max = sigma'_t,max / K against q~, log-log.

    Args:
        table: columns ``q_tilde`` and ``sigma_tilde_t_max`` (a sweep table), and
            ``group_column`` for the marker series.
        fit: the fitted power law, drawn with its confidence band.
        show_paper: draw the paper's 0.73 q~^0.17 (dashed).
    """
    fig = Figure(figsize=(5.0, 4.0))
    ax = fig.add_subplot()
    # a fixed layout (no bbox_inches="tight", which draws the figure twice)
    fig.subplots_adjust(left=0.2, right=0.97, bottom=0.13, top=0.92)
    ok = np.isfinite(table["q_tilde"]) & np.isfinite(table["sigma_tilde_t_max"])
    data = table[ok]
    markers = "osD^v<>p"
    groups = data.groupby(group_column) if group_column in data.columns else [(None, data)]
    for i, (key, g) in enumerate(groups):
        label = group_label.format(key) if key is not None else "model"
        ax.plot(g["q_tilde"], g["sigma_tilde_t_max"], markers[i % len(markers)], ms=5,
                mfc="none", label=label)
    if len(data):
        lo, hi = float(data["q_tilde"].min()), float(data["q_tilde"].max())
    else:
        lo, hi = 0.05, 20.0
    q = np.geomspace(lo / 1.5, hi * 1.5, 200)
    if fit is not None:
        band_lo, band_hi = fit.interval(q)
        ax.fill_between(q, band_lo, band_hi, color="C0", alpha=0.2, lw=0)
        ax.plot(q, fit.predict(q), "-", color="C0",
                label=f"fit {fit.A:.3g} q~^{fit.B:.3g}")
    if show_paper:
        ax.plot(q, pdg.PAPER_POWER_A * q**pdg.PAPER_POWER_B, "--", color="k",
                label=f"paper {pdg.PAPER_POWER_A} q~^{pdg.PAPER_POWER_B}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\tilde q = \eta_o Q / (2\pi k_0 M R)$")
    ax.set_ylabel(r"$\tilde\sigma'_{t,\max} = \sigma'_{t,\max}/K$")
    ax.legend(fontsize=7)
    ax.set_title("Maximum hoop effective stress at the port (Fig. 9b)", fontsize=9, y=1.0)
    return fig


def plot_tensile_strength(C, sigma_tilde_c, fit: pdg.LinearFit | None = None, *,
                          show_paper: bool = True) -> Figure:
    """Fig. 9c: sigma~'_c = P_inj^frac / K against the polymer content C (in percent)."""
    C = np.asarray(C, dtype=float)
    s = np.asarray(sigma_tilde_c, dtype=float)
    fig = Figure(figsize=(5.0, 4.0))
    ax = fig.add_subplot()
    ax.plot(100 * C, s, "o", mfc="none", label="experiments")
    c_hi = max(float(np.nanmax(C)) if C.size else 0.046, 0.046)
    c = np.linspace(0.0, c_hi * 1.05, 100)
    if fit is not None:
        ax.plot(100 * c, fit.predict(c), "-", color="C0",  # legends in C [%] like the axis
                label=f"fit {fit.alpha / 100:.4g} C[%] + {fit.beta:.3g}")
    if show_paper:
        ax.plot(100 * c, pdg.PAPER_LINEAR_ALPHA * c + pdg.PAPER_LINEAR_BETA, "--", color="k",
                label=f"paper {pdg.PAPER_LINEAR_ALPHA / 100:.4g} C[%] + {pdg.PAPER_LINEAR_BETA}")
    ax.set_xlabel("polymer content C [%]")
    ax.set_ylabel(r"$\tilde\sigma'_c = P^{frac}_{inj}/K$")
    ax.legend(fontsize=7)
    ax.set_title("Tensile strength against fracturing (Fig. 9c)", fontsize=9)
    return fig


def plot_phase_diagram(classified: pd.DataFrame, *, fit_lin=None, fit_pow=None,
                       show_paper: bool = True) -> Figure:
    """Fig. 10: q~ (log axis) against C, markers by the observed regime, crossover lines.

    Args:
        classified: output of :func:`photoporo.phase.classify` (columns ``C``,
            ``q_tilde`` and, when present, ``regime``).
        fit_lin, fit_pow: the fitted laws; when both are given, their crossover is drawn.
        show_paper: draw the paper's printed crossover (38.67 C + 0.51)^6.0 (dashed).
    """
    fig = Figure(figsize=(5.5, 4.2))
    ax = fig.add_subplot()
    style = {"fingering": ("o", "C0"), "fracturing": ("^", "C3")}
    if "regime" in classified.columns:
        for regime, (m, col) in style.items():
            g = classified[classified["regime"] == regime]
            ax.plot(100 * g["C"], g["q_tilde"], m, color=col, mfc="none", label=regime)
        wrong = classified[~classified["correct"]] if "correct" in classified.columns else None
        if wrong is not None and len(wrong):
            ax.plot(100 * wrong["C"], wrong["q_tilde"], "x", color="k", ms=4,
                    label="misclassified")
    else:
        ax.plot(100 * classified["C"], classified["q_tilde"], "o", mfc="none",
                label="experiments")
    c_hi = max(float(classified["C"].max()) if len(classified) else 0.046, 0.046)
    c = np.linspace(0.0, c_hi * 1.05, 200)
    if fit_lin is not None and fit_pow is not None:  # legends in C [%] like the axis
        a, b, n = pdg.crossover_coefficients(fit_lin, fit_pow)
        ax.plot(100 * c, pdg.crossover(c, fit_lin, fit_pow), "-", color="C2",
                label=f"fitted crossover ({a / 100:.4g} C[%] + {b:.3g})^{n:.3g}")
    if show_paper:
        ax.plot(100 * c, pdg.paper_crossover(c), "--", color="k",
                label=f"paper ({pdg.PAPER_CROSSOVER_A / 100:.4g} C[%] + "
                      f"{pdg.PAPER_CROSSOVER_B})^{pdg.PAPER_CROSSOVER_N}")
    q = classified["q_tilde"].to_numpy(dtype=float) if len(classified) else np.array([])
    q = q[np.isfinite(q) & (q > 0)]
    ax.set_yscale("log")
    if q.size:  # the data's range (half a decade of margin), not the lines': they reach 1e5
        ax.set_ylim(q.min() / 10 ** 0.5, q.max() * 10 ** 0.5)
    ax.set_xlabel("polymer content C [%]")
    ax.set_ylabel(r"$\tilde q = \eta_o Q / (2\pi k_0 M R)$")
    ax.legend(fontsize=7)
    ax.set_title("Fingering-to-fracturing phase diagram (Fig. 10)", fontsize=9)
    return fig


def plot_onset(time_s, pressure_Pa, onset: pdg.FractureOnset, *, title: str = "") -> Figure:
    """The pressure trace, its smoothed version and the detected fracture onset."""
    fig = Figure(figsize=(5.0, 3.5))
    ax = fig.add_subplot()
    t = np.asarray(time_s, dtype=float)
    p = np.asarray(pressure_Pa, dtype=float)
    ax.plot(t, p / 1e3, ".", ms=2, color="0.6", label="trace")
    tu, smooth, _, _ = pdg.smooth_trace(t, p, window_s=onset.window_s)
    ax.plot(tu, smooth / 1e3, "-", color="C0", label="smoothed")
    if onset.found:
        ax.plot([onset.time_s], [onset.pressure_Pa / 1e3], "v", color="C3", ms=8,
                label=f"onset {onset.pressure_Pa / 1e3:.4g} kPa")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$P_{inj}$ [kPa]")
    ax.legend(fontsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    return fig
