"""The reproduction's worker processes run BLAS on one thread each (see vscdyn._threads)."""

from __future__ import annotations

from typing import Any

from threadpoolctl import threadpool_info

from vscdyn.paper._pool import run_jobs


def _blas_threads(name: str, machines: str, dt: float, tf: float, out: Any, shared: Any,
                  slot: int) -> dict[str, Any]:
    return {"name": name, "status": "completed", "stats": {},
            "threads": [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]}


def test_workers_use_one_blas_thread():
    done = run_jobs(_blas_threads, [("a", 0.01, None), ("b", 0.01, None)], "classical", 1.0,
                    progress=False, workers=2)
    threads = [t for r in done.values() for t in r["threads"]]
    assert threads and all(t == 1 for t in threads)
