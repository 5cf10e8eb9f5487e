"""Parameter sweeps: run the simulator over many cases, in parallel, resumably.

:func:`sweep` expands a base case and the parameters to vary into cases, runs each one with a
*runner* (by default :func:`simulate_summary`, which calls :func:`photoporo.simulate` and
:func:`photoporo.results.summary`), and returns one tidy :class:`pandas.DataFrame`: a row per
case with its inputs, its derived dimensionless groups and its scalar results.

Execution: serially (``workers=1``), on local processes (:class:`ProcessPoolExecutor`, spawn
context; the default), or on a Dask cluster (``client=`` a :class:`distributed.Client`, or
``scheduler=`` an address ``tcp://HOST:PORT``, or ``scheduler="local"`` for a fresh
:class:`distributed.LocalCluster`). Each case is deterministic, so all three give identical
numbers (``wall_time_s`` aside).

Output folder (``out_dir``), written only by the calling process, every file atomically:

``manifest.json``          the base case, the varied names, the case ids, the runner
``cases/<case_id>.json``   one per finished case (the completion marker): inputs, results or
                           the error the case raised
``cases/<case_id>.nc``     the run's Dataset, when ``keep_datasets`` (written before the JSON)
``results.csv``            the table, rewritten at the end of a sweep

A case id is the first 16 hex digits of the SHA-256 of the case's full inputs (all parameters,
all numerical settings, the runner's name), so rerunning the same sweep skips every finished
case, and a sweep killed at any point (even by SIGKILL) loses no finished case and leaves no
half-written file under a final name. A lock (``.lock``, :func:`fcntl.flock`, released by the
kernel when the process dies) stops two sweeps writing into one folder at once.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import dataclasses
import fcntl
import hashlib
import itertools
import json
import math
import multiprocessing
import os
import time
import traceback
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from photoporo import __version__
from photoporo.files import write_csv_atomic, write_json_atomic, write_netcdf_atomic
from photoporo.parameters import Numerics, Parameters, field_names
from photoporo.progress import progress_bar

Runner = Callable[[Parameters, Numerics], Any]
"""A runner maps (parameters, numerics) to a dict of scalar results, or to a tuple
(dict, xarray.Dataset). It must be picklable (a module-level function or an instance of a
module-level class) to run on processes or Dask."""

PARAMETER_NAMES = tuple(field_names(Parameters))
NUMERICS_NAMES = tuple(field_names(Numerics))
VARIABLE_NAMES = PARAMETER_NAMES + NUMERICS_NAMES
CASE_FORMAT = 1
SCHEDULER_TIMEOUT_S = 20.0
"""How long to try to reach a Dask scheduler given by address [s]."""

RESULT_COLUMNS = (
    "breakthrough_time_s", "peak_P_inj_Pa", "peak_P_inj_time_s", "max_hoop_effective_stress_Pa",
    "sigma_tilde_t_max", "peak_P_inj_over_K", "water_balance_relative_error", "steps",
    "wall_time_s",
)
"""Result columns always present in the table (NaN for a failed case). ``sigma_tilde_t_max``
= max_hoop_effective_stress_Pa / K and ``peak_P_inj_over_K`` = peak_P_inj_Pa / K are added by
the sweep; any other scalar a runner returns becomes a column too."""


# ---- runners -----------------------------------------------------------------------------
def simulate_summary(params: Parameters, numerics: Numerics):
    """The default runner: ``photoporo.simulate`` then ``photoporo.results.summary``.

    Returns:
        (summary dict, Dataset).
    """
    import photoporo
    from photoporo import results

    ds = photoporo.simulate(params, numerics)
    return results.summary(ds), ds


@dataclasses.dataclass(frozen=True)
class DemoRunner:
    """A cheap, deterministic stand-in for the simulator, for tests and demonstrations.

    Its "results" are closed-form functions of the inputs with the names of the real summary:
    the hoop stress follows sigma'_t,max = K * 0.73 q~^0.17 exactly, the peak pressure
    2 sigma'_t,max; the breakthrough time is the pore volume over Q. It fails (raises
    :class:`FloatingPointError`) when ``fail_above_q_tilde`` is set and q~ exceeds it, to test
    error handling, and sleeps ``delay_s`` [s] to test progress and interruption. ``delay_s``
    does not change the results and is not part of the case id.
    """

    delay_s: float = 0.0
    fail_above_q_tilde: float | None = None
    dataset: bool = True

    @property
    def case_key(self) -> str:
        """Runner name for case ids: the options that change results, not ``delay_s``."""
        key = f"{type(self).__module__}.{type(self).__qualname__}"
        if self.fail_above_q_tilde is not None:
            key += f"(fail_above_q_tilde={self.fail_above_q_tilde!r})"
        return key

    def __call__(self, params: Parameters, numerics: Numerics):
        if self.delay_s > 0:
            time.sleep(self.delay_s)
        q = params.q_tilde
        if self.fail_above_q_tilde is not None and q > self.fail_above_q_tilde:
            msg = f"demo failure: q_tilde = {q:g} > {self.fail_above_q_tilde:g}"
            raise FloatingPointError(msg)
        sigma = params.K * 0.73 * q**0.17
        summary = {
            "breakthrough_time_s": params.pore_volume / params.Q,
            "peak_P_inj_Pa": 2.0 * sigma,
            "peak_P_inj_time_s": min(numerics.t_end, 0.1 * params.T_pe),
            "max_hoop_effective_stress_Pa": sigma,
            "water_balance_relative_error": 0.0,
            "cells": numerics.cells,
            "steps": int(10 + numerics.cells),
            "wall_time_s": self.delay_s,
        }
        if not self.dataset:
            return summary
        import xarray as xr

        t = numerics.times()
        P = 2.0 * sigma * (1.0 - np.exp(-t / max(t[-1], 1e-30)))
        ds = xr.Dataset({"P_inj": ("t", P, {"units": "Pa", "long_name": "injection pressure"})},
                        coords={"t": ("t", t, {"units": "s", "long_name": "time"})},
                        attrs={"runner": "DemoRunner"})
        return summary, ds


demo_runner = DemoRunner()
"""A :class:`DemoRunner` without delay: ``sweep(..., runner=demo_runner)``."""


def runner_name(runner: Runner) -> str:
    """Name of a runner, part of the case id.

    ``runner.case_key`` when the runner defines it, else ``module.qualname`` of the function,
    or of the class of a callable instance.
    """
    key = getattr(runner, "case_key", None)
    if isinstance(key, str):
        return key
    qual = getattr(runner, "__qualname__", None)
    if isinstance(qual, str):
        return f"{runner.__module__}.{qual}"
    cls = type(runner)
    return f"{cls.__module__}.{cls.__qualname__}"


# ---- cases -------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Case:
    """One case of a sweep: the full inputs and the values that were varied."""

    case_id: str
    params: Parameters
    numerics: Numerics
    varied: dict[str, Any]


def _jsonable(value: Any) -> Any:
    if isinstance(value, tuple | list):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def case_inputs(params: Parameters, numerics: Numerics, runner: str) -> dict[str, Any]:
    """The full inputs of a case as plain JSON data."""
    return {
        "parameters": {k: _jsonable(v) for k, v in params.to_dict().items()},
        "numerics": {k: _jsonable(v) for k, v in numerics.to_dict().items()},
        "runner": runner,
    }


def case_id(params: Parameters, numerics: Numerics, runner: str) -> str:
    """Stable id of a case: 16 hex digits of the SHA-256 of its canonical JSON inputs.

    Floats are written with ``repr`` (exact round trip), keys sorted, so the id depends on the
    values only, not on the order or the way they were given.
    """
    text = json.dumps(case_inputs(params, numerics, runner), sort_keys=True,
                      separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _split_changes(changes: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    unknown = sorted(set(changes) - set(VARIABLE_NAMES))
    if unknown:
        from .units import with_hint

        msg = (f"unknown sweep name(s) {', '.join(unknown)}; valid names are the parameters "
               f"{', '.join(PARAMETER_NAMES)} and the numerical settings "
               f"{', '.join(NUMERICS_NAMES)}.")
        raise ValueError(with_hint(msg, unknown, VARIABLE_NAMES))
    p = {k: v for k, v in changes.items() if k in PARAMETER_NAMES}
    n = {k: v for k, v in changes.items() if k in NUMERICS_NAMES}
    if "output_times" in n and n["output_times"] is not None:
        n["output_times"] = tuple(n["output_times"])
    return p, n


def expand_cases(base: Parameters, vary: Mapping[str, Sequence[Any]] | Sequence[Mapping],
                 *, numerics: Numerics, runner: str, mode: str = "grid") -> list[Case]:
    """Expand the cases of a sweep.

    Args:
        base: base parameters.
        vary: either a mapping name -> list of values (``mode="grid"``: every combination, the
            first name varying slowest; ``mode="zip"``: the lists paired element by element),
            or a list of mappings name -> value (one case each). Names are
            :class:`Parameters` fields or :class:`Numerics` fields.
        numerics: base numerical settings.
        runner: the runner's name (part of the case id).
        mode: "grid" or "zip" (for a mapping).

    Returns:
        The cases, duplicates (same id) removed, in order.
    """
    if mode not in ("grid", "zip"):
        msg = f"mode = {mode!r} is not valid; choose one of grid, zip."
        raise ValueError(msg)
    if isinstance(vary, Mapping):
        names = list(vary)
        _split_changes(dict.fromkeys(names))
        lists = []
        for name in names:
            values = vary[name]
            if isinstance(values, str | bytes) or not isinstance(values, Iterable):
                values = [values]
            values = list(values)
            if not values:
                msg = f"{name} = [] has no values; give at least one value to vary."
                raise ValueError(msg)
            lists.append(values)
        if mode == "grid":
            combos = itertools.product(*lists)
        else:
            lengths = {len(v) for v in lists}
            if len(lengths) > 1:
                msg = (f"mode = 'zip' needs lists of one length; got lengths "
                       f"{', '.join(f'{n}: {len(v)}' for n, v in zip(names, lists, strict=True))}.")
                raise ValueError(msg)
            combos = zip(*lists, strict=True)
        changes_list = [dict(zip(names, c, strict=True)) for c in combos]
    else:
        changes_list = [dict(c) for c in vary]
    if not changes_list:
        changes_list = [{}]
    cases: list[Case] = []
    seen: set[str] = set()
    for changes in changes_list:
        pc, nc = _split_changes(changes)
        p = base.replace(**pc) if pc else base
        n = numerics.replace(**nc) if nc else numerics
        cid = case_id(p, n, runner)
        if cid not in seen:
            seen.add(cid)
            cases.append(Case(case_id=cid, params=p, numerics=n, varied=dict(changes)))
    return cases


# ---- running one case (in a worker) ------------------------------------------------------
def _scalar(value: Any) -> Any:
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value)
    if isinstance(value, np.ndarray) and value.ndim == 0:
        return _scalar(value.item())
    if isinstance(value, str):
        return value
    if isinstance(value, list | tuple) and all(isinstance(v, str) for v in value):
        return "; ".join(value)
    return None


def run_case(params: Parameters, numerics: Numerics, runner: Runner, keep_dataset: bool):
    """Run one case; never raises for an error of the runner.

    Warnings the runner emits are recorded (``warnings``: a list of "Category: message"),
    not printed, so a sweep on many processes does not flood the terminal.

    Returns:
        (record dict, Dataset or None). The record has ``status`` "ok" with ``results`` (the
        scalar entries of the runner's summary), or ``status`` "error" with ``error_type``,
        ``error_message`` and ``traceback``.
    """
    t0 = time.perf_counter()
    ds = None
    caught: list[warnings.WarningMessage] = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            out = runner(params, numerics)
        if isinstance(out, tuple):
            summary, ds = out
        else:
            summary = out
        if not isinstance(summary, Mapping):
            msg = f"runner returned {type(summary).__name__}, not a dict of results"
            raise TypeError(msg)
        res = {}
        for k, v in summary.items():
            sv = _scalar(v)
            if sv is not None:
                res[str(k)] = sv
        record = {"status": "ok", "results": res}
    except Exception as exc:  # noqa: BLE001 -- recorded, not swallowed
        record = {"status": "error", "error_type": type(exc).__name__,
                  "error_message": str(exc), "traceback": traceback.format_exc(limit=20)}
        ds = None
    record["warnings"] = list(dict.fromkeys(f"{w.category.__name__}: {w.message}"
                                            for w in caught))
    record["elapsed_s"] = time.perf_counter() - t0
    record["host"] = os.uname().nodename
    return record, (ds if keep_dataset else None)


# ---- the output folder -------------------------------------------------------------------
def _case_json(out_dir: Path, cid: str) -> Path:
    return out_dir / "cases" / f"{cid}.json"


def _case_nc(out_dir: Path, cid: str) -> Path:
    return out_dir / "cases" / f"{cid}.nc"


def load_finished(out_dir: str | Path, *, require_dataset: bool = False) -> dict[str, dict]:
    """The finished cases in an output folder: case id -> record (unreadable files skipped)."""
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
        except (OSError, json.JSONDecodeError):
            continue
        cid = record.get("case_id")
        if cid != path.stem or record.get("format") != CASE_FORMAT:
            continue
        if require_dataset and record.get("status") == "ok" and not _case_nc(out_dir,
                                                                                cid).exists():
            continue
        done[cid] = record
    return done


@contextlib.contextmanager
def _folder_lock(out_dir: Path) -> Iterator[None]:
    out_dir.mkdir(parents=True, exist_ok=True)
    fh = open(out_dir / ".lock", "a+")  # noqa: SIM115
    try:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            msg = (f"out_dir = {str(out_dir)!r} is in use by another sweep; wait for it to "
                   "finish or choose another folder.")
            raise ValueError(msg) from None
        # Temporary files of a killed sweep are never renamed: remove them.
        for stale in (out_dir / "cases").glob(".*.part") if (out_dir / "cases").is_dir() else []:
            with contextlib.suppress(OSError):
                stale.unlink()
        yield
    finally:
        with contextlib.suppress(OSError):
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
        fh.close()


def _write_case(out_dir: Path, case: Case, runner: str, record: dict, ds) -> dict:
    full = {
        "format": CASE_FORMAT,
        "case_id": case.case_id,
        "varied": {k: _jsonable(v) for k, v in case.varied.items()},
        "inputs": case_inputs(case.params, case.numerics, runner),
        "photoporo_version": __version__,
        "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        **record,
    }
    if ds is not None:
        full["dataset_file"] = f"{case.case_id}.nc"
        write_netcdf_atomic(ds, _case_nc(out_dir, case.case_id))  # before the marker
    write_json_atomic(_case_json(out_dir, case.case_id), full)
    return full


# ---- the table ---------------------------------------------------------------------------
def _row(case: Case, record: dict, *, from_cache: bool) -> dict[str, Any]:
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


# ---- executors ---------------------------------------------------------------------------
def _default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _iter_serial(todo, runner, keep):
    for case in todo:
        yield case, run_case(case.params, case.numerics, runner, keep)


_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


@contextlib.contextmanager
def _single_threaded_children() -> Iterator[None]:
    """Spawned workers inherit one BLAS/OpenMP thread each (as Dask's nannies do), so that
    N processes do not oversubscribe the CPUs; variables the user set are kept."""
    added = [v for v in _THREAD_VARIABLES if v not in os.environ]
    for v in added:
        os.environ[v] = "1"
    try:
        yield
    finally:
        for v in added:
            os.environ.pop(v, None)


def _iter_processes(todo, runner, keep, workers):
    ctx = multiprocessing.get_context("spawn")
    with _single_threaded_children(), cf.ProcessPoolExecutor(max_workers=workers,
                                                             mp_context=ctx) as pool:
        futures = {pool.submit(run_case, c.params, c.numerics, runner, keep): c for c in todo}
        try:
            for fut in cf.as_completed(futures):
                case = futures[fut]
                yield case, _future_result(fut.result, fut.exception)
        finally:
            for fut in futures:
                fut.cancel()


def _future_result(result, exception):
    exc = exception()
    if exc is not None:
        # The worker itself died (not an error of the runner): do not record it, so that a
        # rerun retries the case.
        return {"status": "failed", "error_type": type(exc).__name__,
                "error_message": str(exc)}, None
    return result()


def _iter_dask(todo, runner, keep, client):
    from distributed import as_completed

    futures = {}
    for c in todo:
        fut = client.submit(run_case, c.params, c.numerics, runner, keep, pure=False)
        futures[fut.key] = (fut, c)
    try:
        for fut in as_completed([f for f, _ in futures.values()]):
            case = futures[fut.key][1]
            if fut.status == "error":
                exc = fut.exception()
                out = ({"status": "failed", "error_type": type(exc).__name__,
                        "error_message": str(exc)}, None)
            else:
                out = fut.result()
            fut.release()
            yield case, out
    finally:
        for f, _ in futures.values():
            f.cancel()


@contextlib.contextmanager
def _dask_client(client, scheduler, workers):
    if client is not None:
        yield client
        return
    from distributed import Client, LocalCluster

    if scheduler == "local":
        cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        cl = Client(cluster)
        try:
            yield cl
        finally:
            cl.close()
            cluster.close()
        return
    try:
        cl = Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT_S}s")
    except (OSError, TimeoutError, ValueError) as exc:
        msg = (f"scheduler = {scheduler!r} could not be reached ({exc}); give the address of a "
               "running Dask scheduler as tcp://HOST:PORT, or 'local'.")
        raise ValueError(msg) from None
    try:
        yield cl
    finally:
        cl.close()


# ---- the entry point ---------------------------------------------------------------------
def sweep(base: Parameters, vary: Mapping[str, Sequence[Any]] | Sequence[Mapping], *,
          numerics: Numerics | None = None, out_dir: str | Path | None = None,
          workers: int | None = None, client=None, scheduler: str | None = None,
          keep_datasets: bool = False, quiet: bool = False, runner: Runner | None = None,
          mode: str = "grid", retry_errors: bool = False) -> pd.DataFrame:
    """Run the simulator over a grid or list of cases and return one tidy table.

    Args:
        base: the base case (e.g. ``Parameters.paper()``).
        vary: name -> list of values (a grid, or paired lists with ``mode="zip"``), or a list
            of name -> value mappings. Names are :class:`Parameters` or :class:`Numerics`
            fields; SI units.
        numerics: base numerical settings (default ``Numerics()``).
        out_dir: folder for the per-case files, the manifest and ``results.csv``; finished
            cases found there are not recomputed. None: nothing is written.
        workers: number of local processes (default: the CPUs available; 1 = serial in this
            process), or of Dask workers with ``scheduler="local"``.
        client: a :class:`distributed.Client` to run the cases on.
        scheduler: a Dask scheduler address ``tcp://HOST:PORT``, or ``"local"`` to start a
            :class:`distributed.LocalCluster` (processes) for this sweep.
        keep_datasets: keep each run's Dataset: written to ``cases/<id>.nc`` with ``out_dir``,
            and returned in the column ``dataset`` (loaded into memory).
        quiet: no progress bar.
        runner: the function run per case (default :func:`simulate_summary`).
        mode: "grid" or "zip", for a mapping ``vary``.
        retry_errors: recompute finished cases whose runner raised an error.

    Returns:
        DataFrame, one row per case in expansion order: ``case_id``, ``status`` ("ok",
        "error": the runner raised, recorded; "failed": the worker died, not recorded),
        ``from_cache``, every parameter and numerical setting, ``q_tilde`` [-], ``T_pe_s``
        [s], the :data:`RESULT_COLUMNS` and any other scalar result, ``error_type``,
        ``error_message``, ``dataset_file`` (and ``dataset``).
    """
    numerics = numerics or Numerics()
    runner = runner or simulate_summary
    if client is not None and scheduler is not None:
        msg = "client and scheduler were both given; give at most one of them."
        raise ValueError(msg)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        msg = f"workers = {workers!r} is out of range; valid range is integers >= 1."
        raise ValueError(msg)
    rname = runner_name(runner)
    cases = expand_cases(base, vary, numerics=numerics, runner=rname, mode=mode)
    out = Path(out_dir) if out_dir is not None else None
    lock = _folder_lock(out) if out is not None else contextlib.nullcontext()
    with lock:
        return _sweep_locked(cases, out, rname, base, numerics, vary, workers, client, scheduler,
                             keep_datasets, quiet, runner, mode, retry_errors)


def _sweep_locked(cases, out, rname, base, numerics, vary, workers, client, scheduler,
                  keep_datasets, quiet, runner, mode, retry_errors) -> pd.DataFrame:
    finished = load_finished(out, require_dataset=keep_datasets) if out is not None else {}
    if retry_errors:
        finished = {k: v for k, v in finished.items() if v.get("status") == "ok"}
    if out is not None:
        manifest = {
            "format": CASE_FORMAT,
            "photoporo_version": __version__,
            "runner": rname,
            "mode": mode,
            "base_parameters": case_inputs(base, numerics, rname)["parameters"],
            "base_numerics": case_inputs(base, numerics, rname)["numerics"],
            "varied_names": sorted({k for c in cases for k in c.varied}),
            "cases": [{"case_id": c.case_id,
                       "varied": {k: _jsonable(v) for k, v in c.varied.items()}}
                      for c in cases],
        }
        write_json_atomic(out / "manifest.json", manifest)
    records: dict[str, tuple[dict, bool]] = {}
    datasets: dict[str, Any] = {}
    for c in cases:
        if c.case_id in finished:
            records[c.case_id] = (finished[c.case_id], True)
    todo = [c for c in cases if c.case_id not in records]

    use_dask = client is not None or scheduler is not None
    n_workers = workers if workers is not None else _default_workers()
    bar = progress_bar(total=len(cases), desc="sweep", quiet=quiet, unit="case",
                       initial=len(cases) - len(todo))
    try:
        if not todo:
            stream: Iterable = ()
        elif use_dask:
            stream = None
        elif n_workers == 1 or len(todo) == 1:
            stream = _iter_serial(todo, runner, keep_datasets)
        else:
            stream = _iter_processes(todo, runner, keep_datasets, min(n_workers, len(todo)))
        if stream is None:
            with _dask_client(client, scheduler, workers) as cl:
                _consume(_iter_dask(todo, runner, keep_datasets, cl), out, rname, records,
                         datasets, bar)
        else:
            _consume(stream, out, rname, records, datasets, bar)
    finally:
        bar.close()

    failed = [records[c.case_id][0] for c in cases if records[c.case_id][0]["status"] == "failed"]
    if failed:
        warnings.warn(f"{len(failed)} case(s) failed in their worker and were not recorded (a "
                      f"rerun retries them); the first: {failed[0]['error_type']}: "
                      f"{failed[0]['error_message']}", RuntimeWarning, stacklevel=3)
    rows = [_row(c, records[c.case_id][0], from_cache=records[c.case_id][1]) for c in cases]
    table = pd.DataFrame(rows)
    if out is not None:
        write_csv_atomic(table, out / "results.csv")
    if keep_datasets:
        table["dataset"] = [_dataset_for(out, c.case_id, datasets) for c in cases]
    table.attrs["runner"] = rname
    return table


def _consume(stream, out, rname, records, datasets, bar) -> None:
    for case, (record, ds) in stream:
        if out is not None and record["status"] != "failed":
            record = _write_case(out, case, rname, record, ds)
        records[case.case_id] = (record, False)
        if ds is not None:
            datasets[case.case_id] = ds
        bar.update(1)


def _dataset_for(out: Path | None, cid: str, datasets: dict[str, Any]):
    if cid in datasets:
        return datasets[cid]
    if out is not None and _case_nc(out, cid).exists():
        import xarray as xr

        return xr.load_dataset(_case_nc(out, cid))
    return None


def read_results(out_dir: str | Path) -> pd.DataFrame:
    """The table of a sweep folder: ``results.csv`` if present (a finished sweep)."""
    path = Path(out_dir) / "results.csv"
    if not path.exists():
        msg = f"out_dir = {str(out_dir)!r} has no results.csv; run the sweep first."
        raise ValueError(msg)
    return pd.read_csv(path, keep_default_na=True)


# ---- sweep configuration files -----------------------------------------------------------
_RUNNERS = ("simulate", "demo")
_SWEEP_KEYS = ("base", "mode", "runner", "keep_datasets", "demo_delay_s")
_TABLES = ("sweep", "parameters", "numerics", "vary", "cases")


@dataclasses.dataclass(frozen=True)
class SweepConfig:
    """A sweep read from a TOML file by :func:`load_sweep_config`."""

    base: Parameters
    numerics: Numerics
    vary: dict[str, list[Any]] | list[dict[str, Any]]
    mode: str = "grid"
    runner: str = "simulate"
    keep_datasets: bool = False
    demo_delay_s: float = 0.0

    def make_runner(self) -> Runner:
        if self.runner == "demo":
            return DemoRunner(delay_s=self.demo_delay_s)
        return simulate_summary


def _values(name: str, spec: Any) -> list[Any]:
    """A list of values from a list, a scalar or a range table."""
    if isinstance(spec, list):
        if not spec:
            msg = f"vary.{name} = [] has no values; give at least one value."
            raise ValueError(msg)
        return spec
    if not isinstance(spec, dict):
        return [spec]
    kinds = [k for k in ("values", "logspace", "linspace") if k in spec]
    allowed = {"values"} if kinds == ["values"] else {"logspace", "linspace", "num"}
    extra = sorted(set(spec) - allowed)
    if len(kinds) != 1 or extra:
        msg = (f"vary.{name} = {spec!r} is not a valid range; give a list, "
               "{{ values = [...] }}, {{ logspace = [start, stop], num = N }} or "
               "{{ linspace = [start, stop], num = N }}.")
        raise ValueError(msg)
    kind = kinds[0]
    if kind == "values":
        return _values(name, list(spec["values"]))
    ends, num = spec[kind], spec.get("num")
    if (not isinstance(ends, list) or len(ends) != 2
            or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in ends)):
        msg = f"vary.{name}.{kind} = {ends!r} is not valid; give [start, stop] (two numbers)."
        raise ValueError(msg)
    if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= 100_000:
        msg = f"vary.{name}.num = {num!r} is out of range; valid range is integers in [1, 100000]."
        raise ValueError(msg)
    if kind == "logspace":
        if ends[0] <= 0 or ends[1] <= 0:
            msg = (f"vary.{name}.logspace = {ends!r} is out of range; valid range is positive "
                   "start and stop.")
            raise ValueError(msg)
        return [float(v) for v in np.geomspace(ends[0], ends[1], num)]
    return [float(v) for v in np.linspace(ends[0], ends[1], num)]


def load_sweep_config(path: str | Path) -> SweepConfig:
    """Read a sweep TOML file.

    Format (a bare number is SI; a quoted quantity with a unit is converted to SI, also in
    ranges; the old ``Q_mL_min = ...`` still works, deprecated)::

        [sweep]
        base = "paper"          # "paper" (Table 1), or a case TOML file relative to this one
        mode = "grid"           # "grid": every combination; "zip": paired lists
        runner = "simulate"     # "simulate" (the model), or "demo" (a cheap stand-in)
        keep_datasets = false   # also keep each run's netCDF

        [parameters]            # changes to the base case
        eta_w = 1.0e-3

        [numerics]              # numerical settings of every case
        cells = 60
        t_end = 2.0

        [vary]                  # a list, or a range table
        eta_o = [29.13, 97.1, 291.3]
        Q = { logspace = ["5 mL/min", "220 mL/min"], num = 8 }

    Instead of ``[vary]``, ``[[cases]]`` tables list the cases one by one. Unknown tables,
    keys and names are rejected with the list of valid ones.
    """
    from photoporo.casefile import load_toml, read_toml_file
    from photoporo.parameters import from_mapping
    from photoporo.units import sweep_entry

    path = Path(path)
    data = read_toml_file(path, "a sweep TOML file")
    unknown = sorted(set(data) - set(_TABLES))
    if unknown:
        msg = (f"unknown key(s) {', '.join(unknown)} in {path.name}; valid tables are "
               f"{', '.join(f'[{t}]' for t in _TABLES)}.")
        raise ValueError(msg)
    sw = data.get("sweep", {})
    unknown = sorted(set(sw) - set(_SWEEP_KEYS))
    if unknown:
        msg = (f"unknown [sweep] key(s) {', '.join(unknown)}; valid keys are "
               f"{', '.join(_SWEEP_KEYS)}.")
        raise ValueError(msg)
    base_name = sw.get("base", "paper")
    if base_name == "paper":
        base, base_num = Parameters.paper(), Numerics()
    else:
        base_path = (path.parent / str(base_name))
        base, base_num = load_toml(base_path)
    p_changes = dict(sweep_entry(k, v) for k, v in data.get("parameters", {}).items())
    n_changes = dict(sweep_entry(k, v) for k, v in data.get("numerics", {}).items())
    if "output_times" in n_changes:
        n_changes["output_times"] = tuple(n_changes["output_times"])
    base = from_mapping(Parameters, {**base.to_dict(), **p_changes})
    numerics = from_mapping(Numerics, {**base_num.to_dict(), **n_changes})
    mode = sw.get("mode", "grid")
    runner = sw.get("runner", "simulate")
    if runner not in _RUNNERS:
        msg = f"runner = {runner!r} is not valid; choose one of {', '.join(_RUNNERS)}."
        raise ValueError(msg)
    if "vary" in data and "cases" in data:
        msg = f"{path.name} has both [vary] and [[cases]]; give one of them."
        raise ValueError(msg)
    vary: dict[str, list[Any]] | list[dict[str, Any]]
    if "cases" in data:
        if not isinstance(data["cases"], list):
            msg = "cases must be an array of tables ([[cases]])."
            raise ValueError(msg)
        vary = [dict(sweep_entry(k, v) for k, v in c.items()) for c in data["cases"]]
    else:
        vary = {}
        for name, spec in data.get("vary", {}).items():
            si, spec_si = sweep_entry(name, spec)  # units to SI (photoporo.units)
            vary[si] = _values(si, spec_si)
    # validate names and values now, before anything runs
    expand_cases(base, vary, numerics=numerics, runner="check", mode=mode)
    delay = sw.get("demo_delay_s", 0.0)
    keep = sw.get("keep_datasets", False)
    if not isinstance(keep, bool):
        msg = f"keep_datasets = {keep!r} is not valid; give true or false."
        raise ValueError(msg)
    return SweepConfig(base=base, numerics=numerics, vary=vary, mode=mode, runner=runner,
                       keep_datasets=keep, demo_delay_s=float(delay))
