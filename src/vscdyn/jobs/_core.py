"""``run_jobs``: the loop shared by every backend (see the package docstring)."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import dataclass
from typing import Any

from ..errors import VscdynError
from ._call import call, error_text
from ._progress import Progress

__all__ = ["JobResult", "run_jobs", "default_workers"]

BACKENDS = ("local", "inline", "dask")


@dataclass
class JobResult:
    """One job's outcome: ``value`` = ``fn(arg)``, or ``error`` = ``"ExcType: message"``."""

    key: Any
    value: Any = None
    error: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None


def default_workers() -> int:
    """Local worker processes when ``workers=None``: the number of usable cores."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _check(workers: Any, backend: str, scheduler: Any) -> None:
    if backend not in BACKENDS:
        raise VscdynError(f"run_jobs: backend={backend!r}; use one of {', '.join(BACKENDS)}.")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise VscdynError(f"run_jobs: workers={workers!r} must be a positive integer "
                          "(or None for one per core).")
    if backend == "dask" and scheduler is None:
        raise VscdynError("run_jobs: backend='dask' needs scheduler= (an address such as "
                          "tcp://host:8786 or a distributed.Client).")


def run_jobs(fn: Callable[[Any], Any], items: Iterable[tuple[Any, Any]], *,
             workers: int | None = None, backend: str = "local", scheduler: Any = None,
             progress: Any = None, on_result: Callable[[JobResult], Any] | None = None,
             label: str = "jobs", max_in_flight: int | None = None,
             preload: tuple[str, ...] = ()) -> list[JobResult]:
    """Run ``fn(arg)`` for every ``(key, arg)`` of ``items``; results in item order.

    See :mod:`vscdyn.jobs`. When ``on_result`` returns items ``(key, arg)``, they are run
    too, after those queued before them, and their results appended. ``max_in_flight``
    bounds the jobs submitted but not finished (default: twice the worker slots), so that an
    interruption loses little work.
    ``preload``: modules imported once for the local workers, besides ``fn``'s own, so
    that each worker does not import them again: by this process before it forks them, or
    by their fork server (:func:`._local.start_method`).
    """
    if scheduler is not None and backend == "local":
        backend = "dask"
    _check(workers, backend, scheduler)
    jobs = list(items)
    results: list[JobResult | None] = [None] * len(jobs)
    bar = Progress(progress, len(jobs), label)

    def finish(i: int, value: Any, error: str | None) -> None:
        r = JobResult(jobs[i][0], value, error)
        results[i] = r
        bar.update(error is not None)
        more = on_result(r) if on_result is not None else None
        if more:  # follow-up jobs, queued behind the others
            more = list(more)
            jobs.extend(more)
            results.extend([None] * len(more))
            bar.grow(len(more))

    try:
        nw = workers if workers is not None else default_workers()
        if backend == "inline" or (backend == "local" and min(nw, len(jobs)) <= 1):
            i = 0
            while i < len(jobs):  # (grows when on_result adds jobs)
                finish(i, *call(fn, jobs[i][1]))
                i += 1
        elif backend == "local":
            from ._local import LocalPool

            mods = (*_module_of(fn), *preload)
            _run_pool(LocalPool(min(nw, len(jobs)), mods), fn, jobs, finish, max_in_flight)
        else:
            from ._dask import run_dask

            run_dask(scheduler, fn, jobs, finish, max_in_flight)
    finally:
        bar.close()
    return [r for r in results if r is not None]


def _module_of(fn: Any) -> tuple[str, ...]:
    """The module of this package that defines ``fn`` (a function, a partial of one, a
    callable instance); none for a function of a script or of another package, whose import
    in the fork server could do anything."""
    fn = getattr(fn, "func", fn)
    mod = getattr(fn, "__module__", None) or getattr(type(fn), "__module__", None)
    return (mod,) if isinstance(mod, str) and mod.startswith("vscdyn.") else ()


def _run_pool(pool: Any, fn: Callable[[Any], Any], jobs: list[tuple[Any, Any]],
              finish: Callable[[int, Any, str | None], None], max_in_flight: int | None) -> None:
    window = max_in_flight or 2 * pool.slots
    inflight: dict[Any, int] = {}
    nxt = 0  # the next job to submit (``jobs`` grows with follow-up jobs)
    clean = False
    try:
        while True:
            while len(inflight) < window and nxt < len(jobs):
                inflight[pool.submit(call, fn, jobs[nxt][1])] = nxt
                nxt += 1
            if not inflight:
                break
            done, _ = wait(list(inflight), timeout=0.5, return_when=FIRST_COMPLETED)
            for fut in done:
                i = inflight.pop(fut)
                try:
                    value, err = fut.result()
                except Exception as exc:  # noqa: BLE001 - a crashed worker, an unpicklable value
                    value, err = None, error_text(exc)
                finish(i, value, err)
        clean = True
    except BaseException:
        # interrupted: hand over what has finished, then end the workers at once
        for fut, i in list(inflight.items()):
            if fut.done() and not fut.cancelled():
                try:
                    finish(i, *fut.result())
                except BaseException:  # noqa: BLE001 - nothing more to save from this one
                    pass
        raise
    finally:
        if clean:
            pool.close()
        else:
            pool.kill()
