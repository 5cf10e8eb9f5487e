"""Typed errors and warnings of the simulator."""

from __future__ import annotations


class ConvergenceError(RuntimeError):
    """A time step failed to converge even at the smallest allowed step.

    Also raised when a run crawls: its mean step fell below the floor (t_end - t) / max_steps,
    or it passed its step or wall-time budget (``Numerics.max_steps``, ``max_wall_s``).

    Attributes:
        time: the time [s] at which the step started.
        residual: the last scaled residual (or step-control measure) seen.
        step: the number of accepted steps so far (-1 if unknown).
    """

    def __init__(self, message: str, *, time: float, residual: float, step: int = -1) -> None:
        super().__init__(message)
        self.time = time
        self.residual = residual
        self.step = step


class ModelValidityError(RuntimeError):
    """The linear small-strain model left its range.

    Either the Biot pore volume became <= 0 with ``water_storage="conservative"``, or a strain
    magnitude exceeded ``Numerics.strain_limit`` or the pore volume fell below
    ``Numerics.pore_volume_limit`` (a wide margin: usually a unit mistake in the inputs).
    """


class ModelValidityWarning(UserWarning):
    """The linear small-strain model is outside its range of validity (large strain, ...)."""
