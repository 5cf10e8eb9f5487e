"""Parameter sweeps: run the simulator over many cases, in parallel, resumably.

:func:`sweep` expands a base case and the parameters to vary into cases, runs each one with a
*runner* (by default :func:`simulate_summary`, which calls :func:`photoporo.simulate` and
:func:`photoporo.results.dataset.summary`), and returns one tidy :class:`pandas.DataFrame`: a
row per case with its inputs, its derived dimensionless groups and its scalar results.

Execution: serially (``workers=1``), on local processes (``workers=N``: one pool for the whole
sweep, see :mod:`~photoporo.sweeps.processes`), on whichever of the two is estimated faster
(``workers=None``, the default: see :mod:`~photoporo.sweeps.executors`), or on a Dask cluster
(``client=`` a :class:`distributed.Client`, or ``scheduler=`` an address ``tcp://HOST:PORT``,
or ``scheduler="local"`` for a fresh :class:`distributed.LocalCluster`). Each case is
deterministic, so all of them give identical numbers (``wall_time_s`` aside).

A case id is the first 16 hex digits of the SHA-256 of the case's full inputs (all parameters,
all numerical settings, the runner's name), so rerunning the same sweep skips every finished
case, and a sweep killed at any point (even by SIGKILL) loses no finished case and leaves no
half-written file under a final name. A lock (``.lock``, :mod:`filelock`, released by the
operating system when the process dies) stops two sweeps writing into one folder at once.

Modules: :mod:`~photoporo.sweeps.runners` (what runs per case), :mod:`~photoporo.sweeps.cases`
(identity, expansion), :mod:`~photoporo.sweeps.worker` (running one case),
:mod:`~photoporo.sweeps.store` (the folder and the table), :mod:`~photoporo.sweeps.executors`
(serial, processes, Dask), :mod:`~photoporo.sweeps.config` (the TOML format).
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from photoporo.parameters import Numerics, Parameters
from photoporo.progress import progress_bar

from .cases import (
    CASE_FORMAT,
    NUMERICS_NAMES,
    PARAMETER_NAMES,
    VARIABLE_NAMES,
    Case,
    case_id,
    case_inputs,
    expand_cases,
)
from .config import ALIASES, SweepConfig, load_sweep_config
from .executors import (
    SCHEDULER_TIMEOUT_S,
    dask_client,
    default_workers,
    iter_auto,
    iter_dask,
    iter_serial,
)
from .processes import iter_processes
from .runners import DemoRunner, Runner, demo_runner, runner_name, simulate_summary
from .store import (
    RESULT_COLUMNS,
    dataset_for,
    folder_lock,
    load_finished,
    make_table,
    read_results,
    table_row,
    write_case,
    write_manifest,
    write_table,
)
from .worker import run_case

__all__ = [
    "ALIASES",
    "CASE_FORMAT",
    "NUMERICS_NAMES",
    "PARAMETER_NAMES",
    "RESULT_COLUMNS",
    "SCHEDULER_TIMEOUT_S",
    "VARIABLE_NAMES",
    "Case",
    "DemoRunner",
    "Runner",
    "SweepConfig",
    "case_id",
    "case_inputs",
    "demo_runner",
    "expand_cases",
    "load_finished",
    "load_sweep_config",
    "read_results",
    "run_case",
    "runner_name",
    "simulate_summary",
    "sweep",
]


def sweep(base: Parameters, vary: Mapping[str, Sequence[Any]] | Sequence[Mapping], *,
          numerics: Numerics | None = None, out_dir: str | Path | None = None,
          workers: int | None = None, client=None, scheduler: str | None = None,
          keep_datasets: bool = False, quiet: bool = False, runner: Runner | None = None,
          mode: str = "grid", retry_errors: bool = False,
          while_waiting: Callable[[], Any] | None = None) -> pd.DataFrame:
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
        while_waiting: called once in this process after the cases are handed to worker
            processes or a Dask cluster, while they run (work the caller needs next, such as
            importing matplotlib for the figure, then costs no wall time); not called when
            the cases run in this process.

    Returns:
        DataFrame, one row per case in expansion order: ``case_id``, ``status`` ("ok",
        "error": the runner raised, recorded; "failed": the worker died, not recorded),
        ``from_cache``, every parameter and numerical setting, ``q_tilde`` [-], ``T_pe_s``
        [s], the :data:`RESULT_COLUMNS` and any other scalar result, ``error_type``,
        ``error_message``, ``dataset_file`` (and ``dataset``). ``attrs["executor"]`` says
        where the cases ran (for example "processes x2 (fork)", or "serial (a pool would not
        pay: ...)").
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
    lock = folder_lock(out) if out is not None else contextlib.nullcontext()
    with lock:
        return _sweep_locked(cases, out, rname, base, numerics, workers, client, scheduler,
                             keep_datasets, quiet, runner, mode, retry_errors, while_waiting)


def _sweep_locked(cases, out, rname, base, numerics, workers, client, scheduler,
                  keep_datasets, quiet, runner, mode, retry_errors,
                  while_waiting) -> pd.DataFrame:
    refused: list[str] = []
    finished = (load_finished(out, require_dataset=keep_datasets, refused=refused)
                if out is not None else {})
    if refused:
        warnings.warn(f"{len(refused)} case file(s) in {out / 'cases'} are not reused (another "
                      f"format version than {CASE_FORMAT}, or inputs that do not match the "
                      f"id), for example {refused[0]}; their cases are computed anew.",
                      RuntimeWarning, stacklevel=3)
    if retry_errors:
        finished = {k: v for k, v in finished.items() if v.get("status") == "ok"}
    if out is not None:
        write_manifest(out, cases, runner=rname, mode=mode, base=base, numerics=numerics)
    records: dict[str, tuple[dict, bool]] = {}
    datasets: dict[str, Any] = {}
    for c in cases:
        if c.case_id in finished:
            records[c.case_id] = (finished[c.case_id], True)
    todo = [c for c in cases if c.case_id not in records]

    use_dask = client is not None or scheduler is not None
    n_workers = workers if workers is not None else default_workers()
    bar = progress_bar(total=len(cases), desc="sweep", quiet=quiet, unit="case",
                       initial=len(cases) - len(todo))
    try:
        info: dict[str, str] = {"executor": "none (every case finished earlier)"}
        if not todo:
            stream: Iterable = ()
        elif use_dask:
            stream = None
            info["executor"] = "dask"
        elif n_workers == 1 or len(todo) == 1:
            stream = iter_serial(todo, runner, keep_datasets)
            info["executor"] = "serial"
        elif workers is None:
            stream = iter_auto(todo, runner, keep_datasets, n_workers, info=info,
                               while_waiting=while_waiting)
        else:
            stream = iter_processes(todo, runner, keep_datasets, min(n_workers, len(todo)),
                                    info=info, while_waiting=while_waiting)
        if stream is None:
            with dask_client(client, scheduler, workers) as cl:
                _consume(iter_dask(todo, runner, keep_datasets, cl, while_waiting=while_waiting),
                         out, rname, records, datasets, bar)
        else:
            _consume(stream, out, rname, records, datasets, bar)
    finally:
        bar.close()

    failed = [records[c.case_id][0] for c in cases if records[c.case_id][0]["status"] == "failed"]
    if failed:
        warnings.warn(f"{len(failed)} case(s) failed in their worker and were not recorded (a "
                      f"rerun retries them); the first: {failed[0]['error_type']}: "
                      f"{failed[0]['error_message']}", RuntimeWarning, stacklevel=3)
    rows = [table_row(c, records[c.case_id][0], from_cache=records[c.case_id][1])
            for c in cases]
    table = make_table(rows)
    if out is not None:
        write_table(out, table)
    if keep_datasets:
        table["dataset"] = [dataset_for(out, c.case_id, datasets) for c in cases]
    table.attrs["runner"] = rname
    table.attrs["executor"] = info["executor"]
    return table


def _consume(stream, out, rname, records, datasets, bar) -> None:
    for case, (record, ds) in stream:
        if out is not None and record["status"] != "failed":
            record = write_case(out, case, rname, record, ds)
        records[case.case_id] = (record, False)
        if ds is not None:
            datasets[case.case_id] = ds
        bar.update(1)
