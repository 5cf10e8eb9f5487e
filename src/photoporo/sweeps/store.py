"""The sweep folder: its lock, the manifest, one record per finished case, the results table.

Layout of ``out_dir`` (written only by the calling process, every file atomically)::

    manifest.json          the base case, the varied names, the case ids, the runner
    cases/<case_id>.json   one per finished case (the completion marker): inputs, results or
                           the error the case raised
    cases/<case_id>.nc     the run's Dataset, when ``keep_datasets`` (written before the JSON)
    results.csv            the table, rewritten at the end of a sweep
    .lock                  held while a sweep writes (:mod:`filelock`; released by the
                           operating system when the process dies)
"""

from __future__ import annotations

import contextlib
import json
import math
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pandas as pd

from photoporo import __version__
from photoporo.io.files import (
    exclusive_lock,
    write_csv_atomic,
    write_json_atomic,
    write_netcdf_atomic,
)

from .cases import CASE_FORMAT, Case, case_inputs, inputs_id, jsonable

RESULT_COLUMNS = (
    "breakthrough_time_s", "peak_P_inj_Pa", "peak_P_inj_time_s", "max_hoop_effective_stress_Pa",
    "sigma_tilde_t_max", "peak_P_inj_over_K", "water_balance_relative_error", "steps",
    "wall_time_s",
)
"""Result columns always present in the table (NaN for a failed case). ``sigma_tilde_t_max``
= max_hoop_effective_stress_Pa / K and ``peak_P_inj_over_K`` = peak_P_inj_Pa / K are added by
the sweep; any other scalar a runner returns becomes a column too."""


def case_json(out_dir: Path, cid: str) -> Path:
    """The record file of case ``cid``."""
    return out_dir / "cases" / f"{cid}.json"


def case_nc(out_dir: Path, cid: str) -> Path:
    """The Dataset file of case ``cid``."""
    return out_dir / "cases" / f"{cid}.nc"


def load_finished(out_dir: str | Path, *, require_dataset: bool = False,
                  refused: list[str] | None = None) -> dict[str, dict]:
    """The finished cases in an output folder: case id -> record.

    A case file is reused only when it is readable, of this :data:`CASE_FORMAT`, and its
    stored inputs give its id; the names of the other files are appended to ``refused``.
    """
    out_dir = Path(out_dir)
    done: dict[str, dict] = {}
    folder = out_dir / "cases"
    if not folder.is_dir():
        return done
    for path in folder.glob("*.json"):
        if path.name.startswith("."):
            continue
        try:
            record = json.loads(path.read_text())
            cid = record["case_id"]
            ok = (record["format"] == CASE_FORMAT and cid == path.stem
                  and inputs_id(record["inputs"]) == cid)
        except (OSError, ValueError, KeyError, TypeError):
            ok = False
        if not ok:
            if refused is not None:
                refused.append(path.name)
            continue
        if require_dataset and record.get("status") == "ok" and not case_nc(out_dir,
                                                                               cid).exists():
            continue
        done[cid] = record
    return done


@contextlib.contextmanager
def folder_lock(out_dir: Path) -> Iterator[None]:
    """Hold ``out_dir/.lock`` for a sweep; refuse (ValueError) a folder in use by another."""
    out_dir.mkdir(parents=True, exist_ok=True)
    in_use = (f"out_dir = {str(out_dir)!r} is in use by another sweep; wait for it to "
              "finish or choose another folder.")
    with exclusive_lock(out_dir / ".lock", in_use):
        # Temporary files of a killed sweep are never renamed: remove them.
        for stale in (out_dir / "cases").glob(".*.part") if (out_dir / "cases").is_dir() else []:
            with contextlib.suppress(OSError):
                stale.unlink()
        yield


def write_manifest(out_dir: Path, cases: list[Case], *, runner: str, mode: str, base,
                   numerics) -> None:
    """Write ``manifest.json``: the base case, the runner, the varied names and the case ids."""
    inputs = case_inputs(base, numerics, runner)
    manifest = {
        "format": CASE_FORMAT,
        "photoporo_version": __version__,
        "runner": runner,
        "mode": mode,
        "base_parameters": inputs["parameters"],
        "base_numerics": inputs["numerics"],
        "varied_names": sorted({k for c in cases for k in c.varied}),
        "cases": [{"case_id": c.case_id,
                   "varied": {k: jsonable(v) for k, v in c.varied.items()}}
                  for c in cases],
    }
    write_json_atomic(out_dir / "manifest.json", manifest)


