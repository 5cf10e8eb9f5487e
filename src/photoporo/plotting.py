"""Figures of a model run: the paper's Fig. 4 and the model curves of Fig. 5b, 6b and 8b.

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot, so importing
this module never selects a matplotlib backend (a notebook keeps its own; the command line
needs no display). In a notebook the returned figure displays itself; save it with
:func:`photoporo.figures.save_figure`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib import colormaps
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from .figures import DEFAULT_DPI, DEFAULT_FORMAT, save_figure
from .parameters import ML_PER_MIN

SNAPSHOT_TIMES = (0.2, 1.2, 2.2, 3.2, 4.2)  # [s] the paper's snapshots (Figs. 3, 5, 6, 8)
PROFILE_COUNT = 8  # profiles of Fig. 4b, c
PROFILES_AFTER_BREAKTHROUGH = 2  # of them after breakthrough (they then barely change)
R_OVER_R_TICKS = (0.5, 1.0)  # r/R ticks of the narrow profile panels (fewer ticks to draw)
INTERIOR_R_OVER_R = 0.95  # profiles' y-limits come from r/R <= this (the drained wall's layer
#                           of a few cells would otherwise set them); the wall value is marked


def _nearest_times(ds: xr.Dataset, times) -> list[float]:
    t = ds.t.values
    out = []
    for tt in times:
        if tt <= t[-1] + 1e-9:
            out.append(float(t[np.argmin(np.abs(t - tt))]))
    return sorted(set(out))


def profile_times(ds: xr.Dataset, count: int = PROFILE_COUNT,
                  after: int = PROFILES_AFTER_BREAKTHROUGH) -> list[float]:
    """The output times of Fig. 4b, c [s], chosen to show the evolution.

    ``count - after`` times evenly spaced in (0, t_bt] (breakthrough included) and ``after``
    evenly spaced in (t_bt, t_end]: after breakthrough the profiles barely change, and equal
    spacing over the whole run drew six of eight on top of each other. Without a breakthrough,
    ``count`` times evenly spaced in (0, t_end]. Each is snapped to the nearest output time.
    """
    t = ds.t.values
    t_end = float(t[-1])
    bt = float(ds.attrs.get("breakthrough_time_s", np.nan))
    if np.isfinite(bt) and 0.0 < bt < t_end and after > 0:
        before = np.linspace(0.0, bt, count - after + 1)[1:]
        later = np.linspace(bt, t_end, after + 1)[1:]
        wanted = np.concatenate([before, later])
    else:
        wanted = np.linspace(0.0, t_end, count + 1)[1:]
    return _nearest_times(ds, wanted)


def case_label(ds: xr.Dataset) -> str:
    """A one-line description of a run's case from its attributes (rate, oil, stiffness)."""
    a = ds.attrs
    parts = []
    if "Q" in a:
        parts.append(f"Q = {float(a['Q']) / ML_PER_MIN:.4g} mL/min")
    if "eta_o" in a:
        parts.append(f"$\\eta_o$ = {float(a['eta_o']):.4g} Pa s")
    if "K" in a:
        parts.append(f"K = {float(a['K']) / 1e3:.4g} kPa")
    if "q_tilde" in a:
        parts.append(f"$\\tilde q$ = {float(a['q_tilde']):.3g}")
    parts.append(f"{ds.sizes['r']} cells")
    return ", ".join(parts)


