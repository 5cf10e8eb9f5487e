"""Command ``photoporo sweep``: run the cases of a sweep TOML file into a resumable folder.

Thin: parse, call :func:`photoporo.sweeps.sweep`, report. The sweep machinery (pandas, dask) is
imported inside the command.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from .options import add_dask_options


def add_commands(subparsers) -> None:
    """Add ``sweep`` to the subparsers of ``photoporo``."""
    p = subparsers.add_parser("sweep", help="run a parameter sweep from a TOML file",
                              description="Run the simulator over the cases of a sweep TOML "
                                          "file; resumable: finished cases in --out are kept.")
    p.add_argument("--config", required=True, help="sweep TOML file (see docs/sweeps.md)")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--keep-datasets", action="store_true",
                   help="also write each run's netCDF Dataset")
    p.add_argument("--retry-errors", action="store_true",
                   help="recompute finished cases whose run raised an error")
    add_dask_options(p)
    p.set_defaults(func=cmd_sweep)


def cmd_sweep(args: argparse.Namespace) -> int:
    """``photoporo sweep``: run the sweep of a TOML file into an output folder."""
    from ..sweeps import load_sweep_config, sweep

    cfg = load_sweep_config(args.config)
    table = sweep(cfg.base, cfg.vary, numerics=cfg.numerics, out_dir=args.out,
                  workers=args.workers, scheduler=args.scheduler,
                  keep_datasets=cfg.keep_datasets or args.keep_datasets, quiet=args.quiet,
                  runner=cfg.make_runner(), mode=cfg.mode, retry_errors=args.retry_errors)
    n = len(table)
    ok = int((table["status"] == "ok").sum())
    err = int((table["status"] == "error").sum())
    cached = int(table["from_cache"].sum())
    for line in error_summary(table):
        print(f"photoporo: {line}", file=sys.stderr)
    print(f"sweep: {n} cases, {ok} ok, {err} error(s), {n - ok - err} failed; "
          f"{cached} from earlier runs, {n - cached} computed now; "
          f"table: {Path(args.out) / 'results.csv'}")
    if n and ok == 0:
        print("photoporo: error: no case of the sweep succeeded (the folder is kept; fix the "
              "cases and run again, finished cases are reused)", file=sys.stderr)
        return 1
    return 0 if ok + err == n else 1


def error_summary(table, limit: int = 5) -> list[str]:
    """One line per kind of error (type and message), with its count; the commonest first.

    ``table``: the sweep's results (columns ``status``, ``error_type``, ``error_message``).
    At most ``limit`` kinds are listed, then how many more there are.
    """
    if "error_type" not in table.columns:
        return []
    bad = table[table["status"] != "ok"]
    if bad.empty:
        return []
    kinds = (bad.fillna({"error_type": "?", "error_message": ""})
             .groupby(["error_type", "error_message"], sort=False).size()
             .sort_values(ascending=False, kind="stable"))
    lines = []
    for (etype, message), count in kinds.head(limit).items():
        lines.append(f"{count} case(s) failed with {etype}: {message}")
        first = bad[(bad["error_type"] == etype) & (bad["error_message"] == message)]
        warned = first["warnings"].dropna() if "warnings" in first.columns else []
        if len(warned) and str(warned.iloc[0]).strip():  # e.g. the unit hint of the precheck
            text = re.split(r"; (?=\w+Warning: )", str(warned.iloc[0]))[0]
            lines.append(f"  warning of the first such case: {text}")
    if len(kinds) > limit:
        lines.append(f"... and {len(kinds) - limit} more kinds of error (see results.csv)")
    return lines
