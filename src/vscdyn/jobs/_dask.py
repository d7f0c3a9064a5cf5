"""The Dask backend of :func:`vscdyn.jobs.run_jobs`."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..errors import VscdynError
from ._call import call, error_text


def _client(scheduler: Any) -> tuple[Any, bool]:
    try:
        import distributed
    except ImportError:
        raise VscdynError("running jobs on Dask needs the package 'distributed'; install it "
                          "with `pip install vscdyn[dask]` (or `pip install distributed`)."
                          ) from None
    if isinstance(scheduler, distributed.Client):
        return scheduler, False
    try:
        return distributed.Client(scheduler), True
    except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, ValueError...
        raise VscdynError(f"cannot connect to the Dask scheduler {scheduler!r} "
                          f"({type(exc).__name__}: {exc}); start it (dask scheduler / dask "
                          "worker) or pass a distributed.Client.") from None


def run_dask(scheduler: Any, fn: Callable[[Any], Any], jobs: list[tuple[Any, Any]],
             finish: Callable[[int, Any, str | None], None], max_in_flight: int | None) -> None:
    import distributed

    client, own = _client(scheduler)
    nthreads = client.nthreads()
    slots = max(1, sum(nthreads.values())) if nthreads else 1
    window = max_in_flight or 2 * slots
    inflight: dict[Any, int] = {}
    nxt = 0  # the next job to submit (``jobs`` grows with follow-up jobs)
    try:
        while True:
            while len(inflight) < window and nxt < len(jobs):
                inflight[client.submit(call, fn, jobs[nxt][1], pure=False)] = nxt
                nxt += 1
            if not inflight:
                break
            done = distributed.wait(list(inflight), return_when="FIRST_COMPLETED").done
            for fut in done:
                i = inflight.pop(fut)
                try:
                    value, err = fut.result()
                except Exception as exc:  # noqa: BLE001 - a lost worker, a pickling error
                    value, err = None, error_text(exc)
                finish(i, value, err)
    except BaseException:
        for fut, i in list(inflight.items()):
            if fut.status == "finished":
                try:
                    finish(i, *fut.result())
                except BaseException:  # noqa: BLE001
                    pass
        client.cancel(list(inflight))
        raise
    finally:
        if own:
            client.close()