def figure_pressure_saturation(ds: xr.Dataset) -> Figure:
    """Fig. 4: P_inj(t), and p(r), S_w(r) at the times of :func:`profile_times` (colour = time).

    The profile times are marked on P_inj(t) in their colours; p(r) is drawn to the drained
    wall, p(R) = 0, so the pressure axis starts at 0.
    """
    R = float(ds.attrs["R"])
    fig = Figure(figsize=(12.0, 3.9))
    axes = fig.subplots(1, 3)
    fig.subplots_adjust(left=0.055, right=0.915, bottom=0.14, top=0.83, wspace=0.27)
    fig.suptitle(case_label(ds), fontsize=10)
    ax = axes[0]
    ts, P = ds.t_series.values, ds.P_inj_series.values  # numpy (xarray arithmetic is slower)
    ax.plot(ts, P / 1e3, "k--", lw=1.5, label="model")
    times = profile_times(ds)
    cmap = colormaps["viridis"]
    norm = Normalize(vmin=0.0, vmax=float(ds.t.values[-1]) or 1.0)
    if times:
        Ps = np.interp(times, ts, P)
        ax.scatter(times, Ps / 1e3, c=[cmap(norm(tt)) for tt in times], s=28, zorder=3,
                   edgecolors="k", linewidths=0.5, label="profile times (b, c)")
    bt = float(ds.attrs["breakthrough_time_s"])
    if np.isfinite(bt):
        Pbt = float(np.interp(bt, ts, P))
        ax.plot([bt], [Pbt / 1e3], "kx", ms=10, mew=2, label=f"breakthrough {bt:.2f} s")
    ax.set(xlabel="t [s]", ylabel=r"$P_{\mathrm{inj}}$ [kPa]")
    ax.set_title("(a) injection pressure", y=1.0)  # a fixed y skips the automatic placement
    ax.legend(frameon=False, fontsize=8, loc="lower right")
    r = np.append(ds.r.values, R) / R  # the drained wall: p(R) = 0
    t_all, p_all, S_all = ds.t.values, ds.p.values, ds.S_w.values  # numpy: no xarray indexing
    p_max = 0.0
    for tt in times:
        i = int(np.argmin(np.abs(t_all - tt)))
        c = cmap(norm(tt))
        axes[1].plot(r, np.append(p_all[i], 0.0) / 1e3, color=c, lw=1.3)
        axes[2].plot(r[:-1], S_all[i], color=c, lw=1.3)
        p_max = max(p_max, float(np.nanmax(p_all[i])))
    axes[1].set(xlabel="r / R", ylabel="p [kPa]", xlim=(0.0, 1.02),
                ylim=(0.0, 1.05 * p_max / 1e3 if p_max > 0 else 1.0))
    axes[1].set_title("(b) pore pressure", y=1.0)
    axes[2].set(xlabel="r / R", ylabel=r"$S_w$", ylim=(0, 1), xlim=(0.0, 1.02))
    axes[2].set_title("(c) water saturation", y=1.0)
    cax = fig.add_axes((0.93, 0.14, 0.012, 0.69))
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), cax=cax)
    cb.set_label("t [s]   (black line: breakthrough)" if np.isfinite(bt) else "t [s]")
    if times:
        cb.set_ticks(times)
        cb.set_ticklabels([f"{tt:.2f}" for tt in times], fontsize=7)
    if np.isfinite(bt) and bt <= norm.vmax:
        cax.axhline(bt, color="k", lw=2.0)
    return fig


def _interior_limits(r_over_R: np.ndarray, values: np.ndarray) -> tuple[float, float]:
    """y-limits from the interior (r/R <= INTERIOR_R_OVER_R), 10 % padding, 0 included."""
    inner = values[..., r_over_R <= INTERIOR_R_OVER_R]
    inner = inner[np.isfinite(inner)]
    if inner.size == 0:
        return -1.0, 1.0
    lo, hi = min(float(inner.min()), 0.0), max(float(inner.max()), 0.0)
    pad = 0.1 * (hi - lo) or 1.0
    return lo - pad, hi + pad


