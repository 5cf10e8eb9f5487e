"""The paper's published numbers for its Table 1 case, shown beside the model's (summary, README).

Meng, Li & Juanes, Soft Matter: the model's breakthrough at t = 2.6 s ("Modeling results"), about
1.2 s earlier than the experiment's; the hoop-stress law sigma'_t,max / K = 0.73 q~^0.17 of
Fig. 9b. docs/reproduction.md compares them with this package's converged values.
"""

from __future__ import annotations

from typing import Any

BREAKTHROUGH_MODEL_S = 2.6
"""The paper's model breakthrough time for Table 1's case [s]."""
BREAKTHROUGH_EXPERIMENT_S = 3.8
"""The experiment's breakthrough [s]: the paper's model is "faster ... by around 1.2 s"."""


def paper_values(params: Any) -> dict[str, float] | None:
    """The paper's values for ``params`` if it is Table 1's case exactly, else None.

    Returns:
        ``breakthrough_time_s`` (the paper's model), ``breakthrough_experiment_s``,
        ``max_hoop_effective_stress_over_K`` (0.73 q~^0.17 at this q~, Fig. 9b's law).
    """
    from photoporo.parameters import Parameters
    from photoporo.phase.laws import PAPER_POWER_A, PAPER_POWER_B

    if params != Parameters.paper():
        return None
    return {
        "breakthrough_time_s": BREAKTHROUGH_MODEL_S,
        "breakthrough_experiment_s": BREAKTHROUGH_EXPERIMENT_S,
        "max_hoop_effective_stress_over_K": PAPER_POWER_A * params.q_tilde**PAPER_POWER_B,
    }
