"""Argument types and option groups shared by the command modules (argparse only: cheap)."""

from __future__ import annotations

import argparse
import csv
from pathlib import Path
from typing import Any

from ..validation import check_input_file


def positive_int(text: str) -> int:
    """An argparse type: an integer >= 1."""
    try:
        v = int(text)
    except ValueError:
        v = 0
    if v < 1:
        msg = f"{text!r} is not an integer >= 1"
        raise argparse.ArgumentTypeError(msg)
    return v


def nonnegative_int(text: str) -> int:
    """An argparse type: an integer >= 0."""
    try:
        v = int(text)
    except ValueError:
        v = -1
    if v < 0:
        msg = f"{text!r} is not an integer >= 0"
        raise argparse.ArgumentTypeError(msg)
    return v


class _SchedulerAction(argparse.Action):
    """``--scheduler ADDR``: the command then needs dask (see ``without_dask``)."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, values)
        namespace.without_dask = False


def add_dask_options(p: argparse.ArgumentParser) -> None:
    """``--workers``, ``--scheduler`` and ``--quiet`` of the commands that run sweeps.

    Without ``--scheduler`` the command runs on local processes and needs no dask
    (``without_dask``: a real ``photoporo`` process then blocks xarray's 0.6 s import of it).
    """
    p.add_argument("--workers", type=positive_int, default=None,
                   help="local processes (default: serial, or one per CPU when the sweep is "
                        "long enough to pay for them; 1 = serial), or Dask workers with "
                        "--scheduler local")
    p.add_argument("--scheduler", default=None, metavar="ADDR", action=_SchedulerAction,
                   help="run on a Dask cluster: tcp://HOST:PORT, or 'local' for a LocalCluster")
    p.set_defaults(without_dask=True)
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def add_param_option(p: argparse.ArgumentParser) -> None:
    """``--param NAME=VALUE`` (repeatable): a change to the paper's Table 1."""
    p.add_argument("--param", action="append", metavar="NAME=VALUE",
                   help="change a parameter of the paper's Table 1, repeatable: a bare number "
                        "is SI, or give a unit: --param Q=\"50 mL/min\"")


def params_from(pairs: list[str] | None, base: Any = None):
    """Parameters from ``--param NAME=VALUE`` pairs over ``base`` (default: the paper's case)."""
    from ..parameters import Parameters, parse_value

    base = base or Parameters.paper()
    changes: dict[str, Any] = {}
    for pair in pairs or []:
        if "=" not in pair:
            msg = f"--param {pair!r} is not valid; give NAME=VALUE, e.g. --param Q=\"50 mL/min\"."
            raise ValueError(msg)
        name, text = (s.strip() for s in pair.split("=", 1))
        if name == "Q_mL_min":  # deprecated spelling: the same conversion as Q="... mL/min"
            changes["Q"] = parse_value(Parameters, "Q", f"{text} mL/min")
        else:
            changes[name] = parse_value(Parameters, name, text)
    return base.replace(**changes) if changes else base


def check_csv(path: str | Path, what: str, numeric: tuple[str, ...] = (),
              scan_values: bool = True) -> Path:
    """Refuse a CSV table a command cannot use, with one line naming the file and the flaw.

    Missing, a folder, not UTF-8, no header, a header without rows, a column named twice
    (pandas would silently rename it ``NAME.1``), or ``true``/``false`` in one of the
    ``numeric`` columns (pandas would read them as booleans, i.e. 1.0 and 0.0).
    """
    path = Path(path)
    shown = f"{what} = {str(path)!r}"
    check_input_file(path, shown, "a CSV table")
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = csv.reader(fh)
            header = next(rows, None)
            if header is None or not any(h.strip() for h in header):
                msg = f"{shown} is empty; give a CSV table with a header row and data rows."
                raise ValueError(msg)
            names = [h.strip() for h in header]
            twice = sorted({n for n in names if names.count(n) > 1})
            if twice:
                msg = (f"{shown} names the column {', '.join(map(repr, twice))} more than "
                       "once; give each column once.")
                raise ValueError(msg)
            wanted = {names.index(c): c for c in numeric if c in names}
            count = 0
            for row in rows:
                if not any(cell.strip() for cell in row):
                    continue
                count += 1
                if not scan_values:
                    break
                for i, column in wanted.items():
                    if i < len(row) and row[i].strip().lower() in ("true", "false"):
                        msg = (f"{shown}: column {column} holds {row[i].strip()!r} (row "
                               f"{count}); give a number.")
                        raise ValueError(msg)
    except UnicodeDecodeError as exc:
        msg = f"{shown} is not UTF-8 text (byte {exc.start}); give a UTF-8 CSV table."
        raise ValueError(msg) from None
    except csv.Error as exc:
        msg = f"{shown} is not a readable CSV table ({exc})."
        raise ValueError(msg) from None
    if count == 0:
        msg = f"{shown} holds a header but no data rows; give at least one row."
        raise ValueError(msg)
    return path
