"""Regenerate docs/reproduction.md's finite-strain section: both models side by side.

Run:  python examples/reproduce_finite_strain.py [cases] [convergence] [sweep] [wall]
(cases ~1 min, convergence ~10 min, sweep ~5 min on one core; CPU times are printed)

- cases: the paper case, the fast stiff case and the slow low-viscosity (thin-oil) case of
  issue 10 under the linear model and the finite-strain option (Ehlers-Eipper and neo-Hookean
  skeletons, constant and Kozeny-Carman k): breakthrough,
  P_inj(t), hoop stress at the port, the pack's extremes.
- convergence: breakthrough of the slow case in cells, for the linear model's two water-storage
  forms and the finite-strain option.
- wall: grid convergence of the paper case's wall state, breakthrough, peak hoop stress and
  P_inj (both skeletons with Kozeny-Carman, Ehlers-Eipper with constant k; uniform and
  graded grids): docs/finite_strain.md.
- sweep: the Fig. 9b sweep (3 oils x 8 rates, 60 cells) under both models, fitted with
  photoporo.phase.analyse_hoop_stress (A, B of sigma~'_t,max = A q~^B and the collapse test).

Prints Markdown tables. Nothing here is tuned: the parameters are Table 1's or issue 10's.
"""

from __future__ import annotations

import sys
import time
import warnings

import numpy as np
import pandas as pd

from photoporo import (
    ConvergenceError,
    ModelValidityError,
    ModelValidityWarning,
    Numerics,
    Parameters,
    simulate,
)
from photoporo.parameters import ML_PER_MIN

warnings.simplefilter("ignore", ModelValidityWarning)

CASES = {
    "paper (Table 1, 100 mL/min, 291.3 Pa s)": (Parameters.paper(), 6.0),
    "fast stiff (220 mL/min, 97.1 Pa s, K = 300 kPa, nu = 0.3)": (
        Parameters.paper(Q=220 * ML_PER_MIN, eta_o=97.1, K=300e3, nu=0.3), 3.0),
    "slow (20 mL/min, 29.13 Pa s)": (Parameters.paper(Q=20 * ML_PER_MIN, eta_o=29.13), 20.0),
}
FS = dict(mechanics="finite-strain")
MODELS = {
    "linear (paper form)": dict(mechanics="linear"),
    "finite strain, Ehlers-Eipper, k0": dict(FS, skeleton="ehlers-eipper"),
    "finite strain, Ehlers-Eipper, Kozeny-Carman": dict(FS, skeleton="ehlers-eipper",
                                                        permeability="kozeny-carman"),
    "finite strain, neo-Hookean, k0": dict(FS, skeleton="neo-hookean"),
    "finite strain, neo-Hookean, Kozeny-Carman": dict(FS, skeleton="neo-hookean",
                                                      permeability="kozeny-carman"),
}


def run(prm, **kw):
    t0 = time.process_time()
    try:
        ds = simulate(prm, Numerics(**kw))
    except (ModelValidityError, ConvergenceError) as exc:
        return None, str(exc), time.process_time() - t0
    return ds, "", time.process_time() - t0


