"""Atomic file output: write to a temporary name in the same folder, then rename.

A crash or a SIGKILL never leaves half a file under the final name.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success, rename it onto ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        with open(tmp_path, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def write_atomic(path: str | Path, writer: Callable[[Path], Any]) -> Path:
    """Call ``writer(tmp_path)`` and move the result onto ``path`` atomically."""
    with atomic_path(path) as tmp:
        writer(tmp)
    return Path(path)


def write_text_atomic(path: str | Path, text: str) -> Path:
    return write_atomic(path, lambda p: p.write_text(text))


def write_json_atomic(path: str | Path, data: Any) -> Path:
    return write_text_atomic(path, json.dumps(data, indent=2, sort_keys=True, default=float) + "\n")


def write_netcdf_atomic(ds, path: str | Path) -> Path:
    """Write an xarray Dataset to netCDF atomically."""
    return write_atomic(path, lambda p: ds.to_netcdf(p))


def write_csv_atomic(df, path: str | Path, **kwargs: Any) -> Path:
    """Write a pandas DataFrame to CSV atomically."""
    kwargs.setdefault("index", False)
    return write_atomic(path, lambda p: df.to_csv(p, **kwargs))


def save_figure_atomic(fig, path: str | Path, **kwargs: Any) -> Path:
    """Save a matplotlib figure atomically (format from the final suffix)."""
    fmt = Path(path).suffix.lstrip(".") or "png"
    kwargs.setdefault("dpi", 150)
    kwargs.setdefault("bbox_inches", "tight")
    return write_atomic(path, lambda p: fig.savefig(p, format=fmt, **kwargs))
