"""Local worker processes for a sweep: the start method, workers that die with their parent,
and cases handed out in chunks sized from the measured case time.

One pool lives for the whole sweep. Its workers are started with ``fork`` where that is safe
(Linux, and no other Python thread running in this process: the workers then inherit the
imported package and anything already compiled, at no cost), else ``forkserver`` (POSIX: one
server process imports photoporo once and forks the workers from it), else ``spawn``. Each
worker arranges to exit when the sweep's process dies (``prctl(PR_SET_PDEATHSIG)`` when it is
the worker's parent on Linux, else a thread that waits on that process), so a SIGKILLed sweep
leaves no worker behind.
"""

from __future__ import annotations

import collections
import concurrent.futures as cf
import contextlib
import math
import multiprocessing
import os
import signal
import sys
import threading
from collections.abc import Iterator

from .worker import run_case

CHUNK_TARGET_S = 0.25
"""Work handed to a worker at once [s of measured case time]: chunks amortise the cost of a
hand-out (pickling, a round trip) for short cases; long cases go one at a time."""
CHUNKS_PER_WORKER = 4
"""At least this many chunks per worker remain queued, so the last chunks balance the load."""
PRELOAD = ("photoporo", "photoporo.sweeps", "photoporo.model", "photoporo.results.dataset")
"""Modules imported once before the workers start: by this process before it forks them, or
by the ``forkserver`` before it forks them."""

_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _other_threads() -> list[threading.Thread]:
    """Python threads other than this one that could hold a lock when we fork.

    tqdm's monitor thread is left out: it sleeps between checks of open bars, and the workers
    never use tqdm.
    """
    try:
        from tqdm._monitor import TMonitor
    except ImportError:  # pragma: no cover - tqdm is a dependency
        TMonitor = ()  # noqa: N806
    me = threading.current_thread()
    return [t for t in threading.enumerate() if t is not me and not isinstance(t, TMonitor)]


def start_method() -> str:
    """``fork`` on Linux with no other thread running, else ``forkserver`` on POSIX, else
    ``spawn``."""
    methods = multiprocessing.get_all_start_methods()
    if sys.platform.startswith("linux") and "fork" in methods and not _other_threads():
        return "fork"
    if os.name == "posix" and sys.platform != "darwin" and "forkserver" in methods:
        return "forkserver"
    return "spawn"


def _watch_process(pid: int) -> None:
    """Exit this process (from a daemon thread) as soon as process ``pid``, the sweep's, ends.

    It waits on a pidfd of ``pid`` (Linux >= 5.3), else on multiprocessing's sentinel of the
    process that started this one (a pipe or handle that closes when that process dies: the
    sweep's process under spawn and forkserver). Never ``os.kill(pid, 0)``, which on Windows
    would terminate the process.
    """
    try:
        fd = os.pidfd_open(pid)  # readable once the process ends
    except (AttributeError, OSError):
        fd = None
    parent = multiprocessing.parent_process()
    if fd is None and parent is None:  # pragma: no cover - nothing to wait on
        return

    def watch() -> None:
        if fd is not None:
            import select

            select.select([fd], [], [])
        else:  # pragma: no cover - not Linux
            from multiprocessing.connection import wait

            wait([parent.sentinel])
        os._exit(1)

    threading.Thread(target=watch, name="photoporo-parent-watch", daemon=True).start()


def _die_with_parent(parent_pid: int, direct: bool) -> None:
    """Worker initializer: exit when the sweep's process dies.

    Args:
        parent_pid: the pid of the sweep's process.
        direct: whether that process is our parent (``fork``, ``spawn``); with
            ``forkserver`` the parent is the server, which outlives the sweep while any
            worker runs, so a thread watches the sweep's process instead.
    """
    if direct and sys.platform.startswith("linux"):
        import ctypes

        pr_set_pdeathsig = 1
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGKILL))
        if os.getppid() != parent_pid:
            os._exit(1)  # the parent died before the death signal was armed
    else:
        _watch_process(parent_pid)


