"""Synthetic ground truth for the phase-diagram tests (not a test module)."""

import numpy as np
import pandas as pd


def fracture_trace(rng, *, P_f=150e3, t_f=1.5, P_plateau=None, tau=0.8, tau_d=0.3,
                   noise=1e3, fs=100.0, T=6.0, spikes=5):
    """An injection-pressure trace [s, Pa] with a known fracture-onset peak (P_f at t_f).

    Concave rise to a cusp at (t_f, P_f), exponential drop to a plateau (0.8 P_f), white noise
    of standard deviation ``noise`` and ``spikes`` isolated +-30 kPa spikes.
    """
    P_plateau = 0.8 * P_f if P_plateau is None else P_plateau
    t = np.arange(0.0, T, 1.0 / fs)
    up = P_f * (1 - np.exp(-t / tau)) / (1 - np.exp(-t_f / tau))
    down = P_plateau + (P_f - P_plateau) * np.exp(-(t - t_f) / tau_d)
    P = np.where(t <= t_f, up, down) + noise * rng.standard_normal(t.size)
    if spikes:
        idx = rng.choice(np.flatnonzero(np.abs(t - t_f) > 0.3), spikes, replace=False)
        P[idx] += 30e3 * rng.choice([-1.0, 1.0], spikes)
    return t, P


def fingering_trace(rng, *, P_inf=150e3, tau=0.8, noise=1e3, fs=100.0, T=6.0):
    """A monotonic rise to a plateau (no fracture onset), with noise."""
    t = np.arange(0.0, T, 1.0 / fs)
    return t, P_inf * (1 - np.exp(-t / tau)) + noise * rng.standard_normal(t.size)


def experiments_table(rng, n=60, *, margin=1.5):
    """Experiments drawn away from the paper's printed crossover by a factor >= ``margin``.

    Regime labels follow q~ >= (38.67 C + 0.51)^6.0 for the paper's Table 1 k0, M, R.
    Columns: name, eta_o_kcSt, Q_mL_min, C_percent, regime.
    """
    rows = []
    k0, M, R = 1e-10, 1.49e6, 0.053
    while len(rows) < n:
        kcst = rng.choice([30.0, 100.0, 300.0])
        Q = float(np.exp(rng.uniform(np.log(5), np.log(220))))
        C = float(rng.uniform(0.0, 0.046))
        eta = kcst * 1e-3 * 971.0
        q = eta * Q * 1e-6 / 60 / (2 * np.pi * k0 * M * R)
        q_star = (38.67 * C + 0.51) ** 6.0
        if max(q / q_star, q_star / q) < margin:
            continue
        rows.append({"name": f"exp{len(rows):02d}", "eta_o_kcSt": kcst, "Q_mL_min": Q,
                     "C_percent": 100 * C,
                     "regime": "fracturing" if q >= q_star else "fingering"})
    return pd.DataFrame(rows)
