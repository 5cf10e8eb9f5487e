"""Regenerate the example data in this folder (synthetic, made with photoporo; not measurements).

Writes, next to this script (or into OUT_DIR):

* ``experiments.csv``: 24 injection experiments (three oils, rates 5-220 mL/min, polymer
  content 0-3 %) labelled by the paper's printed crossover q~*(C) = (38.67 C + 0.51)^6.0
  (``paper_crossover``), with the two experiments nearest the line given the other label
  (as in a real data set, where a few sit on the wrong side), for
  ``photoporo phase-diagram classify``.
* ``tensile.csv`` and ``traces/*.csv``: six injection-pressure traces (100 Hz, 6 s, 1 kPa white
  noise): a concave rise to a fracture onset at P_f = K (28.23 C + 0.37) (the paper's Fig. 9c
  law, K = 200 kPa) and a drop to 0.8 P_f, for ``photoporo phase-diagram tensile``.
* ``frames/bright``, ``frames/dark``: three frames of a small synthetic pack (R = 15 mm,
  d = 2 mm, 0.1 mm pixels) moved by the drained pressurised-cylinder solution at 0, 1/2 and 1
  of P = 10 kPa, with darkfield frames I = F |delta sigma'| (F = 5e-3 counts/Pa)
  (:func:`photoporo.experiment.synthetic.synthetic_experiment`), for ``photoporo analyze``.
* ``calibration/dark`` and ``calibration/calibration.csv``: three calibration frames
  (0.2 mm pixels) with F = 5e-3 counts/Pa
  (:func:`photoporo.experiment.synthetic.synthetic_calibration`), for
  ``photoporo calibrate``.

Everything is seeded: a rerun gives the same numbers. Run:
python examples/data/make_example_data.py [OUT_DIR]      (a few seconds)
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

import photoporo as pp
from photoporo import phase as pdg
from photoporo.experiment import synthetic
from photoporo.experiment.frames import write_frames

# the synthetic experiment (shared by the docs, the notebooks and the tests)
PIXEL_SIZE_M = 1.0e-4  # [m/px] (the paper's; coarser pixels make the tracking much worse)
PARTICLE_DIAMETER_M = 2.0e-3  # [m]
CELL_RADIUS_M = 0.015  # [m]
CALIBRATION_PIXEL_SIZE_M = 2.0e-4  # [m/px] (a smooth field: coarse pixels suffice)
PORT_RADIUS_M = 4.0e-3  # [m]
FRAME_RATE_HZ = 10.0  # [1/s]
F_PER_PA = 5.0e-3  # [counts/Pa] stress-optic coefficient
P_PA = 10e3  # [Pa] the injection pressure of the last frame
K_PA = 200e3  # [Pa] drained bulk modulus (Table 1)
NU = 0.4  # [-] Poisson ratio (Table 1)


def experiments_table(rng: np.random.Generator) -> pd.DataFrame:
    """24 experiments labelled by the paper's printed crossover; two near the line flipped."""
    prm = pp.Parameters.paper()
    rows = []
    for i in range(24):
        kcst = (30.0, 100.0, 300.0)[i % 3]
        Q = float(np.exp(rng.uniform(np.log(5.0), np.log(220.0))))  # [mL/min]
        C = float(rng.uniform(0.0, 0.03))  # [-]
        eta = float(pdg.kcst_to_pa_s(kcst))
        q = float(pp.q_tilde(eta, Q * pp.ML_PER_MIN, prm.k0, prm.M, prm.R))
        q_star = float(pdg.paper_crossover(C))
        rows.append({"name": f"exp{i:02d}", "eta_o_kcSt": kcst, "Q_mL_min": round(Q, 2),
                     "C_percent": round(100 * C, 2), "distance": abs(np.log(q / q_star)),
                     "regime": "fracturing" if q >= q_star else "fingering"})
    df = pd.DataFrame(rows)
    for i in df.nsmallest(2, "distance").index:
        df.loc[i, "regime"] = "fingering" if df.loc[i, "regime"] == "fracturing" else "fracturing"
    return df.drop(columns="distance")


def fracture_trace(rng: np.random.Generator, P_f: float, t_f: float) -> pd.DataFrame:
    """A pressure trace [s, Pa]: concave rise to a cusp (t_f, P_f), drop to 0.8 P_f, noise."""
    t = np.arange(0.0, 6.0, 0.01)
    tau, tau_d = 0.8, 0.3  # [s] rise and drop time scales
    up = P_f * (1 - np.exp(-t / tau)) / (1 - np.exp(-t_f / tau))
    down = 0.8 * P_f + 0.2 * P_f * np.exp(-(t - t_f) / tau_d)
    P = np.where(t <= t_f, up, down) + 1e3 * rng.standard_normal(t.size)
    return pd.DataFrame({"time_s": np.round(t, 3), "pressure_Pa": np.round(P, 1)})


def main(out: Path) -> None:
    rng = np.random.default_rng(2024)
    out.mkdir(parents=True, exist_ok=True)
    experiments_table(rng).to_csv(out / "experiments.csv", index=False)

    rows = []
    for k, C in enumerate((0.005, 0.012, 0.02, 0.028, 0.037, 0.046)):
        P_f = K_PA * (pdg.PAPER_LINEAR_ALPHA * C + pdg.PAPER_LINEAR_BETA)
        name = f"traces/trace{k}.csv"
        (out / "traces").mkdir(exist_ok=True)
        fracture_trace(rng, P_f, t_f=1.2 + 0.2 * k).to_csv(out / name, index=False)
        rows.append({"trace": name, "C_percent": round(100 * C, 2)})
    pd.DataFrame(rows).to_csv(out / "tensile.csv", index=False)

    field = synthetic.CylinderField(P_pa=P_PA, r0_m=PORT_RADIUS_M, R_m=CELL_RADIUS_M,
                                    K_pa=K_PA, nu=NU)
    exp = synthetic.synthetic_experiment(
        field, amplitudes=np.linspace(0.0, 1.0, 3), pixel_size_m=PIXEL_SIZE_M,
        frame_rate_hz=FRAME_RATE_HZ, cell_radius_m=CELL_RADIUS_M,
        particle_diameter_m=PARTICLE_DIAMETER_M, port_radius_m=PORT_RADIUS_M,
        noise_std=1.0, F_per_pa=F_PER_PA, colour=False, rng=rng)
    write_frames(out / "frames" / "bright", exp.brightfield)
    write_frames(out / "frames" / "dark", exp.darkfield)

    cal = synthetic.synthetic_calibration(
        pressures_pa=[5e3, 10e3, 15e3], inner_radii_m=[4.0e-3, 4.2e-3, 4.4e-3],
        F_per_pa=F_PER_PA, R_m=CELL_RADIUS_M, K_pa=K_PA, nu=NU,
        pixel_size_m=CALIBRATION_PIXEL_SIZE_M,
        noise_std=1.0, rng=rng)
    write_frames(out / "calibration" / "dark", cal.darkfield)
    cal.table.to_csv(out / "calibration" / "calibration.csv", index=False)
    print(f"wrote the example data into {out} (centre of the frames: {exp.centre_px} px)")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent)
