"""Sweep executors: serial or Dask, and the plan that picks serial or local processes.

Each executor yields ``(case, (record, dataset))`` as cases finish. A case whose worker died
(not an error of the runner, which :func:`~photoporo.sweeps.worker.run_case` records) gets
the record status "failed" and is not written, so that a rerun retries it. The local process
pool is :mod:`photoporo.sweeps.processes`.

When the number of processes is left to the sweep (``workers=None``), :func:`iter_auto` runs
the first case (or two) here, measures it, and estimates the rest from a cost model
(:func:`case_cost`: steps x cost per step from the cells, t_end and dt_max); it starts a pool
only when the estimated saving beats the estimated cost of starting one (:func:`pool_pays`),
else it runs the rest here too. So a handful of cases, or many short ones, never pay for a
pool, and the cases run here also warm up (import, compile) what forked workers inherit.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time

from .processes import iter_processes, start_method
from .worker import run_case

SCHEDULER_TIMEOUT_S = 20.0
"""How long to try to reach a Dask scheduler given by address [s]."""
WORKERS_NOTICE_S = 5.0
"""After this long with no worker on a Dask cluster, say so on stderr [s]."""
WORKERS_TIMEOUT_S = 120.0
"""Give up (ValueError) when a Dask cluster still has no worker after this long [s]."""

POOL_START_S = {"fork": 0.05, "forkserver": 1.0, "spawn": 1.5}
"""Estimated wall time to start a pool of local processes and have it take its first case
[s], by start method (spawn and forkserver import numpy, scipy, xarray and photoporo anew;
measured on a 2-core machine under load)."""
PROBE_S = 1.0
"""A first case shorter than this [s] is followed by a second timed one (see iter_auto)."""
POOL_MIN_GAIN = 0.1
"""A pool must be estimated to save at least this fraction of the serial time."""
CELL_OVERHEAD = 450.0
"""Cost model: the fixed cost of a Newton iteration, in cells (about 200 us against 0.45 us
per cell in the numpy kernel)."""


def default_workers() -> int:
    """The number of CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def iter_serial(todo, runner, keep):
    """Run the cases one after the other in this process."""
    for case in todo:
        yield case, run_case(case.params, case.numerics, runner, keep)


def case_cost(case) -> float:
    """Relative cost of a case: (CELL_OVERHEAD + N) per step x an estimate of the steps.

    The steps: about 4 N + 100 while the front crosses the N cells (the saturation-change
    control), plus t_end / dt_max where the step limit binds. Only ratios between cases are
    used, so the units do not matter.
    """
    num = case.numerics.resolved(case.params)
    n = num.cells
    return (CELL_OVERHEAD + n) * (4.0 * n + 100.0 + num.t_end / num.dt_max)


def pool_pays(rest_s: float, cases: int, workers: int, method: str) -> bool:
    """Whether ``workers`` processes beat this process on ``rest_s`` [s] of serial work in
    ``cases`` cases, by at least ``POOL_MIN_GAIN``, after ``POOL_START_S[method]``."""
    w = min(workers, cases)
    if w < 2:
        return False
    parallel = POOL_START_S[method] + rest_s / w
    return parallel < (1.0 - POOL_MIN_GAIN) * rest_s


def iter_auto(todo, runner, keep, workers, *, info: dict | None = None, while_waiting=None):
    """Run a case or two here; the rest here or on a pool, whichever is estimated faster.

    The first case pays for first-use imports (and compilation), so when it is short (below
    ``PROBE_S``) a second one is timed too and the estimate uses the last. ``info["executor"]``
    is set to what was chosen and why.
    """
    info = {} if info is None else info
    info["executor"] = "serial"
    k, last_s = 0, 0.0
    while k < len(todo):
        t0 = time.perf_counter()
        out = run_case(todo[k].params, todo[k].numerics, runner, keep)
        last_s = time.perf_counter() - t0
        yield todo[k], out
        k += 1
        if k >= 2 or last_s > PROBE_S:
            break
    rest = todo[k:]
    if not rest:
        return
    rest_s = last_s * sum(case_cost(c) for c in rest) / case_cost(todo[k - 1])
    method = start_method()
    if pool_pays(rest_s, len(rest), workers, method):
        yield from iter_processes(rest, runner, keep, min(workers, len(rest)), method=method,
                                  mean_case_s=rest_s / len(rest), info=info,
                                  while_waiting=while_waiting)
        info["executor"] = f"{k} case(s) here, then {info['executor']}"
    else:
        info["executor"] = (f"serial (a pool would not pay: about {rest_s:.3g} s of work left "
                            f"after {k} case(s), starting {workers} {method} workers about "
                            f"{POOL_START_S[method]:g} s)")
        yield from iter_serial(rest, runner, keep)


def iter_dask(todo, runner, keep, client, *, while_waiting=None):
    """Run the cases on the workers of a Dask ``client`` (``while_waiting()`` once submitted)."""
    from distributed import as_completed

    futures = {}
    for c in todo:
        fut = client.submit(run_case, c.params, c.numerics, runner, keep, pure=False)
        futures[fut.key] = (fut, c)
    try:
        if while_waiting is not None:
            while_waiting()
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
def dask_client(client, scheduler, workers):
    """The given client, or one on a fresh LocalCluster (``"local"``), or on an address."""
    if client is not None:
        wait_for_workers(client, str(client.scheduler.address))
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
        wait_for_workers(cl, scheduler)
        yield cl
    finally:
        cl.close()


def wait_for_workers(client, scheduler: str) -> None:
    """Return once the cluster has a worker; say so after ``WORKERS_NOTICE_S`` without one,
    and raise ValueError after ``WORKERS_TIMEOUT_S``."""
    notice = min(WORKERS_NOTICE_S, WORKERS_TIMEOUT_S)
    try:
        client.wait_for_workers(1, timeout=notice)
        return
    except TimeoutError:
        pass
    print(f"photoporo: the Dask scheduler {scheduler} has no workers yet; waiting up to "
          f"{WORKERS_TIMEOUT_S:g} s for one (start some with: dask worker {scheduler})",
          file=sys.stderr, flush=True)
    try:
        client.wait_for_workers(1, timeout=max(WORKERS_TIMEOUT_S - notice, 1e-3))
    except TimeoutError:
        msg = (f"scheduler = {scheduler!r} has no workers after {WORKERS_TIMEOUT_S:g} s; start "
               f"workers (dask worker {scheduler}) or use --scheduler local.")
        raise ValueError(msg) from None
