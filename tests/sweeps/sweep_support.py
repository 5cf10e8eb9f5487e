"""Shared inputs and picklable runners for the sweep tests (not a test module)."""

from photoporo import sweeps as sw
from photoporo.parameters import ML_PER_MIN, Numerics, Parameters

BASE = Parameters.paper()
NUM = Numerics(cells=20, t_end=0.5)
VARY = {"eta_o": [29.13, 291.3], "Q": [5 * ML_PER_MIN, 50 * ML_PER_MIN, 200 * ML_PER_MIN]}
# q~ of (291.3 Pa s, 200 mL/min) is 19.6: that case raises in the runner below
FAILING = sw.DemoRunner(fail_above_q_tilde=15.0)
VOLATILE = ["wall_time_s", "from_cache"]


def stable(df, volatile=VOLATILE):
    """The table without the columns that change from run to run."""
    return df.drop(columns=[c for c in volatile if c in df.columns]).reset_index(drop=True)


def crash_runner(params, numerics):
    """A runner whose worker process dies (not an exception): tests 'failed' cases."""
    import os

    if params.eta_o > 100.0:
        os._exit(3)
    from photoporo.sweeps import demo_runner

    return demo_runner(params, numerics)


class CountingRunner:
    """A picklable runner that counts its calls in a file (one line per call)."""

    case_key = "tests.sweep_support.CountingRunner"
    delay_s = 0.0

    def __init__(self, log_path):
        self.log_path = str(log_path)

    def __call__(self, params, numerics):
        import time

        from photoporo.sweeps import demo_runner

        time.sleep(self.delay_s)

        with open(self.log_path, "a") as fh:
            fh.write(f"{params.Q!r} {params.eta_o!r}\n")
        return demo_runner(params, numerics)


class ExtraResultsRunner:
    """The demo runner with two extra results, given in non-alphabetical order."""

    case_key = "tests.sweep_support.ExtraResultsRunner"

    def __call__(self, params, numerics):
        summary = sw.demo_runner(params, numerics)[0]
        return {"zeta_extra": params.eta_o, **summary, "alpha_extra": 2.0}
