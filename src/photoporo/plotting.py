"""Figures of a model run: the paper's Fig. 4 and the model curves of Fig. 5b, 6b and 8b."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from .files import save_figure_atomic  # noqa: E402

SNAPSHOT_TIMES = (0.2, 1.2, 2.2, 3.2, 4.2)  # [s] the paper's snapshots (Figs. 3, 5, 6, 8)
PROFILE_TIMES = tuple(0.75 * k for k in range(1, 9))  # [s] Fig. 4b, c: 0.75 s to 6 s


def _nearest_times(ds: xr.Dataset, times) -> list[float]:
    t = ds.t.values
    out = []
    for tt in times:
        if tt <= t[-1] + 1e-9:
            out.append(float(t[np.argmin(np.abs(t - tt))]))
    return sorted(set(out))


def figure_pressure_saturation(ds: xr.Dataset):
    """Fig. 4: P_inj(t), and p(r), S_w(r) at 8 times from 0.75 s to 6 s."""
    R = float(ds.attrs["R"])
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), constrained_layout=True)
    ax = axes[0]
    ax.plot(ds.t_series, ds.P_inj_series / 1e3, "k--", lw=1.5, label="model")
    bt = float(ds.attrs["breakthrough_time_s"])
    if np.isfinite(bt):
        Pbt = float(np.interp(bt, ds.t_series, ds.P_inj_series))
        ax.plot([bt], [Pbt / 1e3], "kx", ms=10, mew=2, label=f"breakthrough {bt:.2f} s")
    snaps = _nearest_times(ds, SNAPSHOT_TIMES)
    if snaps:
        Ps = np.interp(snaps, ds.t_series, ds.P_inj_series)
        ax.plot(snaps, Ps / 1e3, "o", mfc="none", mec="C3", label="snapshots")
    ax.set(xlabel="t [s]", ylabel=r"$P_{\mathrm{inj}}$ [kPa]", title="(a) injection pressure")
    ax.legend(frameon=False, fontsize=8)
    times = _nearest_times(ds, PROFILE_TIMES)
    shades = plt.cm.Greys(np.linspace(0.3, 1.0, max(len(times), 1)))
    for c, tt in zip(shades, times, strict=False):
        sel = ds.sel(t=tt)
        axes[1].plot(ds.r / R, sel.p / 1e3, color=c, label=f"{tt:.2f} s")
        axes[2].plot(ds.r / R, sel.S_w, color=c)
    axes[1].set(xlabel="r / R", ylabel="p [kPa]", title="(b) pore pressure")
    axes[2].set(xlabel="r / R", ylabel=r"$S_w$", title="(c) water saturation", ylim=(0, 1))
    if times:
        axes[1].legend(frameon=False, fontsize=7)
    return fig


def figure_profiles(ds: xr.Dataset, name: str, *, scale: float = 1.0, ylabel: str = "",
                    title: str = "", times=SNAPSHOT_TIMES, experiment=None):
    """One panel per snapshot time of a radial profile (model: dashed line).

    ``experiment`` optionally maps each time to (r [m], values) drawn as dots.
    """
    R = float(ds.attrs["R"])
    times = _nearest_times(ds, times)
    n = max(len(times), 1)
    fig, axes = plt.subplots(1, n, figsize=(2.8 * n, 2.8), sharey=True, constrained_layout=True,
                             squeeze=False)
    var = ds[name]
    rdim = "r_node" if "r_node" in var.dims else "r"
    for ax, tt, roman in zip(axes[0], times, ("i", "ii", "iii", "iv", "v", "vi", "vii"),
                             strict=False):
        if experiment is not None and tt in experiment:
            r_e, v_e = experiment[tt]
            ax.plot(np.asarray(r_e) / R, np.asarray(v_e) * scale, "k.", ms=2, alpha=0.5)
        ax.plot(ds[rdim] / R, var.sel(t=tt) * scale, "r--", lw=1.5)
        ax.axhline(0.0, color="0.7", lw=0.5)
        ax.set(xlabel="r / R", title=f"{roman}) t = {tt:.1f} s")
    axes[0][0].set_ylabel(ylabel)
    fig.suptitle(title)
    return fig


def write_run_figures(ds: xr.Dataset, out_dir: str | Path) -> list[Path]:
    """Write the run's PNG figures into ``out_dir`` and return their paths."""
    out_dir = Path(out_dir)
    specs = [
        ("fig4_pressure_saturation.png", lambda: figure_pressure_saturation(ds)),
        ("fig5b_displacement.png", lambda: figure_profiles(
            ds, "u_r", scale=1e3, ylabel=r"$u_r$ [mm]", title="radial displacement (model)")),
        ("fig6b_volumetric_strain.png", lambda: figure_profiles(
            ds, "eps_kk", ylabel=r"$\epsilon_{kk}$", title="volumetric strain (model)")),
        ("fig8b_effective_stress.png", lambda: figure_profiles(
            ds, "delta_sigma_eff", scale=1e-3, ylabel=r"$\delta\sigma'$ [kPa]",
            title="signed effective stress difference (model)")),
    ]
    paths = []
    for fname, make in specs:
        fig = make()
        paths.append(save_figure_atomic(fig, out_dir / fname))
        plt.close(fig)
    return paths
