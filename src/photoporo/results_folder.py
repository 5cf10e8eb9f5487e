"""Transactional results folders: every file of a run written aside, then swapped in whole.

A run's folder (``photoporo simulate --out DIR``) holds ``run.nc``, ``summary.json``, the
figures and ``manifest.json`` (the run id, and the size and SHA-256 of every other file). A
run never writes into ``DIR`` itself: it writes everything into a fresh sibling
``.DIR.new-<run id>``, writes the manifest last, and then swaps the folders with two renames
(``DIR -> .DIR.old-<id>``, ``.DIR.new-<id> -> DIR``) and deletes the old one. So after a crash or
a SIGKILL at any moment every file under ``DIR`` belongs to the whole old run or every file to
the whole new run, and files of an earlier run (figures before a ``--no-figures`` rerun) never
survive beside a new one. A kill between the two renames leaves no ``DIR`` but two complete
siblings; :func:`recover` (run by every writer and reader) then finishes the swap, and removes
the leftovers of killed runs (unfinished ``.new-*``, undeleted ``.old-*``, ``*.part`` files).

A lock (:mod:`filelock`, ``.DIR.lock`` beside the folder; released by the operating system
when its process dies) refuses a second writer while a run uses the folder. A folder holding
files no photoporo run wrote is never replaced (they would be deleted with it).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import shutil
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from . import __version__
from .files import exclusive_lock

MANIFEST = "manifest.json"
FORMAT = "photoporo-results-folder/1"
#: files a run folder may hold that predate manifests (accepted as an earlier run's)
_RUN_FILE = re.compile(r"^(run\.nc|summary\.json|manifest\.json|fig[^/]*\.png|\..*\.part)$")


#: the longest file name of common file systems (ext4, APFS, NTFS) [bytes]
NAME_MAX = 255
_ID_CHARS = 32  # a uuid4 in hex


def _stem(folder: Path) -> str:
    """The part of the folder's name its hidden siblings carry (shortened to fit NAME_MAX).

    ``.NAME.new-<32 hex>`` is 39 bytes longer than NAME: a long legal name (250 bytes) keeps
    its first bytes and a hash of the whole name, so siblings stay unique and under 255 bytes.
    """
    name = folder.name
    room = NAME_MAX - len(".") - len(".new-") - _ID_CHARS
    if len(name.encode()) <= room:
        return name
    digest = hashlib.sha256(name.encode()).hexdigest()[:12]
    head = name.encode()[:room - 13].decode("utf-8", "ignore")
    return f"{head}~{digest}"


def _siblings(folder: Path, kind: str) -> list[Path]:
    return sorted(folder.parent.glob(f".{glob_escape(_stem(folder))}.{kind}-*"))


def glob_escape(text: str) -> str:
    """``text`` with the glob metacharacters * ? [ quoted (a folder named ``run[1]``)."""
    import glob

    return glob.escape(text)


def _lock_path(folder: Path) -> Path:
    return folder.parent / f".{_stem(folder)}.lock"


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def file_digest(path: Path) -> str:
    """The SHA-256 of a file, as hex."""
    with open(path, "rb") as fh:
        return hashlib.file_digest(fh, "sha256").hexdigest()


def read_manifest(folder: str | Path) -> dict[str, Any] | None:
    """The manifest of a results folder, or None for a folder without one."""
    path = Path(folder) / MANIFEST
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        msg = f"{path} is not a photoporo manifest ({type(exc).__name__}); rerun the case."
        raise ValueError(msg) from None
    if isinstance(data, dict) and "format" in data and data["format"] != FORMAT:
        return None  # another kind of manifest (a sweep's): not a run folder
    if not isinstance(data, dict) or not isinstance(data.get("files"), dict) or not isinstance(
            data.get("run_id"), str):
        msg = f"{path} is not a photoporo manifest (format {FORMAT}); rerun the case."
        raise ValueError(msg)
    return data


def verify(folder: str | Path, names: tuple[str, ...] | None = None) -> str | None:
    """Check the files of a results folder against its manifest; return the run id.

    ``names`` restricts the check to those files (each must be in the manifest). A folder
    without a manifest (written before manifests, or not by ``simulate``) returns None. Raises
    ValueError naming the first file that is missing or differs from the run of the manifest.
    """
    folder = Path(folder)
    manifest = read_manifest(folder)
    if manifest is None:
        return None
    files = manifest["files"]
    for name in names if names is not None else tuple(files):
        entry = files.get(name)
        path = folder / name
        if entry is None:
            msg = (f"{path} is not listed in {folder / MANIFEST} (run {manifest['run_id']}): "
                   "it does not belong to that run; rerun the case.")
            raise ValueError(msg)
        if not path.is_file():
            msg = (f"{path} of run {manifest['run_id']} is missing; the folder is incomplete, "
                   "rerun the case.")
            raise ValueError(msg)
        if path.stat().st_size != entry["bytes"] or file_digest(path) != entry["sha256"]:
            msg = (f"{path} differs from the file of run {manifest['run_id']} in "
                   f"{folder / MANIFEST} (checksum); the folder mixes runs, rerun the case.")
            raise ValueError(msg)
    return str(manifest["run_id"])


def read_manifest_or_none(folder: Path) -> dict[str, Any] | None:
    """The manifest of ``folder``, or None when it has none or it cannot be read."""
    try:
        return read_manifest(folder)
    except (ValueError, OSError):
        return None


def _complete(stage: Path) -> bool:
    try:
        return verify(stage) is not None
    except (ValueError, OSError):
        return False


def recover(folder: str | Path) -> None:
    """Finish or undo what a killed run left beside ``folder`` (call it holding the lock).

    No folder but a complete ``.new-<id>`` with its ``.old-<id>``: the kill fell between the two
    renames of a swap, so the swap is finished. Everything else left over (unfinished
    ``.new-*``, undeleted ``.old-*``, ``*.part`` files inside the folder) is removed.
    """
    folder = Path(folder)
    if not folder.parent.is_dir():
        return
    if not folder.exists():
        for new in _siblings(folder, "new"):
            run_id = new.name.rsplit("-", 1)[1]
            old = folder.parent / f".{_stem(folder)}.old-{run_id}"
            if not old.is_dir():
                continue
            # the kill fell between the two renames: finish the swap if the new run is whole,
            # else undo it (a stage is complete before the first rename, so an incomplete
            # one was damaged afterwards: the old run is the only whole one left)
            if _complete(new):
                os.rename(new, folder)
            elif _complete(old) or read_manifest_or_none(old) is None:
                os.rename(old, folder)
            else:
                continue
            _fsync_dir(folder.parent)
            break
    for leftover in _siblings(folder, "new") + _siblings(folder, "old"):
        shutil.rmtree(leftover, ignore_errors=True)
    if folder.is_dir():
        for part in folder.glob(".*.part"):
            with contextlib.suppress(OSError):
                part.unlink()


class FolderTransaction:
    """One run's write into a results folder: files go into :attr:`stage`, then swap whole.

    Use :func:`transaction`; add files with ordinary writers under :attr:`stage`.
    """

    def __init__(self, folder: Path, run_id: str) -> None:
        self.folder = folder
        self.run_id = run_id
        self.stage = folder.parent / f".{_stem(folder)}.new-{run_id}"

    def _write_manifest(self, extra: dict[str, Any]) -> None:
        files = {}
        for path in sorted(self.stage.rglob("*")):
            if path.is_file() and path.name != MANIFEST:
                name = path.relative_to(self.stage).as_posix()
                files[name] = {"bytes": path.stat().st_size, "sha256": file_digest(path)}
        manifest = {"format": FORMAT, "run_id": self.run_id, "photoporo_version": __version__,
                    **extra, "files": files}
        path = self.stage / MANIFEST
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(json.dumps(manifest, indent=2, sort_keys=True, allow_nan=False) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        _fsync_dir(self.stage)

    def commit(self, extra: dict[str, Any] | None = None) -> None:
        """Write the manifest and swap the stage in place of the folder."""
        self._write_manifest(extra or {})
        old = None
        if self.folder.exists():
            old = self.folder.parent / f".{_stem(self.folder)}.old-{self.run_id}"
            os.rename(self.folder, old)
        os.rename(self.stage, self.folder)
        _fsync_dir(self.folder.parent)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)


def check_replaceable(folder: Path, what: str = "--out") -> None:
    """Refuse a path that is a file, or a folder holding files no photoporo run wrote."""
    if folder.exists() and not folder.is_dir():
        msg = f"{what} = {str(folder)!r} is a file; give a folder (new, or an earlier run's)."
        raise ValueError(msg)
    if not folder.is_dir():
        return
    manifest = read_manifest(folder)
    listed = set(manifest["files"]) | {MANIFEST} if manifest else set()
    foreign = sorted(p.name for p in folder.iterdir()
                     if p.name not in listed and not (manifest is None and p.is_file()
                                                      and _RUN_FILE.match(p.name)))
    if foreign:
        shown = ", ".join(repr(n) for n in foreign[:3]) + (", ..." if len(foreign) > 3 else "")
        msg = (f"{what} = {str(folder)!r} holds files no photoporo run wrote ({shown}); a new "
               "run replaces the whole folder: move them, or give a new folder.")
        raise ValueError(msg)


@contextlib.contextmanager
def transaction(folder: str | Path, what: str = "--out") -> Iterator[FolderTransaction]:
    """Lock ``folder``, recover it, and yield a transaction committed when the block ends.

    An exception in the block removes the stage and leaves the folder as it was. A second
    writer while the lock is held gets a one-line ValueError.
    """
    given = Path(folder)
    check_replaceable(given, what)
    folder = given.resolve()  # a symlink: the folder it names is the one replaced
    cwd = Path.cwd()
    if folder == cwd or folder in cwd.parents:
        msg = (f"{what} = {str(given)!r} is the current folder or holds it; a run replaces its "
               "whole folder: give a subfolder, e.g. results/run1.")
        raise ValueError(msg)
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        in_use = (f"{what} = {str(given)!r} is in use by another photoporo run; wait for it "
                  "to finish or give another folder.")
        with exclusive_lock(_lock_path(folder), in_use):
            recover(folder)
            check_replaceable(given, what)
            txn = FolderTransaction(folder, uuid.uuid4().hex)
            os.mkdir(txn.stage)
            try:
                yield txn
                txn.commit()
            finally:
                if txn.stage.exists():
                    shutil.rmtree(txn.stage, ignore_errors=True)
    except OSError as exc:
        raise FolderWriteError(what, given, exc.strerror or str(exc), exc.errno) from exc
    except RuntimeError as exc:  # netCDF4's errors (e.g. "NetCDF: HDF error" on a full disk)
        if type(exc) is not RuntimeError or "NetCDF" not in str(exc):
            raise
        raise FolderWriteError(what, given, f"{exc}; is the disk full or read-only?",
                               None) from exc


class FolderWriteError(OSError):
    """Writing a results folder failed in the operating system (full, read-only, ...)."""

    def __init__(self, what: str, folder: Path, reason: str, errno: int | None) -> None:
        super().__init__(errno, reason, str(folder))
        self.message = (f"cannot write {what} = {str(folder)!r}: {reason}; the folder is as it "
                        "was before this run.")

    def __str__(self) -> str:
        return self.message


def prepare_to_read(folder: str | Path) -> None:
    """Before reading a results folder: what :func:`recover` does, if no run holds the lock.

    A swap a killed run left half done is finished, and the staging folders and ``*.part``
    files of killed runs are removed (every reader recovers, like every writer). Takes the
    folder's lock without waiting; if a run holds it, reads what is there.
    """
    folder = Path(folder).resolve()
    leftovers = _siblings(folder, "new") + _siblings(folder, "old")
    if folder.is_dir():
        leftovers += list(folder.glob(".*.part"))
    if not leftovers:
        return
    try:
        with exclusive_lock(_lock_path(folder), "in use"):
            recover(folder)
    except (ValueError, OSError):
        pass
