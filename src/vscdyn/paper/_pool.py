"""Running the reproduction's jobs: worker processes (one per core) and progress.

``work(name, machines, dt, tf, out_dir, shared, slot)`` runs one scenario and writes the
simulated time into ``shared[slot]`` as it goes; the parent polls those slots to show progress
(a tqdm bar when tqdm is installed, else a plain line per finished run).
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, wait
from multiprocessing import get_context
from typing import Any

from .._threads import single_threaded_blas


def run_jobs(work: Callable[..., dict[str, Any]], jobs: list[tuple[str, float, str | None]],
             machines: str, tf: float, progress: bool, workers: int | None
             ) -> dict[tuple[str, float], dict[str, Any]]:
    """Run the jobs in worker processes, showing progress (tqdm if installed, else lines)."""
    nw = max(1, min(workers or os.cpu_count() or 1, len(jobs)))
    total = tf * len(jobs)
    bar = _Progress(total, progress)
    done: dict[tuple[str, float], dict[str, Any]] = {}
    if nw == 1:
        for k, (name, dt, out) in enumerate(jobs):
            def cb(t: float, k: int = k) -> None:
                bar.update(k, t)

            res = _work_inline(work, name, machines, dt, tf, out, cb)
            done[(name, dt)] = res
            bar.finish_job(k, name, res)
        bar.close()
        return done
    ctx = get_context("fork") if hasattr(os, "fork") else get_context()
    shared = ctx.Array("d", len(jobs), lock=False)
    with ProcessPoolExecutor(max_workers=nw, mp_context=ctx, initializer=_init_worker,
                             initargs=(shared,)) as pool:
        futs = {pool.submit(_work_shared, work, name, machines, dt, tf, out, k): (k, name, dt)
                for k, (name, dt, out) in enumerate(jobs)}
        pending = set(futs)
        while pending:
            finished, pending = wait(pending, timeout=0.25)
            for k in range(len(jobs)):
                bar.update(k, shared[k])
            for f in finished:
                k, name, dt = futs[f]
                res = f.result()
                done[(name, dt)] = res
                bar.finish_job(k, name, res)
    bar.close()
    return done


_SHARED: Any = None


def _init_worker(shared: Any) -> None:
    global _SHARED
    _SHARED = shared
    single_threaded_blas()


def _work_shared(work: Callable[..., dict[str, Any]], name: str, machines: str, dt: float,
                 tf: float, out: str | None, slot: int) -> dict[str, Any]:
    return work(name, machines, dt, tf, out, _SHARED, slot)


def _work_inline(work: Callable[..., dict[str, Any]], name: str, machines: str, dt: float,
                 tf: float, out: str | None, cb: Callable[[float], None]) -> dict[str, Any]:
    class _Slot:
        def __setitem__(self, k: int, t: float) -> None:
            cb(t)

    return work(name, machines, dt, tf, out, _Slot(), 0)


class _Progress:
    """Progress over simulated seconds of all runs: a tqdm bar, or a line per finished run."""

    def __init__(self, total: float, enabled: bool):
        self.enabled = enabled
        self.done: dict[int, float] = {}
        self.bar = None
        self.t0 = time.perf_counter()
        if enabled and sys.stderr.isatty():  # a bar on a terminal; plain lines in logs
            try:
                from tqdm import tqdm

                self.bar = tqdm(total=round(total, 3), unit="s sim", desc="paper3m",
                                leave=True, bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} "
                                "{unit} [{elapsed}<{remaining}]")
            except ImportError:
                self.bar = None

    def update(self, k: int, t: float) -> None:
        self.done[k] = max(self.done.get(k, 0.0), float(t))
        if self.bar is not None:  # update() redraws at most every mininterval (0.1 s)
            self.bar.update(round(sum(self.done.values()), 3) - self.bar.n)

    def finish_job(self, k: int, name: str, res: dict[str, Any]) -> None:
        if not self.enabled:
            return
        line = (f"{name}: {res['status']} in {res['stats']['wall_s']:.1f} s "
                f"({res['stats'].get('steps', '?')} steps)")
        if self.bar is not None:
            self.bar.write(line)
        else:
            print(f"[{time.perf_counter() - self.t0:6.1f} s] {line}", flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
