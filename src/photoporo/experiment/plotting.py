"""Figures of the experiment analysis (matplotlib ``Figure`` objects, no pyplot: Agg-safe).

Each function returns a :class:`matplotlib.figure.Figure`; save it with
:func:`photoporo.files.save_figure_atomic`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

LABELS = {
    "u_r_m": r"$u_r$ [mm]",
    "eps_kk": r"$\epsilon_{kk}$ [-]",
    "delta_sigma_eff_pa": r"$\delta\sigma'$ [kPa]",
    "intensity": r"$I$ [counts]",
    "D2_min_m2": r"$D^2_{min}$ [mm$^2$]",
}
SCALE = {"u_r_m": 1e3, "delta_sigma_eff_pa": 1e-3, "D2_min_m2": 1e6}


def _panels(n: int, *, height: float = 2.6, width: float = 2.6, sharey: bool = False
            ) -> tuple[Figure, list]:
    fig = Figure(figsize=(max(width * n, 3.5), height), layout="constrained")
    axes = fig.subplots(1, n, squeeze=False, sharey=sharey)[0]
    return fig, list(axes)


def dot_size(df: pd.DataFrame, *, span_m: float, panel_in: float) -> float:
    """Scatter marker area [pt^2] whose diameter is ~0.9 of a particle's on the panel.

    The diameter is the ``d_m`` column's median, else the median neighbour distance. At the
    paper's pack (d = 2 mm, 2R = 106 mm, 3 in panels) this is ~9 pt^2 (a 3-pt dot), at least
    4 pt^2 so sparse or tiny packs stay visible.
    """
    d = float(df["d_m"].median()) if "d_m" in df.columns and df["d_m"].notna().any() else None
    if d is None and len(df) > 3:
        from scipy.spatial import cKDTree

        xy = df[["x_m", "y_m"]].to_numpy(float)
        d = float(np.median(cKDTree(xy).query(xy, k=2)[0][:, 1]))
    if not d or not span_m > 0:
        return 6.0
    d_pt = 0.9 * d / span_m * panel_in * 72.0 * 0.85  # ~85 % of the panel is the axes
    return max(4.0, d_pt**2)


def snapshot_frames(frames: Sequence[int], n: int = 5) -> list[int]:
    """Up to ``n`` evenly spaced frames of ``frames`` (first and last included)."""
    frames = sorted(set(int(f) for f in frames))
    if len(frames) <= n:
        return frames
    idx = np.unique(np.rint(np.linspace(0, len(frames) - 1, n)).astype(int))
    return [frames[i] for i in idx]


def plot_particle_field(df: pd.DataFrame, column: str, *, frames: Sequence[int],
                        R_m: float | None = None, cmap: str = "RdBu_r") -> Figure:
    """Particles coloured by ``column`` at their current positions (Figs. 5a, 6a, 8a).

    Args:
        df: per-particle table with ``frame``, ``x_m``, ``y_m``, ``t_s`` and ``column``.
        frames: the frames to show, one panel each.
        R_m: cell radius [m] drawn as a circle.
        cmap: a diverging colormap, centred on 0.
    """
    s = SCALE.get(column, 1.0)
    panel = 3.0
    fig, axes = _panels(len(frames), height=panel, width=panel)
    sub = df[df["frame"].isin(frames)]
    span = 2.0 * R_m if R_m else float(np.ptp(sub["x_m"])) if len(sub) else 1.0
    size = dot_size(sub, span_m=span, panel_in=panel)
    vmax = float(np.nanmax(np.abs(sub[column] * s))) if len(sub) else 1.0
    vmax = vmax if np.isfinite(vmax) and vmax > 0 else 1.0
    sc = None
    for ax, f in zip(axes, frames, strict=True):
        g = df[df["frame"] == f]
        unset = ~np.isfinite(g[column].to_numpy(float))
        sc = ax.scatter(g["x_m"][~unset] * 1e3, g["y_m"][~unset] * 1e3,
                        c=g[column][~unset] * s, s=size, cmap=cmap, vmin=-vmax, vmax=vmax,
                        linewidths=0)
        if unset.any():  # e.g. delta sigma' where the automatic sign has no confidence
            ax.scatter(g["x_m"][unset] * 1e3, g["y_m"][unset] * 1e3, s=size, c="0.6",
                       marker="x", linewidths=0.5,
                       label=f"unset ({100 * unset.mean():.0f} %)")
            ax.legend(fontsize=6, loc="lower right", handletextpad=0.2, borderpad=0.2)
        if R_m:
            th = np.linspace(0, 2 * np.pi, 200)
            ax.plot(R_m * 1e3 * np.cos(th), R_m * 1e3 * np.sin(th), "k-", lw=0.5)
        t = g["t_s"].iloc[0] if "t_s" in g.columns and len(g) else np.nan
        ax.set_title(f"t = {t:.2f} s", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
    if sc is not None:
        fig.colorbar(sc, ax=axes, shrink=0.8, label=LABELS.get(column, column))
    return fig


def plot_radial_comparison(df: pd.DataFrame, column: str, *, frames: Sequence[int],
                           R_m: float, model: pd.DataFrame | None = None,
                           profile: pd.DataFrame | None = None,
                           model_column: str | None = None) -> Figure:
    """Particle values against r/R (black dots) with the model (red dashed), per frame.

    The paper's Figs. 5b, 6b, 8b; the panels share their y-axis.

    Args:
        df: per-particle table with ``frame``, ``r_m`` and ``column`` (None rows skipped).
        frames: frames to show, one panel each.
        R_m: cell radius [m] for r/R.
        model: model profiles with ``frame``, ``r_m`` and ``model_column`` (default
            ``column``), e.g. from :func:`photoporo.experiment.model_profiles`.
        profile: optional measured radial average (``frame``, ``r_m``, ``{column}_mean``) drawn
            as a solid line (Fig. 8b).
    """
    s = SCALE.get(column, 1.0)
    mcol = model_column or column
    fig, axes = _panels(len(frames), width=2.8, sharey=True)
    for ax, f in zip(axes, frames, strict=True):
        g = df[df["frame"] == f] if df is not None and column in df.columns else None
        if g is not None and len(g):
            ax.plot(g["r_m"] / R_m, g[column] * s, "k.", ms=2.5, alpha=0.5, mec="none",
                    label="particles")
        if profile is not None and f"{column}_mean" in profile.columns:
            p = profile[profile["frame"] == f]
            ax.plot(p["r_m"] / R_m, p[f"{column}_mean"] * s, "k-", lw=1.2, label="experiment")
        if model is not None and mcol in model.columns:
            m = model[model["frame"] == f]
            ax.plot(m["r_m"] / R_m, m[mcol] * s, "r--", lw=1.4, label="model")
        t = np.nan
        if g is not None and len(g) and "t_s" in g.columns:
            t = g["t_s"].iloc[0]
        elif model is not None and "t_s" in model.columns and (model["frame"] == f).any():
            t = model.loc[model["frame"] == f, "t_s"].iloc[0]
        ax.set_title(f"t = {t:.2f} s", fontsize=9)
        ax.axhline(0.0, color="0.7", lw=0.5)
        ax.set_xlim(0, 1)
        ax.set_xlabel("r / R")
    axes[0].set_ylabel(LABELS.get(column, column))
    axes[0].legend(fontsize=7, loc="best")
    return fig


def plot_calibration(cal) -> Figure:
    """The appendix's Fig. 7(b, c): I(r) per frame, and measured vs theoretical delta sigma'.

    Args:
        cal: a :class:`photoporo.experiment.Calibration`.
    """
    prof = cal.profiles
    fig, (ax_i, ax_s) = _panels(2, height=3.0, width=3.6)
    frames = sorted(prof["frame"].unique())
    from matplotlib import colormaps

    # dark to mid viridis: the lightest curve stays visible on white
    colours = [colormaps["viridis"](0.8 * i / max(len(frames) - 1, 1))
               for i in range(len(frames))]
    for f, c in zip(frames, colours, strict=True):
        p = prof[(prof["frame"] == f) & prof["used"]]
        P = p["P_inj_pa"].iloc[0] if len(p) else np.nan
        ax_i.plot(p["r_m"] * 1e3, p["intensity_mean"], "-", color=c, lw=1.2,
                  label=f"P = {P / 1e3:.1f} kPa")
        ax_s.plot(p["r_m"] * 1e3, p["delta_sigma_measured_pa"] * 1e-3, "-", color=c, lw=1.2)
        ax_s.plot(p["r_m"] * 1e3, p["delta_sigma_theory_pa"] * 1e-3, "--", color="r", lw=1.0)
    ax_i.set_xlabel("r [mm]")
    ax_i.set_ylabel(r"$I(r)$ [counts]")
    ax_i.legend(fontsize=7)
    from matplotlib.lines import Line2D

    ax_s.legend(handles=[Line2D([], [], color="0.3", lw=1.2, label=r"measured, $I / F$"),
                         Line2D([], [], color="r", lw=1.0, ls="--",
                                label="theory (pressurised cylinder)")],
                fontsize=7, frameon=False)
    ax_s.set_xlabel("r [mm]")
    ax_s.set_ylabel(r"$\delta\sigma'$ [kPa]")
    ax_s.set_title(f"F = {cal.F_per_pa * 1e3:.4g} ± {cal.F_std_per_pa * 1e3:.2g} counts/kPa",
                   fontsize=9)
    return fig


def plot_invasion(front: pd.DataFrame) -> Figure:
    """Invaded area and front radii over time."""
    fig, (ax_a, ax_r) = _panels(2, height=2.8, width=3.4)
    ax_a.plot(front["t_s"], front["area_m2"] * 1e4, "k-")
    ax_a.set_xlabel("t [s]")
    ax_a.set_ylabel(r"invaded area [cm$^2$]")
    for col, style in (("r_mean_m", "k-"), ("r_max_m", "k--"), ("r_equiv_m", "k:")):
        ax_r.plot(front["t_s"], front[col] * 1e3, style, label=col.removesuffix("_m"))
    ax_r.set_xlabel("t [s]")
    ax_r.set_ylabel("front radius [mm]")
    ax_r.legend(fontsize=7)
    return fig


def plot_image_fields(fields: Mapping[int, np.ndarray], *, pixel_size_m: float,
                      centre_px: tuple[float, float], label: str, scale: float = 1.0,
                      times_s: Mapping[int, float] | None = None) -> Figure:
    """Per-pixel fields (e.g. delta sigma' [Pa] with scale 1e-3 for kPa), one panel each."""
    fig, axes = _panels(len(fields))
    vmax = max((np.nanmax(np.abs(v)) * scale for v in fields.values()), default=1.0) or 1.0
    im = None
    for ax, (f, v) in zip(axes, fields.items(), strict=True):
        rows, cols = v.shape
        ext = [(-centre_px[0]) * pixel_size_m * 1e3, (cols - centre_px[0]) * pixel_size_m * 1e3,
               (centre_px[1] - rows) * pixel_size_m * 1e3, centre_px[1] * pixel_size_m * 1e3]
        im = ax.imshow(v * scale, cmap="RdBu_r", vmin=-vmax, vmax=vmax, extent=ext,
                       interpolation="nearest")
        t = times_s.get(f, np.nan) if times_s else np.nan
        ax.set_title(f"t = {t:.2f} s", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    if im is not None:
        fig.colorbar(im, ax=axes, shrink=0.8, label=label)
    return fig
