"""Coverage of the fit's 95 % intervals over 100 noisy realisations (slow)."""

import sys
from pathlib import Path

import numpy as np
import pytest

from photoporo import Numerics, Parameters
from photoporo.fit import fit_trace, model_pressure

sys.path.insert(0, str(Path(__file__).parent))

GRID = Numerics(cells=20, t_end=2.5)  # coarse: the model is compared with itself


@pytest.mark.slow
def test_95_percent_intervals_cover_the_truth_90_to_99_percent_of_the_time():
    """100 traces (25 samples to 2.5 s, through the breakthrough; noise 2 kPa, stated in a
    sigma column); the truth must be inside each parameter's 95 % interval in 90 to 99 of
    them. For exact intervals the count is Binomial(100, 0.95): P(< 90) = 1.1 %,
    P(100) = 0.6 %; z instead of t changes little at 22 dof, but a covariance off by a factor
    1.5 in variance would bring the coverage to 88 %, and one not divided right to 99.9 %.
    """
    truth = Parameters.paper()
    free = ("M", "k0", "c_sys")
    t = np.linspace(0.1, 2.5, 25)
    P = model_pressure(truth, GRID.replace(output_times=tuple(t)), t)
    rng = np.random.default_rng(7)
    theta = np.array([getattr(truth, n) for n in free])
    covered = np.zeros(len(free), dtype=int)
    import pandas as pd

    for _ in range(100):
        trace = pd.DataFrame({"time_s": t, "pressure_Pa": P + 2e3 * rng.standard_normal(t.size),
                              "sigma_Pa": np.full(t.size, 2e3)})
        res = fit_trace(trace, truth, GRID, free=free)
        lo, hi = res.interval(0.95)
        covered += (lo <= theta) & (theta <= hi)
    assert np.all((90 <= covered) & (covered <= 99)), covered