def write_case(out_dir: Path, case: Case, runner: str, record: dict, ds) -> dict:
    """Write the files of a finished case (the Dataset first, the JSON marker last)."""
    full = {
        "format": CASE_FORMAT,
        "case_id": case.case_id,
        "varied": {k: jsonable(v) for k, v in case.varied.items()},
        "inputs": case_inputs(case.params, case.numerics, runner),
        "photoporo_version": __version__,
        "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        **record,
    }
    if ds is not None:
        full["dataset_file"] = f"{case.case_id}.nc"
        write_netcdf_atomic(ds, case_nc(out_dir, case.case_id))  # before the marker
    write_json_atomic(case_json(out_dir, case.case_id), full)
    return full


def table_row(case: Case, record: dict, *, from_cache: bool) -> dict[str, Any]:
    """One row of the results table: inputs, derived groups, results, error, warnings."""
    p, n = case.params, case.numerics
    row: dict[str, Any] = {"case_id": case.case_id, "status": record["status"],
                           "from_cache": from_cache}
    row.update(p.to_dict())
    for k, v in n.to_dict().items():
        if k == "output_times":
            v = "" if v is None else " ".join(repr(float(x)) for x in v)
        row[k] = v
    row["q_tilde"] = p.q_tilde
    row["T_pe_s"] = p.T_pe
    res = dict(record.get("results", {}))
    for k in RESULT_COLUMNS:
        row[k] = math.nan
    for k, v in res.items():
        if k != "cells":
            row[k] = v
    if record["status"] == "ok":
        hoop = res.get("max_hoop_effective_stress_Pa", math.nan)
        peak = res.get("peak_P_inj_Pa", math.nan)
        row["sigma_tilde_t_max"] = hoop / p.K if hoop is not None else math.nan
        row["peak_P_inj_over_K"] = peak / p.K if peak is not None else math.nan
    row["error_type"] = record.get("error_type", "")
    row["error_message"] = record.get("error_message", "")
    row["warnings"] = "; ".join(record.get("warnings", []))
    row["dataset_file"] = record.get("dataset_file", "")
    return row


TRAILING_COLUMNS = ("error_type", "error_message", "warnings", "dataset_file")


def make_table(rows: list[dict[str, Any]]) -> pd.DataFrame:
    """The results table in one column order, whatever order the rows came in (fresh or from
    an earlier run): case id, status, inputs, groups and :data:`RESULT_COLUMNS` as
    :func:`table_row` puts them, then any other result in alphabetical order, then
    :data:`TRAILING_COLUMNS`."""
    if not rows:
        return pd.DataFrame(rows)
    lead = [k for k in rows[0] if k not in TRAILING_COLUMNS]
    lead = lead[:lead.index(RESULT_COLUMNS[-1]) + 1]
    extra = sorted({k for r in rows for k in r} - set(lead) - set(TRAILING_COLUMNS))
    return pd.DataFrame(rows, columns=[*lead, *extra, *TRAILING_COLUMNS])


def write_table(out_dir: Path, table: pd.DataFrame) -> None:
    """Write ``results.csv``."""
    write_csv_atomic(table, out_dir / "results.csv")


def dataset_for(out: Path | None, cid: str, datasets: dict[str, Any]):
    """The Dataset of case ``cid``: computed now, or read from the folder, or None."""
    if cid in datasets:
        return datasets[cid]
    if out is not None and case_nc(out, cid).exists():
        import xarray as xr

        return xr.load_dataset(case_nc(out, cid))
    return None


def read_results(out_dir: str | Path) -> pd.DataFrame:
    """The table of a sweep folder: ``results.csv`` if present (a finished sweep)."""
    path = Path(out_dir) / "results.csv"
    if not path.exists():
        msg = f"out_dir = {str(out_dir)!r} has no results.csv; run the sweep first."
        raise ValueError(msg)
    return pd.read_csv(path, keep_default_na=True)
