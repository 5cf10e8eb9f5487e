"""Typed errors and warnings of the simulator."""

from __future__ import annotations


class ConvergenceError(RuntimeError):
    """A time step failed to converge even at the smallest allowed step.

    Attributes:
        time: the time [s] at which the step started.
        residual: the last scaled residual (or step-control measure) seen.
    """

    def __init__(self, message: str, *, time: float, residual: float) -> None:
        super().__init__(message)
        self.time = time
        self.residual = residual


class ModelValidityError(RuntimeError):
    """The linear small-strain model left its range: the Biot pore volume became <= 0."""


class ModelValidityWarning(UserWarning):
    """The linear small-strain model is outside its range of validity (large strain, ...)."""
