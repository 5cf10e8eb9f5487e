"""Argument types and option groups shared by the command modules (argparse only: cheap)."""

from __future__ import annotations

import argparse
import csv
from pathlib import Path
from typing import Any

from photoporo.checks.validation import check_input_file


def positive_int(text: str) -> int:
    """An argparse type: an integer >= 1."""
    try:
        v = int(text) if len(text) < 20 else 0
    except ValueError:
        v = 0
    if v < 1:
        msg = f"{text!r} is not an integer >= 1"
        raise argparse.ArgumentTypeError(msg)
    return v


def nonnegative_int(text: str) -> int:
    """An argparse type: an integer >= 0."""
    try:
        v = int(text) if len(text) < 20 else -1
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


SET_HELP = ("set a parameter or numerical setting, repeatable: a bare number is SI, or give a "
            "unit: --set Q=\"100 mL/min\" --set K=\"200 kPa\"")

#: dedicated flags that set a numerical setting: attribute of the parsed args -> field
SETTING_FLAGS = {"cells": "cells", "t_end": "t_end", "max_wall_s": "max_wall_s"}


def add_set_option(p: argparse.ArgumentParser) -> None:
    """``--set NAME=VALUE`` (repeatable) of every command that builds a case."""
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help=SET_HELP)


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def case_from_args(args: argparse.Namespace):
    """Parameters and Numerics from --config, then --set, then --cells / --t-end / --max-wall-s.

    One shared reading for ``simulate`` and ``fit``. A setting given twice (two ``--set`` of one
    name, or ``--set t_end=...`` beside ``--t-end``) with different values is refused, naming
    both: the later one would otherwise silently win, unchecked.
    """
    from photoporo.io.casefile import load_toml

    from ..dataclass_fields import parse_value
    from ..parameters import Numerics, Parameters
    from ..units import with_hint

    params, numerics = (load_toml(args.config) if getattr(args, "config", None) else
                        (Parameters.paper(), Numerics()))
    p_names = list(Parameters.__dataclass_fields__)
    n_names = list(Numerics.__dataclass_fields__)
    given: dict[str, tuple[str, str, Any]] = {}  # name -> (how it was given, text, value)
    for item in getattr(args, "set", None) or []:
        if "=" not in item:
            msg = f"--set {item!r} is not of the form NAME=VALUE, e.g. --set Q=\"50 mL/min\"."
            raise ValueError(msg)
        name, text = (s.strip() for s in item.split("=", 1))
        if name in p_names:
            value = parse_value(Parameters, name, text)
        elif name in n_names:
            value = parse_value(Numerics, name, text)
        else:
            msg = (f"unknown name {name} in --set; valid names are "
                   f"{', '.join(sorted(p_names))} (parameters) and "
                   f"{', '.join(sorted(n_names))} (numerics).")
            raise ValueError(with_hint(msg, [name], [*p_names, *n_names]))
        _once(given, name, f"--set {name}={text}", value)
    for attr, name in SETTING_FLAGS.items():
        value = getattr(args, attr, None)
        if value is not None:
            _once(given, name, f"{_flag(attr)} {value}", value)
    p_changes = {k: v[2] for k, v in given.items() if k in p_names}
    n_changes = {k: v[2] for k, v in given.items() if k in n_names}
    return params.replace(**p_changes), numerics.replace(**n_changes)


def _once(given: dict, name: str, how: str, value: Any) -> None:
    """Record ``name = value``; refuse a second, different value of the same setting."""
    if name in given and given[name][2] != value:
        msg = (f"{name} is given twice with different values ({given[name][0]} and {how}); "
               "give it once.")
        raise ValueError(msg)
    given[name] = (how, "", value)


def add_param_option(p: argparse.ArgumentParser) -> None:
    """``--param NAME=VALUE`` (repeatable): a change to the paper's Table 1."""
    p.add_argument("--param", action="append", metavar="NAME=VALUE",
                   help="change a parameter of the paper's Table 1, repeatable: a bare number "
                        "is SI, or give a unit: --param Q=\"50 mL/min\"")


def params_from(pairs: list[str] | None, base: Any = None):
    """Parameters from ``--param NAME=VALUE`` pairs over ``base`` (default: the paper's case).

    A parameter given twice with different values is refused (see :func:`case_from_args`).
    """
    from ..dataclass_fields import parse_value
    from ..parameters import Parameters

    base = base or Parameters.paper()
    changes: dict[str, Any] = {}
    given: dict[str, tuple[str, str, Any]] = {}
    for pair in pairs or []:
        if "=" not in pair:
            msg = f"--param {pair!r} is not valid; give NAME=VALUE, e.g. --param Q=\"50 mL/min\"."
            raise ValueError(msg)
        name, text = (s.strip() for s in pair.split("=", 1))
        if name == "Q_mL_min":  # deprecated spelling: the same conversion as Q="... mL/min"
            name, value = "Q", parse_value(Parameters, "Q", f"{text} mL/min")
        else:
            value = parse_value(Parameters, name, text)
        _once(given, name, f"--param {pair.strip()}", value)
        changes[name] = value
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


def run_file_argument(text: str, what: str = "run") -> Path:
    """The run.nc a command reads: the file itself, or a results folder holding ``run.nc``."""
    path = Path(text)
    if path.is_dir() and (path / "run.nc").is_file():
        return path / "run.nc"
    if path.is_dir():
        msg = (f"{what} = {text!r} is a folder without run.nc; give a model run.nc or the "
               "folder photoporo simulate --out wrote.")
        raise ValueError(msg)
    if not path.exists():
        msg = f"{what} = {text!r} does not exist; give a model run.nc or its results folder."
        raise ValueError(msg)
    return path


def output_folder(text: str | Path, what: str = "--out") -> Path:
    """The output folder of a command: refused at once if it is a file (or under one).

    Every command checks its ``--out`` here, before any work, so that the mistake gets the
    same one line and exit code 2 everywhere (``plot``, ``fit``, ``analyze``, ...).
    """
    path = Path(text)
    for p in (path, *path.parents):
        if p.exists() and not p.is_dir():
            where = "is a file" if p == path else f"is under the file {str(p)!r}"
            msg = f"{what} = {str(text)!r} {where}; give a folder (new, or an earlier one)."
            raise ValueError(msg)
        if p.exists():
            break
    return path