def cases():
    print(f"### The cases under both models (200 cells, dS_max = {Numerics().dS_max:g})\n")
    print("| case | model | breakthrough [s] | P_inj at 0.5, 1, 2 s [kPa] | peak P_inj [kPa] | "
          "max sigma'_tt(port) [kPa] | min phi+zeta or phi_L | min J | max n | "
          "u(r0)/r0 max | CPU [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for cname, (prm, t_end) in CASES.items():
        for mname, kw in MODELS.items():
            ds, err, cpu = run(prm, cells=200, t_end=t_end, output_interval=0.05, **kw)
            if ds is None:
                print(f"| {cname} | {mname} | stopped: {err} | | | | | | | | {cpu:.1f} |")
                continue
            P = [float(ds.P_inj.sel(t=t, method="nearest")) / 1e3 for t in (0.5, 1.0, 2.0)]
            fs = "J" in ds
            print(f"| {cname} | {mname} | {ds.attrs['breakthrough_time_s']:.3f} | "
                  f"{P[0]:.1f}, {P[1]:.1f}, {P[2]:.1f} | {ds.attrs['peak_P_inj_Pa'] / 1e3:.1f} | "
                  f"{ds.attrs['max_hoop_effective_stress_Pa'] / 1e3:.1f} | "
                  f"{ds.attrs['min_phi_L'] if fs else ds.attrs['min_phi_eff']:.3f} | "
                  f"{ds.attrs['min_J'] if fs else float('nan'):.3f} | "
                  f"{ds.attrs['max_n'] if fs else float('nan'):.3f} | "
                  f"{float(ds.u_r.isel(r_node=0).max()) / prm.r0:.3f} | {cpu:.1f} |",
                  flush=True)
    print()


def front_radius(ds, t: float, S_wc: float) -> float:
    """Reference radius [m] where S_w first falls to S_wc at time t (linear between cells)."""
    S = ds.S_w.sel(t=t, method="nearest").values
    r = ds.r.values
    above = np.nonzero(S > S_wc)[0]
    if above.size == 0:
        return float(ds.r_node.values[0])
    i = int(above[-1])
    if i + 1 >= S.size:
        return float(r[-1])
    return float(r[i] + (S[i] - S_wc) / (S[i] - S[i + 1]) * (r[i + 1] - r[i]))


def convergence(cells=(100, 200, 400, 800)):
    prm, t_end = CASES["slow (20 mL/min, 29.13 Pa s)"]
    print("### Slow case in cells (dS_max = 0.025, to 20 s)\n")
    print("Breakthrough [s], or where the run stopped; front at 6 s [mm] (reference radius "
          "where S_w falls to S_wc).\n")
    forms = {"linear, paper storage": dict(mechanics="linear", water_storage="paper"),
             "linear, conservative storage": dict(mechanics="linear",
                                                  water_storage="conservative"),
             **{k: v for k, v in MODELS.items() if k != "linear (paper form)"}}
    print("| model | quantity | " + " | ".join(f"{N} cells" for N in cells) +
          " | observed order (last three) | CPU [s] |")
    print("|---|---|" + "---|" * (len(cells) + 2))
    for name, kw in forms.items():
        bts, fronts, stops, cpus = [], [], [], []
        for N in cells:
            ds, err, cpu = run(prm, cells=N, t_end=t_end, dS_max=0.025, output_interval=0.5,
                               **kw)
            if ds is None:  # stopped: rerun to 6 s for the front, report the stop time
                t_stop = float(err.split("t = ")[1].split(" s")[0].rstrip(","))
                stops.append(t_stop)
                bts.append(float("nan"))
                ds6, _, cpu6 = run(prm, cells=N, t_end=6.0, dS_max=0.025, output_interval=0.5,
                                   **kw)
                cpu += cpu6
                fronts.append(front_radius(ds6, 6.0, prm.S_wc) * 1e3 if ds6 is not None
                              else float("nan"))
            else:
                stops.append(float("nan"))
                bts.append(ds.attrs["breakthrough_time_s"])
                fronts.append(front_radius(ds, 6.0, prm.S_wc) * 1e3)
            cpus.append(cpu)
        for label, vals in (("breakthrough [s]", bts), ("front at 6 s [mm]", fronts)):
            b = np.array(vals)
            d = np.diff(b)
            order = (np.log2(abs(d[-2] / d[-1])) if len(d) >= 2 and np.all(np.isfinite(d[-2:]))
                     and d[-1] != 0 else float("nan"))
            cells_txt = " | ".join(
                f"{x:.4f}" if np.isfinite(x) else f"stops at {t:.2f} s"
                for x, t in zip(b, stops, strict=True))
            print(f"| {name} | {label} | {cells_txt} | {order:.2f} | {sum(cpus):.0f} |",
                  flush=True)
    print()


def sweep():
    from photoporo.phase import analyse_hoop_stress, model_cases

    print("### Fig. 9b sweep under both models (60 cells, dS_max = 0.05)\n")
    print("| model | A [95 % CI] | B [95 % CI] | b_Q | b_eta | collapse p-value | cases used |")
    print("|---|---|---|---|---|---|---|")
    for name, kw in MODELS.items():
        rows = []
        for c in model_cases():
            prm = Parameters.paper(eta_o=c["eta_o"], Q=c["Q"])
            ds, err, _ = run(prm, cells=60, t_end=c["t_end"], dS_max=0.05,
                             output_interval=c["output_interval"], **kw)
            row = {"eta_o": c["eta_o"], "Q": c["Q"], "t_end": c["t_end"],
                   "q_tilde": prm.q_tilde, "status": "ok" if ds is not None else "failed"}
            if ds is not None:
                row["sigma_tilde_t_max"] = ds.attrs["max_hoop_effective_stress_Pa"] / prm.K
                row["max_hoop_effective_stress_time_s"] = ds.attrs[
                    "max_hoop_effective_stress_time_s"]
            rows.append(row)
        table = pd.DataFrame(rows)
        if "sigma_tilde_t_max" not in table:
            table["sigma_tilde_t_max"] = np.nan
        a = analyse_hoop_stress(table)
        f, col = a.fit, a.collapse
        if len(a.excluded):
            print(f"<!-- {name}: excluded {a.excluded['reason'].value_counts().to_dict()} -->")
        print(f"| {name} | {f.A:.3f} [{f.A_ci[0]:.3f}, {f.A_ci[1]:.3f}] | "
              f"{f.B:.3f} [{f.B_ci[0]:.3f}, {f.B_ci[1]:.3f}] | "
              f"{col.b_Q:.3f} | {col.b_eta:.3f} | {col.p_value:.2g} | {len(a.used)} / "
              f"{len(table)} |", flush=True)
    print()


def wall(cells=(100, 200, 400, 800)):
    """docs/finite_strain.md's grid-convergence table: paper case, both skeletons, both grids."""
    prm, t_end = CASES["paper (Table 1, 100 mL/min, 291.3 Pa s)"]
    print("| skeleton, k | grid | quantity | " + " | ".join(str(N) for N in cells) +
          " cells | order |")
    print("|---|---|---|" + "---|" * (len(cells) + 1))
    for skel, perm in (("neo-hookean", "kozeny-carman"), ("ehlers-eipper", "kozeny-carman"),
                       ("ehlers-eipper", "constant")):
        for grading in (1.0, 30.0):
            rows = []
            for N in cells:
                ds, err, _ = run(prm, cells=N, t_end=t_end, output_interval=0.5, skeleton=skel,
                                 mechanics="finite-strain", permeability=perm,
                                 grid_grading=grading)
                if ds is None:
                    rows.append([np.nan] * 5)
                    continue
                i3 = int(np.argmin(np.abs(ds.t.values - 3.0)))
                rows.append([ds.attrs["breakthrough_time_s"], float(ds.J_wall[i3]),
                             float(ds.J[i3, -1]), float(ds.sigma_tt_eff_port_series.max()) / 1e3,
                             float(ds.P_inj.max()) / 1e3])
            a = np.array(rows)
            names = ("t_bt [s]", "J_wall", "J_last", "peak hoop [kPa]", "peak P_inj [kPa]")
            for k, name in enumerate(names):
                d = np.abs(np.diff(a[:, k]))
                order = np.log2(d[-2] / d[-1]) if len(d) >= 2 and d[-1] > 0 else np.nan
                fmt = "{:.5f}" if k < 3 else "{:.2f}"
                vals = " | ".join(fmt.format(v) for v in a[:, k])
                label = f"{'NH' if skel == 'neo-hookean' else 'EE'}, "
                label += "KC" if perm == "kozeny-carman" else "k0"
                grid = "uniform" if grading == 1.0 else f"graded {grading:g}"
                print(f"| {label} | {grid} | {name} | {vals} | {order:.2f} |", flush=True)
    print()


if __name__ == "__main__":
    todo = sys.argv[1:] or ["cases", "convergence", "sweep", "wall"]
    for job in todo:
        {"cases": cases, "convergence": convergence, "sweep": sweep, "wall": wall}[job]()
