"""Regenerate the numbers of docs/reproduction.md: the paper's model claims against this package.

Run:  python examples/reproduce_paper.py [convergence] [claims] [saturation] [choices] [sensitivity]
(about 3 minutes on 2 cores)

Prints Markdown tables: convergence in cells and in the time step, the claims at the reference
resolution, and the effect of each choice where the paper is ambiguous.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from photoporo import ModelValidityError, ModelValidityWarning, Numerics, Parameters, simulate
from photoporo.results.saturation_shape import describe_saturation_shape, saturation_maxima

warnings.simplefilter("ignore", ModelValidityWarning)
PRM = Parameters.paper()


def run(**kw):
    t0 = time.process_time()
    ds = simulate(PRM, Numerics(**kw))
    ds.attrs["cpu_s"] = time.process_time() - t0
    return ds


def headline(ds) -> dict:
    t = ds.t.values
    P = ds.P_inj.values
    P6 = P[-1]
    # first time after which P_inj stays within 2 % of its final value
    off = np.abs(P / P6 - 1.0) > 0.02
    t_steady = float(t[np.nonzero(off)[0][-1] + 1]) if off.any() else 0.0
    return {
        "bt": ds.attrs["breakthrough_time_s"],
        "peak": ds.attrs["peak_P_inj_Pa"] / 1e3,
        "P6": P6 / 1e3,
        "hoop": ds.attrs["max_hoop_effective_stress_Pa"] / 1e3,
        "hoop_cell": float(ds.sigma_tt_eff.isel(r=0).max()) / 1e3,
        "t_steady": t_steady,
        "steps": ds.attrs["steps"],
        "cpu": ds.attrs["cpu_s"],
    }


def table(rows, cols, fmt):
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for r in rows:
        print("| " + " | ".join(f.format(r[c]) if not isinstance(f, str) or "{" in f else f
                                 for c, f in zip(cols, fmt, strict=True)) + " |")


def convergence():
    print("## Convergence in cells and in the saturation change per step\n")
    print("Adaptive steps: dS_max is the largest saturation change per step (dt follows it).\n")
    rows = []
    for dS in (0.1, 0.05, 0.025):
        for N in (100, 200, 400, 800):
            h = headline(run(cells=N, dS_max=dS, dP_rel_max=min(0.05, dS)))
            rows.append({"N": N, "dS": dS, **h})
    table(rows, ["N", "dS", "bt", "peak", "P6", "hoop", "steps", "cpu"],
          ["{}", "{}", "{:.4f}", "{:.2f}", "{:.2f}", "{:.2f}", "{}", "{:.1f}"])
    print("\nbt: breakthrough [s]; peak, P6: peak and final P_inj [kPa]; hoop: max sigma'_tt at "
          "the port [kPa]; cpu [s].\n")
    print("## Convergence in a fixed time step (200 cells, to t = 2.6 s)\n")
    rows = []
    for dt in (4e-3, 2e-3, 1e-3, 5e-4):
        ds = run(cells=200, t_end=2.6, dS_max=1.0, dP_rel_max=1e9, dt_max=dt,
                 dt_initial=min(dt, 1e-4), dt_growth=2.0)
        rows.append({"dt": dt, "bt": ds.attrs["breakthrough_time_s"],
                     "P1": float(ds.P_inj.sel(t=1.0, method="nearest")) / 1e3,
                     "steps": ds.attrs["steps"]})
    table(rows, ["dt", "bt", "P1", "steps"], ["{:g}", "{:.4f}", "{:.3f}", "{}"])
    print()


def claims():
    print("## The paper's claims at the reference resolution (400 cells, dS_max = 0.025)\n")
    ds = run(cells=400, dS_max=0.025, dP_rel_max=0.025)
    h = headline(ds)
    bt = h["bt"]
    P = ds.P_inj
    print(f"- breakthrough: {bt:.3f} s (paper 2.6 s)")
    print("- P_inj at 0.1, 0.2, 0.3, 0.5, 1.0 s: "
          + ", ".join(f"{float(P.sel(t=x, method='nearest')) / 1e3:.1f}"
                      for x in (0.1, 0.2, 0.3, 0.5, 1.0))
          + f" kPa; peak {h['peak']:.1f} kPa at {ds.attrs['peak_P_inj_time_s']:.2f} s; "
          f"final {h['P6']:.1f} kPa")
    print(f"- P_inj within 2 % of its final value from t = {h['t_steady']:.2f} s on")
    # the paper's non-monotonic S_w after breakthrough: one definition
    # (photoporo.results.saturation_shape)
    print(f"- {describe_saturation_shape(ds)}")
    # stresses behind and ahead of the front before breakthrough
    for x in (0.2, 1.2):
        sel = ds.sel(t=x, method="nearest")
        r = ds.r.values
        inv = sel.S_w.values > 0.5 * PRM.S_wc
        r_f = r[inv][-1]
        behind, ahead = r < r_f, r > r_f + 0.02 * PRM.R
        print(f"- t = {x} s, front at r/R = {r_f / PRM.R:.2f}: delta sigma' > 0 behind on "
              f"{np.mean(sel.delta_sigma_eff.values[behind] > 0):.0%} of the cells, "
              f"< 0 ahead on {np.mean(sel.delta_sigma_eff.values[ahead] < 0):.0%}; "
              f"sigma'_tt > 0 behind on {np.mean(sel.sigma_tt_eff.values[behind] > 0):.0%}, "
              f"sigma'_rr < 0 ahead on {np.mean(sel.sigma_rr_eff.values[ahead] < 0):.0%}")
    d = (ds.sigma_tt_eff - ds.sigma_rr_eff).isel(t=slice(1, None))
    print(f"- min over t > 0 and r of sigma'_t - sigma'_r: {float(d.min()):.1f} Pa")
    print(f"- min Biot pore volume phi + b eps_kk + p/M: {ds.attrs['min_phi_eff']:.3f} at "
          f"r = {ds.attrs['min_phi_eff_r_m'] * 1e3:.1f} mm; largest strain "
          f"{ds.attrs['max_abs_strain']:.2f} at r = {ds.attrs['max_abs_strain_r_m'] * 1e3:.2f} mm")
    print()


def saturation():
    print("## The saturation profile after breakthrough, by resolution (dS_max = 0.025)\n")
    rows = []
    for N in (100, 200, 400, 800):
        m = saturation_maxima(run(cells=N, dS_max=0.025, dP_rel_max=0.025))
        cells = sorted({c for rc in m.rise_cells if rc for c in rc.split(",")}, key=int)
        rows.append({"N": N, "n": len(m), "interior": int(m.interior_maximum.sum()),
                     "first": int(m.peak_in_first_cell.sum()),
                     "rises": ", ".join(cells) or "none", "largest": m.largest_rise.max()})
    table(rows, ["N", "n", "interior", "first", "rises", "largest"],
          ["{}", "{}", "{}", "{}", "{}", "{:.2g}"])
    print("\nn: output times after breakthrough; interior: with an interior maximum; first: with "
          "the largest S_w in the first cell; rises: cell indices i with S_w[i+1] > S_w[i]; "
          "largest: the largest S_w[i+1] - S_w[i] (negative: S_w decreases everywhere).\n")


def choices():
    print("## Effect of each choice where the paper is ambiguous (200 cells, dS_max = 0.05)\n")
    rows = []
    variants = [
        ("default: injected-water mobility, paper storage, implicit", {}),
        ("injection face with the first cell's mobility", {"injection_mobility": "cell"}),
        ("conservative water storage (phi + zeta) dS", {"water_storage": "conservative"}),
        ("sequential split (the paper's scheme), 100 cells", {"coupling": "sequential",
                                                               "cells": 100}),
    ]
    for name, kw in variants:
        args = {"cells": 200, **kw}
        try:
            h = headline(run(**args))
            rows.append({"variant": name, **h})
        except ModelValidityError as exc:
            rows.append({"variant": name + f" (stops: {exc})", "bt": float("nan"),
                         "peak": float("nan"), "P6": float("nan"), "hoop": float("nan"),
                         "hoop_cell": float("nan"), "cpu": float("nan")})
    table(rows, ["variant", "bt", "peak", "P6", "hoop", "hoop_cell", "cpu"],
          ["{}", "{:.4f}", "{:.2f}", "{:.2f}", "{:.2f}", "{:.2f}", "{:.1f}"])
    print("\nhoop: max sigma'_tt at r = r0; hoop_cell: max sigma'_tt in the first cell [kPa].\n")


def sensitivity():
    print("## Sensitivity of the breakthrough time to each parameter (200 cells, dS_max = 0.05)\n")
    print("Elasticity d ln t_bt / d ln x from x -> 1.2 x (b -> 0.9 b: b <= 1).\n")
    base = run(cells=200, t_end=4.0)
    b0 = base.attrs["breakthrough_time_s"]
    rows = []
    for name in ("phi", "h", "a_w", "S_wc", "nu", "k0", "c_sys", "K", "M", "b", "eta_o",
                 "S_ro", "a_o", "r0"):
        f = 0.9 if name == "b" else 1.2
        ds = simulate(PRM.replace(**{name: getattr(PRM, name) * f}),
                      Numerics(cells=200, t_end=4.0))
        bt = ds.attrs["breakthrough_time_s"]
        rows.append({"parameter": name, "factor": f, "bt": bt,
                     "elasticity": float(np.log(bt / b0) / np.log(f))})
    table(rows, ["parameter", "factor", "bt", "elasticity"],
          ["{}", "{}", "{:.4f}", "{:+.3f}"])
    print(f"\nbase: {b0:.4f} s\n")


if __name__ == "__main__":
    import sys

    sections = sys.argv[1:] or ["convergence", "claims", "saturation", "choices", "sensitivity"]
    for name in sections:
        {"convergence": convergence, "claims": claims, "saturation": saturation,
         "choices": choices, "sensitivity": sensitivity}[name]()
