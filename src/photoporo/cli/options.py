"""Argument types and option groups shared by the command modules (argparse only: cheap)."""

from __future__ import annotations

import argparse
from typing import Any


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


def add_dask_options(p: argparse.ArgumentParser) -> None:
    """``--workers``, ``--scheduler`` and ``--quiet`` of the commands that run sweeps."""
    p.add_argument("--workers", type=positive_int, default=None,
                   help="local processes (default: the CPUs available; 1 = serial), or Dask "
                        "workers with --scheduler local")
    p.add_argument("--scheduler", default=None, metavar="ADDR",
                   help="run on a Dask cluster: tcp://HOST:PORT, or 'local' for a LocalCluster")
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
