"""Photoporomechanics on the command line: simulate injections, analyse experiments, map regimes.

This package holds the parser, :func:`main`, :func:`run_command` and the error policy; each
command group lives in its own thin module (parse, call the API, report): ``simulate.py``
(simulate, params, plot), ``sweep.py``, ``phase.py`` (phase-diagram ...), ``experiment.py``
(analyze, calibrate, compare) and ``fit.py`` (fit). Registering the commands imports nothing
heavy: each command imports what it needs (xarray, matplotlib, scipy, the experiment package)
when it runs.

Error policy of :func:`main` (a traceback only with ``--debug``; warnings are printed as one
line each, and not at all when the command fails):

- exit 2, one line: bad input (:class:`ValueError`, argparse errors);
- exit 1, one line: runtime failures (no convergence, the model leaving its range, the operating
  system refusing a file: disk full, read-only, a folder where a file was expected, netCDF/HDF5
  errors) and anything unexpected;
- exit 130: interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings
from pathlib import Path

from .. import __version__

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130

#: the command-group modules, in the order of ``photoporo --help``
COMMAND_MODULES = ("simulate", "sweep", "phase", "experiment", "fit")


class UsageError(ValueError):
    """Bad input found by a command (exit code 2); a ValueError, so the API raises the same."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit code 2, no usage dump
        print(f"photoporo: error: {one_line(message)}", file=sys.stderr)
        raise SystemExit(EXIT_USAGE)


def one_line(text: object) -> str:
    """``text`` as one printable line: trailing whitespace stripped, control characters escaped.

    A newline inside a message (from a name a user typed, or a library's multi-line message)
    becomes the two characters ``\\n``, so stderr holds exactly one line per failure.
    """
    s = str(text).strip()
    out = []
    for ch in s:
        if ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append(" ")
        elif ord(ch) < 32 or ord(ch) == 127 or 0x80 <= ord(ch) < 0xA0:
            out.append(f"\\x{ord(ch):02x}")
        else:
            out.append(ch)
    return "".join(out)


def build_parser() -> argparse.ArgumentParser:
    """The ``photoporo`` parser with every command group registered (cheap: no heavy imports)."""
    parser = _Parser(prog="photoporo", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"photoporo {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the Python traceback of a failure (anywhere on the line)")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").add_commands(sub)
    return parser


def _split_debug(argv: list[str]) -> tuple[list[str], bool]:
    """Remove ``--debug`` wherever it stands (before or after the command)."""
    if "--" in argv:
        cut = argv.index("--")
        head, tail = argv[:cut], argv[cut:]
    else:
        head, tail = argv, []
    debug = "--debug" in head
    return [a for a in head if a != "--debug"] + tail, debug


def run_command(argv: list[str]) -> int:
    """Parse ``argv`` and run the command without the error policy of :func:`main`.

    Bad input propagates as ValueError (for tests and for embedding the CLI in scripts).
    """
    argv, _ = _split_debug(list(argv))
    args = build_parser().parse_args(argv)
    return _call(args)


def _call(args: argparse.Namespace) -> int:
    """Run the parsed command; with ``--quiet`` also without the numba compile note (in the
    command's worker processes too: ``PHOTOPORO_QUIET=1`` while it runs)."""
    if not getattr(args, "quiet", False):
        return int(args.func(args) or 0)
    before = os.environ.get("PHOTOPORO_QUIET")
    os.environ["PHOTOPORO_QUIET"] = "1"
    try:
        return int(args.func(args) or 0)
    finally:
        if before is None:
            os.environ.pop("PHOTOPORO_QUIET", None)
        else:
            os.environ["PHOTOPORO_QUIET"] = before


