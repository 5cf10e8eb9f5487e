"""Figures of a fit and of a measured trace on Fig. 4a (matplotlib, Agg-safe).

The measured trace is drawn as dots and the model as a dashed line, as the paper draws its
experiments and model in Fig. 4a.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from photoporo.files import save_figure_atomic


def figure_fit(result) -> Figure:
    """The trace (dots), the fitted and the starting model curves, and the residuals."""
    fig = Figure(figsize=(6.0, 5.2), layout="constrained")
    ax, axr = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1))
    t = result.time_s
    ax.plot(t, result.pressure_Pa / 1e3, ".", color="0.35", ms=3, label="measured")
    ax.plot(t, result.initial_model_Pa / 1e3, ":", color="C0", lw=1.2, label="model, start")
    ax.plot(t, result.model_Pa / 1e3, "k--", lw=1.5, label="model, fitted")
    text = "\n".join(f"{n} = {v:.4g} +- {s:.2g}" for n, v, s in
                     zip(result.free, result.value, result.stderr, strict=True))
    ax.text(0.98, 0.04, text + f"\nrms = {result.rms_Pa / 1e3:.3g} kPa", transform=ax.transAxes,
            ha="right", va="bottom", fontsize=8)
    ax.set(ylabel=r"$P_{\mathrm{inj}}$ [kPa]", title="fit of the injection pressure")
    ax.legend(frameon=False, fontsize=8, loc="upper left")
    axr.plot(t, (result.model_Pa - result.pressure_Pa) / 1e3, ".", color="0.35", ms=3)
    axr.axhline(0.0, color="k", lw=0.8)
    axr.set(xlabel="t [s]", ylabel="model - data [kPa]")
    return fig


def figure_profiles(profiles) -> Figure:
    """Delta chi^2 along each free parameter (model: dots and line; linearised: dashed)."""
    n = max(len(profiles), 1)
    fig = Figure(figsize=(3.2 * n, 3.0), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, n, squeeze=False)[0])
    from matplotlib.ticker import MaxNLocator, ScalarFormatter

    for ax, pr in zip(axes, profiles, strict=False):
        ax.plot(pr.values, pr.delta_chi2, "ko-", ms=3, lw=1, label="model")
        ax.plot(pr.values, pr.quadratic, "C3--", lw=1, label="linearised")
        ax.axhline(3.84, color="0.6", lw=0.8, ls=":")
        # a linear axis with at most 4 ticks and a common power of ten: the profiles span a
        # factor of a few, where a log axis labels its minor ticks on top of each other
        ax.xaxis.set_major_locator(MaxNLocator(4))
        fmt = ScalarFormatter(useMathText=True)
        fmt.set_powerlimits((-2, 3))
        ax.xaxis.set_major_formatter(fmt)
        ax.set(xlabel=f"{pr.name} [{_unit(pr.name)}]", title=pr.name)
    axes[0].set_ylabel(r"$\Delta\chi^2$")
    axes[0].legend(frameon=False, fontsize=8)
    return fig


def _unit(name: str) -> str:
    """The SI unit of parameter ``name`` as drawn on an axis ('-' for a dimensionless one)."""
    from photoporo.parameters import Parameters
    from photoporo.units import field_unit

    unit = field_unit(Parameters, name)
    return {"": "-", "1": "-", "m^2": "m$^2$", "m^3/s": "m$^3$/s", "m^3": "m$^3$"}.get(unit, unit)


def figure_trace_on_fig4(ds, trace, comparison: dict | None = None):
    """Fig. 4 of a run with the measured trace as dots on panel (a), and its misfit."""
    import matplotlib.pyplot as plt  # noqa: F401  (the run's Fig. 4 is a pyplot figure)

    from photoporo.fit.report import compare_run_to_trace
    from photoporo.plotting import figure_pressure_saturation

    comparison = comparison or compare_run_to_trace(ds, trace)
    fig = figure_pressure_saturation(ds)
    ax = fig.axes[0]
    ax.plot(trace["time_s"], trace["pressure_Pa"] / 1e3, ".", color="0.35", ms=3, zorder=1,
            label="measured")
    rms = comparison["rms_kPa"]
    ax.text(0.98, 0.04, "rms misfit n/a" if rms is None else f"rms misfit {rms:.3g} kPa",
            transform=ax.transAxes, ha="right", va="bottom", fontsize=8)
    ax.legend(frameon=False, fontsize=8)
    return fig


def write_trace_overlay(ds, trace, out_dir: str | Path) -> tuple[Path, dict]:
    """Write fig4a_pressure_trace.png into ``out_dir``; return its path and the comparison."""
    import matplotlib.pyplot as plt

    from photoporo.fit.report import compare_run_to_trace

    comparison = compare_run_to_trace(ds, trace)
    fig = figure_trace_on_fig4(ds, trace, comparison)
    path = save_figure_atomic(fig, Path(out_dir) / "fig4a_pressure_trace.png")
    plt.close(fig)
    return path, comparison
