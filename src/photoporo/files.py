"""Atomic file output: write to a temporary name in the same folder, then rename.

A crash or a SIGKILL never leaves half a file under the final name. Files get the permissions
the user's umask gives any new file (0644 for the usual 022), as ``open()`` would. JSON is
strict (RFC 8259): a value that is not a finite number (NaN, infinity) is written as ``null``,
never as a bare ``NaN`` or ``Infinity`` token; writers that know what such a value means say so
with ``null_means``.
"""

from __future__ import annotations

import json
import math
import os
import secrets
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np


@contextmanager
def exclusive_lock(lock_path: str | Path, in_use: str) -> Iterator[None]:
    """Hold the file lock ``lock_path`` or refuse at once; the lock file is removed at the end.

    POSIX: ``flock`` on the file, which the operating system releases when the process dies.
    The file is unlinked while still locked, when the block ends whatever its outcome; a
    process that opened it just before then locks an unlinked file, sees that the path no
    longer names it, and retries on a fresh file. Elsewhere (Windows): :mod:`filelock`.

    Args:
        lock_path: the lock file [path].
        in_use: the one-line message of the ValueError raised when another process holds it.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        fcntl = None
    if fcntl is None:  # pragma: no cover - Windows
        from filelock import FileLock, Timeout

        lock = FileLock(lock_path, timeout=0)
        try:
            lock.acquire()
        except Timeout:
            raise ValueError(in_use) from None
        try:
            yield
        finally:
            lock.release()
        return
    path = os.fspath(lock_path)
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise ValueError(in_use) from None
        held = os.fstat(fd)
        try:
            now = os.stat(path)
        except FileNotFoundError:
            now = None
        if now is not None and (now.st_ino, now.st_dev) == (held.st_ino, held.st_dev):
            break
        os.close(fd)  # locked a file its holder had already unlinked: try the new one
    try:
        yield
    finally:
        try:
            os.unlink(path)
        except OSError:
            pass
        os.close(fd)


STAGE_PREFIX = ".photoporo-stage-"


@contextmanager
def staged_outputs(out_dir: str | Path) -> Iterator[Path]:
    """Yield a hidden folder inside ``out_dir`` to write a command's outputs into, as one set.

    When the block ends without an exception, every file written under the stage is moved onto
    its name under ``out_dir`` (``os.replace``, each atomic) and the stage is removed; when it
    raises, the stage is removed and ``out_dir`` holds none of the new files (a refused table or
    a full disk leaves nothing behind). Stages that a killed command left are removed first.
    An operating-system error that names no file (a full disk inside a library) is raised
    again naming ``out_dir``.

    Args:
        out_dir: the output folder [path]; created if missing.
    """
    import shutil

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for old in out.glob(STAGE_PREFIX + "*"):
        if old.is_dir() and not old.is_symlink():
            shutil.rmtree(old, ignore_errors=True)
    stage = out / f"{STAGE_PREFIX}{secrets.token_hex(6)}"
    os.mkdir(stage)
    try:
        try:
            yield stage
            for src in sorted(stage.rglob("*")):
                if src.is_file():
                    dest = out / src.relative_to(stage)
                    dest.parent.mkdir(parents=True, exist_ok=True)
                    os.replace(src, dest)
        except OSError as exc:
            if exc.filename is None:
                raise OSError(exc.errno, exc.strerror or str(exc), str(out)) from exc
            raise
    finally:
        shutil.rmtree(stage, ignore_errors=True)


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success, rename it onto ``path``.

    The temporary file is created empty with mode 0666 filtered by the umask (``mkstemp``'s
    0600 would survive the rename).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    while True:
        tmp_path = path.parent / f".{path.name}.{secrets.token_hex(4)}.part"
        try:
            fd = os.open(tmp_path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        break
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
    """Write UTF-8 text atomically."""
    return write_atomic(path, lambda p: p.write_text(text, encoding="utf-8"))


def _strict(value: Any, found: list[bool]) -> Any:
    """``value`` with every non-finite float replaced by None (``found`` set if any was)."""
    if isinstance(value, dict):
        return {k: _strict(v, found) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_strict(v, found) for v in value]
    if isinstance(value, np.ndarray):
        return _strict(value.tolist(), found)
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        found[:] = [True]
        return None
    return value


def strict_json(data: Any, null_means: str | dict[str, str] | None = None) -> str:
    """JSON text of ``data`` with no NaN or Infinity token (see the module docstring).

    ``null_means``: for a dict ``data``, what a null stands for, either one sentence for every
    null or a mapping from top-level key to sentence; stored under ``"null_means"`` (only the
    keys that are null) when any value had to be replaced.
    """
    found: list[bool] = []
    clean = _strict(data, found)
    if found and null_means is not None and isinstance(clean, dict):
        if isinstance(null_means, str):
            clean["null_means"] = null_means
        else:
            notes = {k: v for k, v in null_means.items() if k in clean and clean[k] is None}
            if notes:
                clean["null_means"] = notes
    return json.dumps(clean, indent=2, sort_keys=True, allow_nan=False,
                      default=_json_default) + "\n"


def _json_default(value: Any) -> Any:
    if isinstance(value, Path):
        return str(value)
    return float(value)


def write_json_atomic(path: str | Path, data: Any,
                      null_means: str | dict[str, str] | None = None) -> Path:
    """Write strict JSON atomically (:func:`strict_json`)."""
    return write_text_atomic(path, strict_json(data, null_means))


def write_netcdf_atomic(ds, path: str | Path) -> Path:
    """Write an xarray Dataset to netCDF atomically."""
    encoding = {name: {"_FillValue": None} for name in ds.coords}  # CF: no fill on coordinates
    return write_atomic(path, lambda p: ds.to_netcdf(p, encoding=encoding))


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
