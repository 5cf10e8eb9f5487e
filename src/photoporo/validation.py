"""Moved to :mod:`photoporo.checks.validation`. Kept only for ``model/`` (the lead's branch),
which imports this name from here; delete once that branch imports the new path."""

from photoporo.checks.validation import PERMEABILITY_LAWS

__all__ = ["PERMEABILITY_LAWS"]
