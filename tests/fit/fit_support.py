"""Synthetic traces for the fit tests: the model at known parameters plus Gaussian noise."""

import numpy as np
import pandas as pd

from photoporo import Numerics, Parameters
from photoporo.fit import model_pressure

COARSE = Numerics(cells=30, t_end=3.0)
"""A coarse grid: the fit tests compare the model with itself, so any grid will do."""


def synthetic_trace(rng, params: Parameters | None = None, *, numerics: Numerics = COARSE,
                    t_end: float = 3.0, n: int = 40, sigma_Pa: float = 1.0e3,
                    with_sigma: bool = True) -> tuple[pd.DataFrame, np.ndarray]:
    """(trace, noise-free P) at n times in (0, t_end], noise N(0, sigma_Pa^2) [Pa]."""
    params = params or Parameters.paper()
    t = np.linspace(t_end / n, t_end, n)
    P = model_pressure(params, numerics.replace(t_end=t_end, output_times=tuple(t)), t)
    data = {"time_s": t, "pressure_Pa": P + sigma_Pa * rng.standard_normal(n)}
    if with_sigma:
        data["sigma_Pa"] = np.full(n, sigma_Pa)
    return pd.DataFrame(data), P
