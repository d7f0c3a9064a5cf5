"""Local worker processes that cannot outlive the process that started them.

The workers are forked from this process (:func:`start_method`) or from a fork server. Each
worker runs a daemon thread that checks every quarter second whether the parent (the
process that created the pool, not the fork server) is still alive, comparing its start time
on Linux so that a reused process id or a zombie counts as dead; when it is gone the worker
exits at once. A fork server and the resource tracker then see their pipes close and exit
too. Ctrl-C is ignored in the workers: the parent handles it and ends them.
"""

from __future__ import annotations

import contextlib
import importlib
import multiprocessing
import os
import signal
import sys
import threading
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from .._gc import frozen_for_fork, paused
from .._threads import single_threaded_blas

POLL_S = 0.25


def proc_start_time(pid: int) -> str | None:
    """Start time of a live process from ``/proc`` (None if gone, a zombie, or no /proc)."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as fh:
            data = fh.read()
    except OSError:
        return None
    fields = data[data.rfind(")") + 2:].split()
    if len(fields) < 20 or fields[0] in ("Z", "X"):
        return None
    return fields[19]


def parent_alive(pid: int, start: str | None) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    if start is not None:
        return proc_start_time(pid) == start
    return True


def _watch(pid: int, start: str | None) -> None:
    while True:
        time.sleep(POLL_S)
        if not parent_alive(pid, start):
            os._exit(1)


def init_worker(env: dict[str, str], parent: int, start: str | None) -> None:
    """Pool initializer: the parent's environment, one BLAS thread, the parent watchdog."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "SIGHUP"):  # a forked worker inherits the parent's handlers
        signal.signal(signal.SIGHUP, signal.SIG_DFL)
    # a fork-server child inherits the server's environment; give it the parent's
    os.environ.clear()
    os.environ.update(env)
    single_threaded_blas()
    threading.Thread(target=_watch, args=(parent, start), daemon=True,
                     name="vscdyn-parent-watch").start()


_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


#: ``VSCDYN_START_METHOD``: how the workers start (``fork``, ``forkserver`` or ``spawn``)
#: instead of the choice of :func:`start_method`
START_ENV = "VSCDYN_START_METHOD"


def start_method() -> str:
    """How the workers start: ``fork`` (forked from this process, which has imported
    everything the jobs need already) on Linux when this process runs no other Python
    thread; else ``forkserver`` where available (POSIX), else ``spawn``.

    Forking a process with a second thread that holds a lock (a Dask client, a progress
    thread) could leave the child stuck, so a process with threads gets the fork server,
    which is single-threaded. The BLAS libraries' own worker threads do not count: they stop
    around a fork (their ``pthread_atfork`` handlers).
    """
    env = os.environ.get(START_ENV, "").strip().lower()
    methods = multiprocessing.get_all_start_methods()
    if env in methods:
        return env
    if sys.platform.startswith("linux") and threading.active_count() == 1 and \
            threading.current_thread() is threading.main_thread():
        return "fork"
    return "forkserver" if "forkserver" in methods else "spawn"


def mp_context(preload: tuple[str, ...] = (), method: str | None = None
               ) -> multiprocessing.context.BaseContext:
    """The context of :func:`start_method` (or ``method``).

    Forked workers start with every module of this process and what it has loaded
    (compiled kernels included). The fork server instead preloads this package (and so
    numpy/scipy) and the modules ``preload`` names (the job function's module, what its jobs
    import), so the workers start without importing them again. The server is started by
    the first pool of the process: ``preload`` of a later pool adds nothing to it.
    """
    method = method or start_method()
    if method == "fork":
        return multiprocessing.get_context("fork")
    if method == "forkserver":
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(list(dict.fromkeys(("vscdyn.jobs._local", *preload))))
        return ctx
    return multiprocessing.get_context("spawn")


class LocalPool:
    """A :class:`ProcessPoolExecutor` whose workers can always be ended promptly."""

    def __init__(self, workers: int, preload: tuple[str, ...] = ()) -> None:
        env = dict(os.environ)
        for var in _THREAD_VARS:  # BLAS reads these at load time in a spawned worker
            env.setdefault(var, "1")
        pid = os.getpid()
        self.method = start_method()
        if self.method == "fork":
            # imported here once, before the workers are forked: the modules of this package
            # the caller names (the job function's, a study's warm-up), never one from data
            with paused():  # (long-lived objects only: see vscdyn._gc)
                for mod in preload:
                    if not mod.startswith("vscdyn."):
                        continue
                    try:
                        importlib.import_module(mod)
                    except ImportError:  # as the fork server does: the workers import it
                        pass
        self.pool = ProcessPoolExecutor(max_workers=workers,
                                        mp_context=mp_context(preload, self.method),
                                        initializer=init_worker,
                                        initargs=(env, pid, proc_start_time(pid)))
        self.slots = workers
        self._forked = False

    def submit(self, fn: Any, *args: Any) -> Any:
        if self.method != "fork":
            return self.pool.submit(fn, *args)
        # the first submission forks the workers: this process's objects frozen for it
        fork = frozen_for_fork() if not self._forked else contextlib.nullcontext()
        self._forked = True
        with fork, warnings.catch_warnings():  # Python >= 3.12 counts the BLAS threads
            warnings.filterwarnings("ignore", message=".*multi-threaded.*fork",
                                    category=DeprecationWarning)
            return self.pool.submit(fn, *args)

    def processes(self) -> list[Any]:
        procs = getattr(self.pool, "_processes", None) or {}
        return list(procs.values())

    def close(self) -> None:
        self.pool.shutdown(wait=True)

    def kill(self, grace: float = 0.5) -> None:
        """End every worker now (running jobs are lost); returns within about a second."""
        procs = self.processes()
        for f in procs:
            if f.is_alive():
                f.terminate()
        try:
            self.pool.shutdown(wait=False, cancel_futures=True)
        except Exception:  # noqa: BLE001 - a broken pool; the processes are ended below
            pass
        deadline = time.monotonic() + grace
        for f in procs:
            f.join(max(0.0, deadline - time.monotonic()))
            if f.is_alive():
                f.kill()
                f.join(0.2)
