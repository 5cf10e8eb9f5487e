"""Regenerate examples/pressure_trace.csv: the paper case's P_inj(t) plus stated Gaussian noise.

The trace is the package's own model (Parameters.paper(), Numerics() defaults: 200 cells), at
every 0.05 s from 0.05 s to 6 s, plus independent Gaussian noise of standard deviation
SIGMA_KPA = 2 kPa (numpy default_rng(SEED = 20261215)). It is a synthetic stand-in for a
measured trace: fitting it must give back the paper's M, k0 and c_sys within their intervals.

    PYTHONPATH=src python examples/make_pressure_trace.py [OUT.csv]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from photoporo import Numerics, Parameters
from photoporo.fit import model_pressure
from photoporo.io.files import write_text_atomic

SIGMA_KPA = 2.0
SEED = 20261215


def make_trace() -> str:
    params, numerics = Parameters.paper(), Numerics()
    t = np.round(np.arange(1, 121) * 0.05, 10)
    P = model_pressure(params, numerics.replace(t_end=float(t[-1]),
                                                output_times=tuple(t.tolist())), t)
    rng = np.random.default_rng(SEED)
    noisy_kPa = P / 1e3 + SIGMA_KPA * rng.standard_normal(t.size)
    lines = [
        "# Synthetic injection-pressure trace made by photoporo's own model (not a measurement):",
        "# Parameters.paper() (Table 1: M = 1.49e6 Pa, k0 = 1e-10 m^2, c_sys = 6e-8 1/Pa,",
        "# V_sys = 3e-5 m^3, ...), Numerics() defaults, plus independent Gaussian noise of",
        f"# standard deviation {SIGMA_KPA:g} kPa (numpy default_rng({SEED})).",
        "# Regenerate with: PYTHONPATH=src python examples/make_pressure_trace.py",
        "t_s,P_inj_kPa,sigma_kPa",
    ]
    lines += [f"{ti:.2f},{pi:.4f},{SIGMA_KPA:g}" for ti, pi in zip(t, noisy_kPa, strict=True)]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name(
        "pressure_trace.csv")
    write_text_atomic(out, make_trace())
    print(out)
