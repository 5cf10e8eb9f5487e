"""Moved to :mod:`photoporo.io.files`. Kept only for ``experiment/`` (another engineer's
branch), which imports these names from here; delete once that branch imports the new path."""

from photoporo.io.files import atomic_path, write_atomic, write_csv_atomic, write_json_atomic

__all__ = ["atomic_path", "write_atomic", "write_csv_atomic", "write_json_atomic"]
