"""Execution backends with one interface (submit / wait for any / result / cancel).

* :class:`InlineBackend`: runs points one at a time in the calling process (workers=1).
* :class:`PoolBackend`: :class:`concurrent.futures.ProcessPoolExecutor` (forkserver/spawn).
* :class:`DaskBackend`: a ``distributed.Client`` (given, or connected to an address).

:func:`run_point` is the function shipped to the workers: it times one evaluation and
turns an ordinary exception into a ``failed`` record.  ``KeyboardInterrupt`` and other
non-``Exception`` errors are not caught, so they interrupt the sweep instead.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import socket
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

from ..errors import SweepError, optional_import
from ._io import STATUS_FAILED, STATUS_OK

__all__ = ["run_point", "InlineBackend", "PoolBackend", "DaskBackend"]

MAX_ERROR_CHARS = 2000


def _worker_name() -> str:
    if "distributed" in sys.modules:
        try:
            return str(sys.modules["distributed"].get_worker().address)
        except (ValueError, AttributeError):
            pass
    return f"{socket.gethostname()}:{os.getpid()}"


def _check_output(out: Any, reserved: frozenset[str]) -> dict[str, Any]:
    if not isinstance(out, Mapping):
        raise TypeError(f"evaluate returned {type(out).__name__}, expected dict[str, float]")
    clean: dict[str, Any] = {}
    for k, v in out.items():
        if not isinstance(k, str):
            raise TypeError(f"evaluate returned a non-string key {k!r}")
        if k in reserved:
            raise ValueError(f"metric name {k!r} clashes with a results column; rename it")
        if isinstance(v, bool):
            v = float(v)
        elif isinstance(v, int | float) or hasattr(v, "__float__"):
            v = float(v)
        else:
            raise TypeError(f"metric {k!r} = {v!r} is not a number")
        clean[k] = v
    return clean


def run_point(
    evaluate: Callable[[dict[str, Any]], Any],
    point_id: int,
    point: dict[str, Any],
    reserved: frozenset[str],
) -> dict[str, Any]:
    """Evaluate one point; return its results row (status ``ok`` or ``failed``)."""
    t0 = time.perf_counter()
    row: dict[str, Any] = {"point_id": point_id, **point}
    try:
        row.update(_check_output(evaluate(dict(point)), reserved))
        row["status"], row["error"] = STATUS_OK, None
    except Exception as exc:  # noqa: BLE001 - a failing point must not stop the sweep
        msg = "".join(traceback.format_exception_only(type(exc), exc)).strip()
        row["status"], row["error"] = STATUS_FAILED, msg[:MAX_ERROR_CHARS]
    row["elapsed_s"] = time.perf_counter() - t0
    row["worker"] = _worker_name()
    return row


class _Deferred:
    """A future whose call runs when :class:`InlineBackend` waits for it."""

    def __init__(self, fn: Callable[..., Any], args: tuple[Any, ...]) -> None:
        self.fn, self.args = fn, args
        self.value: Any = None
        self.ran = False

    def result(self) -> Any:
        if not self.ran:
            self.value = self.fn(*self.args)
            self.ran = True
        return self.value

    def done(self) -> bool:
        return self.ran


class InlineBackend:
    """Runs everything in the calling process, in submission order."""

    slots = 1
    name = "inline"

    def submit(self, fn: Callable[..., Any], *args: Any) -> _Deferred:
        return _Deferred(fn, args)

    def wait_any(self, futures: Iterable[_Deferred]) -> list[_Deferred]:
        first = next(iter(futures))
        first.result()
        return [first]

    @staticmethod
    def harvest(fut: _Deferred) -> Any:
        return fut.value if fut.ran else None

    def cancel(self, futures: Iterable[Any]) -> None:
        pass

    def close(self) -> None:
        pass


def _init_worker(env: dict[str, str]) -> None:
    # Ctrl-C is handled by the parent, which cancels the pool and stops the workers.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # a fork-server child inherits the server's environment; give it the parent's
    os.environ.clear()
    os.environ.update(env)


_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _mp_context() -> multiprocessing.context.BaseContext:
    """``forkserver`` where available (POSIX), else ``spawn``; never plain ``fork``.

    The fork server preloads this module (and so numpy/scipy and vscdyn), so workers of
    every pool after the first start in milliseconds instead of re-importing everything,
    and forking from a single-threaded server is safe even when this process runs threads
    (e.g. a Dask client).
    """
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload([__name__])
        return ctx
    return multiprocessing.get_context("spawn")


class PoolBackend:
    """Local worker processes (``forkserver``, or ``spawn`` where there is no fork).

    While the pool exists, ``OMP/OPENBLAS/MKL_NUM_THREADS`` default to ``worker_threads``
    in the environment that new workers inherit (variables already set are left alone),
    so N workers on N cores do not each start N BLAS threads (as Dask's nanny does).
    """

    name = "processes"

    def __init__(self, workers: int, worker_threads: int | None = 1) -> None:
        self.slots = workers
        self.cancelled = False
        self.saved_env: dict[str, str | None] = {}
        if worker_threads is not None:
            for var in _THREAD_VARS:
                if var not in os.environ:
                    self.saved_env[var] = None
                    os.environ[var] = str(worker_threads)
        self.pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=_mp_context(),
            initializer=_init_worker,
            initargs=(dict(os.environ),),
        )

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future[Any]:
        return self.pool.submit(fn, *args)

    def wait_any(self, futures: Iterable[Future[Any]]) -> list[Future[Any]]:
        return list(wait(list(futures), return_when=FIRST_COMPLETED).done)

    @staticmethod
    def harvest(fut: Future[Any]) -> Any:
        if fut.done() and not fut.cancelled() and fut.exception() is None:
            return fut.result()
        return None

    def cancel(self, futures: Iterable[Future[Any]]) -> None:
        self.cancelled = True
        for f in futures:
            f.cancel()
        self.pool.shutdown(wait=False, cancel_futures=True)
        terminate = getattr(self.pool, "terminate_workers", None)  # Python >= 3.14
        if callable(terminate):
            terminate()
        else:  # older Pythons: stop the running points too rather than waiting for them
            for proc in list(getattr(self.pool, "_processes", {}).values()):
                proc.terminate()

    def close(self) -> None:
        if not self.cancelled:
            self.pool.shutdown(wait=True, cancel_futures=True)
        for var in self.saved_env:
            os.environ.pop(var, None)
        self.saved_env.clear()


class DaskBackend:
    """A Dask distributed cluster; ``scheduler`` is an address or a ``distributed.Client``."""

    name = "dask"

    def __init__(self, scheduler: Any) -> None:
        self.distributed = optional_import("distributed", "running a sweep on Dask", "dask")
        if isinstance(scheduler, self.distributed.Client):
            self.client, self.own = scheduler, False
        else:
            try:
                self.client, self.own = self.distributed.Client(scheduler), True
            except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, ValueError...
                raise SweepError(
                    f"cannot connect to the Dask scheduler {scheduler!r} "
                    f"({type(exc).__name__}: {exc}); start it (dask scheduler / dask worker) "
                    "or pass a distributed.Client."
                ) from exc
        nthreads = self.client.nthreads()
        self.slots = max(1, sum(nthreads.values())) if nthreads else 1
        self.name = f"dask {self.client.scheduler.address}"

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        return self.client.submit(fn, *args, pure=False)

    def wait_any(self, futures: Iterable[Any]) -> list[Any]:
        return list(self.distributed.wait(list(futures), return_when="FIRST_COMPLETED").done)

    @staticmethod
    def harvest(fut: Any) -> Any:
        if fut.status == "finished":
            return fut.result()
        return None

    def cancel(self, futures: Iterable[Any]) -> None:
        self.client.cancel(list(futures))

    def close(self) -> None:
        if self.own:
            self.client.close()


def default_workers() -> int:
    """Number of local worker processes when ``workers=None``."""
    return max(1, os.cpu_count() or 1)