def run_chunk(items, runner, keep):
    """Run a list of ``(params, numerics)`` in one worker; a list of ``run_case`` results."""
    return [run_case(p, n, runner, keep) for p, n in items]


@contextlib.contextmanager
def _single_threaded_children() -> Iterator[None]:
    """Spawned workers get one BLAS/OpenMP thread each (as Dask's nannies do), so that N
    processes do not oversubscribe the CPUs; variables the user set are kept."""
    added = [v for v in _THREAD_VARIABLES if v not in os.environ]
    for v in added:
        os.environ[v] = "1"
    try:
        yield
    finally:
        for v in added:
            os.environ.pop(v, None)


def _context(method: str):
    ctx = multiprocessing.get_context(method)
    if method == "forkserver":
        ctx.set_forkserver_preload(list(PRELOAD))
    elif method == "fork":  # import once here: every worker inherits it
        import importlib

        for name in PRELOAD:
            importlib.import_module(name)
    return ctx


def chunk_size(pending: int, workers: int, mean_case_s: float | None) -> int:
    """Cases per hand-out: ``CHUNK_TARGET_S`` of work, leaving ``CHUNKS_PER_WORKER`` chunks per
    worker; one case while no case time has been measured yet."""
    if mean_case_s is None:
        return 1
    cap = max(1, math.ceil(pending / (CHUNKS_PER_WORKER * workers)))
    return max(1, min(cap, int(CHUNK_TARGET_S / max(mean_case_s, 1e-6))))


def _failed(exc: BaseException) -> tuple[dict, None]:
    # The worker itself died (not an error of the runner): not recorded, so that a rerun
    # retries the case.
    return {"status": "failed", "error_type": type(exc).__name__, "error_message": str(exc)}, None


def iter_processes(todo, runner, keep, workers, *, method: str | None = None,
                   mean_case_s: float | None = None, info: dict | None = None,
                   while_waiting=None):
    """Run the cases on a pool of ``workers`` local processes started once for all of them.

    Yields ``(case, (record, dataset))`` as chunks finish. ``mean_case_s`` [s], when known,
    sizes the first chunks. ``info["executor"]`` is set to the pool's description.
    ``while_waiting()`` is called once, after the first chunks are handed out.
    """
    method = method or start_method()
    if info is not None:
        info["executor"] = f"processes x{workers} ({method})"
    ctx = _context(method)
    pending = collections.deque(todo)
    running: dict[cf.Future, list] = {}
    done_s, done_n = 0.0, 0
    with _single_threaded_children(), cf.ProcessPoolExecutor(
            max_workers=workers, mp_context=ctx, initializer=_die_with_parent,
            initargs=(os.getpid(), method != "forkserver")) as pool:
        broken: BaseException | None = None

        def fill() -> None:
            nonlocal broken
            while pending and len(running) < 2 * workers and broken is None:
                mean = done_s / done_n if done_n else mean_case_s
                size = chunk_size(len(pending), workers, mean)
                chunk = [pending.popleft() for _ in range(min(size, len(pending)))]
                try:
                    fut = pool.submit(run_chunk, [(c.params, c.numerics) for c in chunk],
                                      runner, keep)
                except cf.BrokenExecutor as exc:  # a worker died: the pool takes no more
                    broken = exc
                    pending.extendleft(reversed(chunk))
                    return
                running[fut] = chunk

        try:
            fill()
            if while_waiting is not None:
                while_waiting()
            while running:
                finished, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED)
                for fut in finished:
                    chunk = running.pop(fut)
                    exc = fut.exception()
                    if exc is not None:
                        if isinstance(exc, cf.BrokenExecutor):
                            broken = exc
                        for case in chunk:
                            yield case, _failed(exc)
                        continue
                    for case, out in zip(chunk, fut.result(), strict=True):
                        done_s += float(out[0].get("elapsed_s", 0.0))
                        done_n += 1
                        yield case, out
                fill()
            while pending:  # never handed out: the pool broke
                yield pending.popleft(), _failed(broken)
        finally:
            for fut in running:
                fut.cancel()