def figure_profiles(ds: xr.Dataset, name: str, *, scale: float = 1.0, ylabel: str = "",
                    title: str = "", times=SNAPSHOT_TIMES, experiment=None, unit: str = "",
                    interior_limits: bool = True, fig: Figure | None = None,
                    sign_rule: bool = False) -> Figure:
    """One panel per snapshot time of a radial profile (model: dashed line).

    The y-limits come from the interior (r/R <= 0.95) of every panel when ``interior_limits``:
    the few cells at the drained outer wall, where the strain reaches -0.78 in the paper case,
    would otherwise squash the +-0.1 of dilation and compaction. A wall value beyond the
    limits is marked with a triangle on the axis at r = R and printed in the panel (``unit``
    follows it). ``experiment`` optionally maps each time to (r [m], values) drawn as dots.
    ``fig``: a figure made by this function for the same times, redrawn in place (cheaper
    than a new one; :func:`write_run_figures` draws its three profile figures this way).
    ``sign_rule`` (for ``delta_sigma_eff``, with ``sigma_rr_eff`` and ``sigma_tt_eff`` in the
    run): also draw the signed principal difference sigma'_t - sigma'_r (solid) and mark with a
    dotted line each radius where |sigma'_t| = |sigma'_r|, where the sign convention of eq. 17
    flips delta sigma' between +|difference| and -|difference| (a jump of the plotted quantity
    that is not a front); a caption line says so.
    """
    R = float(ds.attrs["R"])
    times = _nearest_times(ds, times)
    n = max(len(times), 1)
    sign_rule = sign_rule and "sigma_rr_eff" in ds and "sigma_tt_eff" in ds
    if sign_rule:
        fig = None  # a taller figure, with room for the caption
    if fig is None or len(fig.axes) != n:
        height = 3.2 if sign_rule else 2.8
        fig = Figure(figsize=(2.3 * n + 0.5, height))
        axes = fig.subplots(1, n, sharey=True, squeeze=False)[0]
        fig.subplots_adjust(left=0.8 / (2.3 * n + 0.5), right=0.985,
                            bottom=0.27 if sign_rule else 0.17,
                            top=0.79 if sign_rule else 0.76, wspace=0.08)
    else:
        axes = fig.axes
        for ax in axes:
            for artist in [*ax.lines, *ax.texts]:
                artist.remove()
            ax.set_autoscaley_on(True)
    var = ds[name]
    rdim = "r_node" if "r_node" in var.dims else "r"
    r = ds[rdim].values / R
    t_all, v_all = ds.t.values, var.transpose("t", rdim).values
    index = [int(np.argmin(np.abs(t_all - tt))) for tt in times]
    profiles = [v_all[i] * scale for i in index]
    signed = flips = None
    if sign_rule:
        s_r = ds["sigma_rr_eff"].transpose("t", "r").values[index]
        s_t = ds["sigma_tt_eff"].transpose("t", "r").values[index]
        signed = (s_t - s_r) * scale
        flips = [sign_rule_flips(r, a, b) for a, b in zip(s_r, s_t, strict=True)]
    shown = np.array(profiles) if signed is None else np.concatenate([profiles, signed])
    lims = _interior_limits(r, shown) if interior_limits and profiles else None
    for ax, tt, v, roman in zip(axes, times, profiles, ("i", "ii", "iii", "iv", "v", "vi",
                                                        "vii"), strict=False):
        if experiment is not None and tt in experiment:
            r_e, v_e = experiment[tt]
            ax.plot(np.asarray(r_e) / R, np.asarray(v_e) * scale, "k.", ms=2, alpha=0.5)
        ax.plot(r, v, "r--", lw=1.5)
        if signed is not None:
            k = times.index(tt)
            ax.plot(r, signed[k], color="C0", lw=1.0)
            for rf in flips[k]:
                ax.axvline(rf, color="0.3", lw=0.9, ls=":")
        ax.axhline(0.0, color="0.7", lw=0.5)
        ax.set_xlabel("r / R")
        ax.set_xticks(R_OVER_R_TICKS)
        ax.set_title(f"{roman}) t = {tt:.1f} s", y=1.0, fontsize=10)  # fixed y: no auto layout
        if lims is not None:
            _mark_wall(ax, r, v, lims, unit)
    for ax in axes:
        ax.relim()
    axes[0].autoscale_view()
    if lims is not None:
        axes[0].set_ylim(*lims)
    axes[0].set_ylabel(ylabel)
    fig.suptitle(f"{title}\n{case_label(ds)}" if title else case_label(ds), fontsize=9)
    if sign_rule:
        fig.text(0.01, 0.015, "dashed: $\\delta\\sigma'$ with the sign rule of eq. 17 (+ where "
                 "$|\\sigma'_t| > |\\sigma'_r|$); solid: the signed principal difference "
                 "$\\sigma'_t - \\sigma'_r$; dotted: $|\\sigma'_t| = |\\sigma'_r|$, where the "
                 "rule flips the sign (a jump of $\\delta\\sigma'$, not a front)",
                 fontsize=7.5, ha="left", va="bottom")
    return fig


