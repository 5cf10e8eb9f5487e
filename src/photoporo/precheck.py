"""Moved to :mod:`photoporo.checks.plausibility`. Kept only for ``model/`` (the lead's branch),
which imports this name from here; delete once that branch imports the new path."""

from photoporo.checks.plausibility import warn_if_implausible

__all__ = ["warn_if_implausible"]
