"""Run guards: one-line errors for runs that crawl or leave the model's range, and warnings.

Every message is written here once and raised by the one step controller (:mod:`.controller`).
A run gives up (ConvergenceError) when its step falls below dt_min, when it passes its step
budget ``max_steps`` or wall-time budget ``max_wall_s``, or when it crawls: every CRAWL_WINDOW
accepted steps the mean step must be at least (t_end - t) / max_steps, the pace at which the
budget would still reach t_end. It stops (ModelValidityError) when a strain magnitude exceeds
``strain_limit`` or the Biot pore volume falls below ``pore_volume_limit``: defaults 5 and -2,
six and eight times the paper case's own excursions (0.78 and -0.26, at the drained wall).
"""

from __future__ import annotations

from ..parameters import Numerics
from .errors import ConvergenceError, ModelValidityError

CRAWL_WINDOW = 500  # accepted steps over which the mean step is compared with the crawl floor


def validity_messages(min_phi_eff: float, phi_where, max_strain: float, strain_where,
                      strain_warning: float) -> list[str]:
    """One-line messages for each way the run left the linear small-strain model's range, each
    naming the option that stays valid there (the same text in the run's warnings and summary)."""
    from .validity import with_valid_option

    msgs = []
    if min_phi_eff <= 0.0:
        msgs.append(f"the Biot pore volume phi + b eps_kk + p/M fell to {min_phi_eff:.3g} <= 0 "
                    f"(t = {phi_where[0]:.3g} s, r = {phi_where[1]:.3g} m): compaction exceeds "
                    "the pore space, outside the linear small-strain model")
    if max_strain > strain_warning:
        msgs.append(f"the largest strain magnitude is {max_strain:.3g} (t = {strain_where[0]:.3g}"
                    f" s, r = {strain_where[1]:.3g} m), above {strain_warning:g}: outside the "
                    "small-strain range of the model")
    return [with_valid_option(m) for m in msgs]


def below_dt_min(dt: float, num: Numerics) -> str:
    """The reason of a run whose step fell below ``dt_min``."""
    return f"time step {dt:.3g} s fell below dt_min = {num.dt_min:.3g} s"


def over_step_budget(num: Numerics) -> str:
    """The reason of a run that passed ``max_steps`` (accepted + rejected steps)."""
    return f"passed the step budget max_steps = {num.max_steps}"


def over_wall_time(num: Numerics) -> str:
    """The reason of a run that passed ``max_wall_s``."""
    return f"passed the wall-time budget max_wall_s = {num.max_wall_s:g} s"


def crawling(mean_step: float, floor: float) -> str:
    """The reason of a run whose mean step over a crawl window fell below the floor."""
    return (f"crawling: the mean step of the last {CRAWL_WINDOW} steps, {mean_step:.3g} s, is "
            f"below the floor (t_end - t)/max_steps = {floor:.3g} s")


def likely_cause(num: Numerics, max_strain: float, min_phi_eff: float) -> str:
    """A short guess at why a run could not go on (for the one-line error)."""
    if max_strain > 1.0:
        return (f"strain {max_strain:.3g}: the model left its range (a unit mistake in K, Q, "
                "k0 or a viscosity?)")
    if min_phi_eff < 0.0:
        return f"the Biot pore volume fell to {min_phi_eff:.3g}: the model left its range"
    if num.coupling == "sequential":
        return (f"coupling_tol = {num.coupling_tol:g} needs tiny steps (the split's error is "
                "O(dt)); use coupling='implicit' or a larger coupling_tol")
    return "the step control (dS_max, dP_rel_max) or Newton needs steps this small"


def gave_up(reason: str, num: Numerics, t: float, step: int, residual: float,
            max_strain: float, min_phi_eff: float) -> ConvergenceError:
    """One-line ConvergenceError: what happened, time, step, residual, likely cause."""
    msg = (f"gave up at t = {t:.6g} s, step {step}: {reason}; last residual {residual:.3g}; "
           f"likely cause: {likely_cause(num, max_strain, min_phi_eff)}")
    return ConvergenceError(msg, time=t, residual=residual, step=step)


def out_of_range(num: Numerics, t: float, step: int, strain: float, r_strain: float,
                 phi_eff: float, r_phi: float) -> ModelValidityError:
    """One-line ModelValidityError: the run left the model's range by a wide margin."""
    if strain > num.strain_limit:
        what = (f"strain {strain:.3g} at r = {r_strain:.4g} m exceeds strain_limit = "
                f"{num.strain_limit:g}")
    else:
        what = (f"the Biot pore volume phi + b eps_kk + p/M = {phi_eff:.4g} at r = {r_phi:.4g} m "
                f"is below pore_volume_limit = {num.pore_volume_limit:g}")
    return ModelValidityError(
        f"stopped at t = {t:.6g} s, step {step}: {what}; the linear small-strain model left "
        "its range by a wide margin (a unit mistake in K, Q, k0 or a viscosity?)")