def sign_rule_flips(r: np.ndarray, s_r: np.ndarray, s_t: np.ndarray) -> list[float]:
    """Radii where |sigma'_t| = |sigma'_r| (linear interpolation between cells) [same as r].

    There the paper's sign rule (eq. 17) switches delta sigma' between +|s_t - s_r| and
    -|s_t - s_r|, so delta sigma' jumps by twice the difference without any front.
    """
    d = np.abs(s_t) - np.abs(s_r)
    out: list[float] = []
    last, zero_at = 0.0, None  # sign of the last nonzero value; first node of a run of zeros
    for i in range(d.size):
        if not np.isfinite(d[i]):
            last, zero_at = 0.0, None
            continue
        if d[i] == 0.0:
            zero_at = i if zero_at is None else zero_at
            continue
        if last * d[i] < 0.0:
            if zero_at is not None:
                out.append(float(r[zero_at]))
            else:
                out.append(float(r[i - 1] - d[i - 1] * (r[i] - r[i - 1]) / (d[i] - d[i - 1])))
        last, zero_at = float(np.sign(d[i])), None
    return out


def _mark_wall(ax, r: np.ndarray, v: np.ndarray, lims: tuple[float, float], unit: str) -> None:
    """A triangle on the axis edge at the wall and the wall value, when it is off the axis."""
    lo, hi = lims
    wall = float(v[-1])
    if lo <= wall <= hi or not np.isfinite(wall):
        return
    below = wall < lo
    ax.plot([r[-1]], [lo if below else hi], "v" if below else "^", color="C3", ms=7,
            clip_on=False, zorder=5)
    ax.text(0.97, 0.95, f"at r = R: {wall:.3g}{unit}", transform=ax.transAxes, ha="right",
            va="top", fontsize=8, color="C3")


def write_run_figures(ds: xr.Dataset, out_dir: str | Path, *, fmt: str = DEFAULT_FORMAT,
                      dpi: float = DEFAULT_DPI) -> list[Path]:
    """Write the run's figures into ``out_dir`` (``fmt``: png, pdf or svg); return the paths.

    ``dpi``: resolution of the png files [dots per inch] (300 by default).
    The three profile figures are drawn in one figure object, one after the other.
    """
    out_dir = Path(out_dir)
    paths = [save_figure(figure_pressure_saturation(ds), out_dir / "fig4_pressure_saturation",
                         fmt=fmt, dpi=dpi, tight=False, palette=True)]
    profiles = [
        ("fig5b_displacement", {"name": "u_r", "scale": 1e3, "ylabel": r"$u_r$ [mm]",
                                "title": "radial displacement (model)", "unit": " mm",
                                "interior_limits": False}),
        ("fig6b_volumetric_strain", {"name": "eps_kk", "ylabel": r"$\epsilon_{kk}$",
                                     "title": "volumetric strain (model)"}),
        ("fig8b_effective_stress", {"name": "delta_sigma_eff", "scale": 1e-3,
                                    "ylabel": r"$\delta\sigma'$ [kPa]", "unit": " kPa",
                                    "title": "signed effective stress difference (model)",
                                    "sign_rule": True}),
    ]
    fig = None
    for stem, kwargs in profiles:
        fig = figure_profiles(ds, fig=fig, **kwargs)
        paths.append(save_figure(fig, out_dir / stem, fmt=fmt, dpi=dpi, tight=False,
                                 palette=True))
    return paths
