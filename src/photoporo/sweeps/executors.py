"""Sweep executors: run cases serially, on local processes, or on a Dask cluster.

Each executor yields ``(case, (record, dataset))`` as cases finish. A case whose worker died
(not an error of the runner, which :func:`~photoporo.sweeps.worker.run_case` records) gets
the record status "failed" and is not written, so that a rerun retries it.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
from collections.abc import Iterator

from .worker import run_case

SCHEDULER_TIMEOUT_S = 20.0
"""How long to try to reach a Dask scheduler given by address [s]."""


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


def iter_processes(todo, runner, keep, workers):
    """Run the cases on ``workers`` local processes."""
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


def iter_dask(todo, runner, keep, client):
    """Run the cases on the workers of a Dask ``client``."""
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
def dask_client(client, scheduler, workers):
    """The given client, or one on a fresh LocalCluster (``"local"``), or on an address."""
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
