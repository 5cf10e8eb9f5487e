"""Figures of a plane-model run: invasion snapshots (brightfield-like), damage, delta sigma'.

Like :mod:`photoporo.plotting`, every function returns a :class:`matplotlib.figure.Figure`
made without pyplot. The invasion snapshots imitate the paper's brightfield frames (Fig. 3a,
4a): water light blue over dark oil, the saturation blended between the two colours; the
delta sigma' panels imitate its darkfield frames with a diverging map (positive: hoop
dominated, red; negative: radial dominated, blue).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.colors import LinearSegmentedColormap, TwoSlopeNorm
from matplotlib.figure import Figure

from .save import DEFAULT_DPI, DEFAULT_FORMAT, save_figure

BRIGHTFIELD = LinearSegmentedColormap.from_list("brightfield", ["#1b1208", "#8fd3ff"])
N_SNAPSHOTS = 4


def _snapshot_times(ds: xr.Dataset, n: int = N_SNAPSHOTS) -> list[int]:
    k = len(ds.t)
    return sorted(set(np.linspace(max(k - 1, 0) / n, k - 1, n).round().astype(int).tolist()))


def _polar_mesh(ds: xr.Dataset):
    rn = ds.r_node.values
    th = np.concatenate([[0.0], ds.theta_face.values])
    T, Rr = np.meshgrid(th, rn)
    return Rr * np.cos(T) * 1e3, Rr * np.sin(T) * 1e3  # [mm]


def figure_snapshots(ds: xr.Dataset, name: str, *, cmap, norm=None, label: str,
                     scale: float = 1.0, title: str) -> Figure:
    """A row of snapshots of the cell field ``name`` on the annulus (axes in mm)."""
    X, Y = _polar_mesh(ds)
    ks = _snapshot_times(ds)
    fig = Figure(figsize=(3.0 * len(ks) + 0.8, 3.3))
    axes = fig.subplots(1, len(ks), squeeze=False)[0]
    mesh = None
    for ax, k in zip(axes, ks, strict=True):
        v = ds[name].isel(t=k).values * scale
        mesh = ax.pcolormesh(X, Y, v, cmap=cmap, norm=norm, shading="flat")
        ax.set_aspect("equal")
        ax.set_title(f"t = {float(ds.t[k]):.2f} s", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_facecolor("0.5")
    fig.colorbar(mesh, ax=list(axes), label=label, shrink=0.8)
    pattern = ds.attrs.get("pattern", "")
    fig.suptitle(f"{title} ({pattern})" if pattern else title, fontsize=10)
    return fig


def write_plane_figures(ds: xr.Dataset, out_dir: str | Path, *, fmt: str = DEFAULT_FORMAT,
                        dpi: float = DEFAULT_DPI) -> list[Path]:
    """Write the invasion, damage and delta sigma' snapshots of a plane run; return the paths."""
    out_dir = Path(out_dir)
    ds_max = float(np.nanmax(np.abs(ds.delta_sigma_eff.values))) * 1e-3 or 1.0
    figs = [
        ("plane_invasion", figure_snapshots(ds, "S_w", cmap=BRIGHTFIELD, label="$S_w$",
                                            title="invasion pattern (water light, oil dark)")),
        ("plane_damage", figure_snapshots(ds, "damage", cmap="magma", label="damage d",
                                          title="phase-field damage")),
        ("plane_delta_sigma", figure_snapshots(
            ds, "delta_sigma_eff", cmap="RdBu_r", scale=1e-3,
            norm=TwoSlopeNorm(0.0, -ds_max, ds_max), label=r"$\delta\sigma'$ [kPa]",
            title="signed effective stress difference")),
    ]
    return [save_figure(f, out_dir / stem, fmt=fmt, dpi=dpi, tight=False) for stem, f in figs]


def plot_plane_phase_diagram(table, fit=None, *, radial=None, radial_fit=None) -> Figure:
    """Fig. 10 from simulations: each plane run at (q~, sigma~'_c), marked by its pattern,
    with the paper's crossover q~ = (38.67 C + 0.51)^6.0 written as sigma~'_c(q~) through
    sigma~'_c = 28.23 C + 0.37 (it equals the paper's 0.73 q~^0.17 of Fig. 9b to within
    0.003, by the paper's construction), the radial model's own sigma~'_t,max(q~) (its
    crossover: fracturing below it), and the simulated crossover fit sigma~'_c* = A q~^B if
    there is one.

    Args:
        table: columns q_tilde [-], sigma_tilde_c [-], pattern ("fingering"/"fracturing").
        fit: a :class:`photoporo.phase.fits.PowerLawFit` of the simulated crossover, or None.
        radial: the radial model's runs (columns q_tilde, sigma_tilde_t_max [-]), or None.
        radial_fit: the power law fitted to them, or None.
    """
    from ..phase.laws import (
        PAPER_CROSSOVER_A,
        PAPER_CROSSOVER_B,
        PAPER_CROSSOVER_N,
        PAPER_LINEAR_ALPHA,
        PAPER_LINEAR_BETA,
    )

    fig = Figure(figsize=(7.6, 4.2))
    ax = fig.subplots()
    fig.subplots_adjust(left=0.1, right=0.64, bottom=0.13, top=0.93)
    q = table["q_tilde"].to_numpy(float)
    s = table["sigma_tilde_c"].to_numpy(float)
    frac = (table["pattern"] == "fracturing").to_numpy()
    ax.scatter(q[~frac], s[~frac], marker="o", facecolors="none", edgecolors="tab:blue",
               label="simulated fingering")
    ax.scatter(q[frac], s[frac], marker="x", color="tab:red", label="simulated fracturing")
    q_all = q if radial is None else np.concatenate([q, radial["q_tilde"].to_numpy(float)])
    q_all = q_all[np.isfinite(q_all) & (q_all > 0)]
    qq = np.geomspace(q_all.min() / 2, q_all.max() * 2, 200) if q_all.size else \
        np.geomspace(0.1, 100, 200)
    C = (qq ** (1.0 / PAPER_CROSSOVER_N) - PAPER_CROSSOVER_B) / PAPER_CROSSOVER_A
    ax.plot(qq, PAPER_LINEAR_ALPHA * C + PAPER_LINEAR_BETA, "k--",
            label="paper's crossover\n" + r"$\tilde q = (38.67C + 0.51)^{6.0}$")
    if radial is not None and len(radial):
        ax.plot(radial["q_tilde"], radial["sigma_tilde_t_max"], ".", color="0.4", ms=5,
                label=r"radial model: $\tilde\sigma'_{t,\max}$ at the port")
    if radial_fit is not None:
        ax.plot(qq, radial_fit.A * qq**radial_fit.B, ":", color="0.4",
                label=f"radial model's crossover\n{radial_fit.A:.3g} "
                      f"$\\tilde q^{{{radial_fit.B:.3g}}}$")
    if fit is not None:
        ax.plot(qq, fit.A * qq**fit.B, "-", color="tab:purple",
                label=f"simulated crossover\n{fit.A:.3g} $\\tilde q^{{{fit.B:.3g}}}$")
    ax.set_xscale("log")
    ax.set_xlabel(r"$\tilde q = \eta Q / (2\pi k_0 M R)$")
    ax.set_ylabel(r"$\tilde\sigma'_c = \sigma_c / K$")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    ax.set_title("phase diagram from plane-model runs", fontsize=10)
    return fig