def failure_message(exc: BaseException) -> tuple[int, str]:
    """The exit code and the one-line message of a failure, by the error policy above."""
    if isinstance(exc, UnicodeDecodeError):  # a ValueError whose text names no file
        return EXIT_USAGE, (f"cannot decode the input as UTF-8 ({exc.reason} at byte "
                            f"{exc.start}); give a UTF-8 text file.")
    if isinstance(exc, ValueError):
        return EXIT_USAGE, str(exc)
    if isinstance(exc, OSError):
        return EXIT_FAILURE, os_error_message(exc)
    if isinstance(exc, MemoryError):
        return EXIT_FAILURE, "out of memory; use fewer cells or output times."
    from ..model.errors import ConvergenceError, ModelValidityError

    if isinstance(exc, ConvergenceError | ModelValidityError):
        return EXIT_FAILURE, str(exc)
    if isinstance(exc, RecursionError):  # a file nested thousands of levels deep
        return EXIT_USAGE, ("the input nests its tables, arrays or objects too deeply to read; "
                            "give a flat file (see the command's --help).")
    if type(exc) is RuntimeError and str(exc).startswith("Symlink loop from"):
        where = str(exc).removeprefix("Symlink loop from").strip()  # pathlib's resolve()
        return EXIT_USAGE, (f"the path {where} is a loop of symbolic links; give a real file "
                            "or folder.")
    if isinstance(exc, RuntimeError):  # netCDF4/HDF5 errors and friends
        return EXIT_FAILURE, f"{exc} ({type(exc).__name__})"
    return EXIT_FAILURE, (f"internal error {type(exc).__name__}: {exc} (run again with --debug "
                          "for the traceback and please report it)")


def os_error_message(exc: OSError) -> str:
    """One line for an operating-system error: what failed, on which path, and why."""
    from ..results_folder import FolderWriteError

    if isinstance(exc, FolderWriteError):
        return str(exc)
    reason = exc.strerror or str(exc) or type(exc).__name__
    if exc.filename is not None:
        where = f" {exc.filename!s}"
        if getattr(exc, "filename2", None):
            where += f" -> {exc.filename2!s}"
        return f"cannot use{where}: {reason} ({type(exc).__name__})."
    return f"{reason} ({type(exc).__name__})."


def _hide_dask() -> None:
    """Make ``import dask`` fail in this process (Python's documented ``sys.modules`` block).

    xarray imports dask.array and distributed (about 0.6 s of CPU) whenever dask is installed,
    to recognise dask arrays and pick a scheduler for ``to_netcdf``; the model commands have no
    dask arrays. Only :func:`main` of a real ``photoporo`` process does this (``argv`` from
    ``sys.argv``), never an embedding one, which may use dask after the command.
    """
    for name in ("dask", "distributed"):
        if name not in sys.modules:
            sys.modules[name] = None  # type: ignore[assignment]


def main(argv: list[str] | None = None) -> int:
    """Run ``photoporo ARGS``; return the exit code (0 ok, 1 failure, 2 bad input, 130)."""
    whole_process = argv is None
    argv, debug = _split_debug(list(sys.argv[1:] if argv is None else argv))
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error already printed
        return int(exc.code or 0)
    if whole_process and getattr(args, "without_dask", False):
        _hide_dask()
    if whole_process:  # the backend is chosen here only: figures are files, never windows
        os.environ.setdefault("MPLBACKEND", "Agg")
    if debug:
        return _call(args)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        try:
            code = _call(args)
        except KeyboardInterrupt:
            print("photoporo: interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        except Exception as exc:
            code, message = failure_message(exc)
            # the failure is the one line; warnings on the way to it are not printed
            print(f"photoporo: error: {one_line(message)}", file=sys.stderr)
            return code
    _print_warnings(caught)
    return code


def _print_warnings(caught: list[warnings.WarningMessage]) -> None:
    """Each distinct warning as one line (Python prints two: the message and a source line)."""
    seen = set()
    for w in caught:
        text = one_line(w.message)
        if issubclass(w.category, RuntimeWarning):  # numpy's: say where, it is not ours
            text = f"{text} (RuntimeWarning at {Path(w.filename).name}:{w.lineno})"
        if text not in seen:
            seen.add(text)
            print(f"photoporo: warning: {text}", file=sys.stderr)
