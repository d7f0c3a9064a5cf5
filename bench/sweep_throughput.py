"""Sweep throughput: points per minute with 1 and 2 local workers and a 2-worker Dask cluster.

Each point is :func:`vscdyn.analysis.sweep.demo.smib_cct_point`: a critical clearing time
by bisection (about 12 swing-equation integrations with DOP853), roughly 0.2-0.5 s of
CPU work.  Timings are the wall time of ``run_sweep`` (worker start-up included; the
Dask cluster itself is started before the clock starts).  The configurations are run
``--repeats`` times in turn and the best rate of each is kept, which damps the effect of
other load on the machine; the 1-minute load average is printed alongside, and so are
the mean number of points in progress (sum of per-point wall times / total wall time)
and the CPU cores actually obtained (sum of per-point CPU times / total wall time): on a
machine whose cores are busy with other work a second worker cannot speed anything up.

    python bench/sweep_throughput.py [--points 32] [--repeats 2] [--skip-dask]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from vscdyn.analysis.sweep import run_sweep  # noqa: E402


def points(n: int) -> list[dict[str, float]]:
    """``n`` SMIB cases with loadings from 0.5 to 0.95 pu (all have a finite CCT)."""
    return [
        {"smib.pm": 0.5 + 0.45 * i / max(n - 1, 1), "smib.H": 5.0, "smib.pmax_fault": 0.3}
        for i in range(n)
    ]


def timed(label: str, n: int, **kwargs: object) -> tuple[float, list[dict]]:
    from vscdyn.analysis.sweep.demo import smib_cct_point

    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        res = run_sweep(points(n), smib_cct_point, out, progress=False, **kwargs)  # type: ignore[arg-type]
        wall = time.perf_counter() - t0
    bad = [r for r in res.rows if r["status"] != "ok"]
    if bad:
        raise SystemExit(f"{label}: {len(bad)} points failed, first: {bad[0]['error']}")
    rate = 60.0 * n / wall
    busy = sum(r["elapsed_s"] for r in res.rows) / wall  # points in progress on average
    cores = sum(r["cpu_s"] for r in res.rows) / wall  # CPU seconds obtained per second
    print(
        f"{label:<28s} {n:3d} pts {wall:6.2f} s {rate:7.1f} pts/min | concurrency {busy:4.2f}"
        f" | CPU cores obtained {cores:4.2f} | {sum(r['cpu_s'] for r in res.rows) / n:.3f}"
        " CPU-s/pt"
    )
    volatile = ("elapsed_s", "worker", "cpu_s")
    return rate, [{k: v for k, v in r.items() if k not in volatile} for r in res.rows]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=32)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--skip-dask", action="store_true")
    args = ap.parse_args()
    n = args.points
    distributed = None
    if not args.skip_dask:
        try:
            import distributed
        except ImportError:
            print("dask.distributed not installed: skipping the Dask runs")
    best: dict[str, float] = {}
    ref: list[dict] | None = None
    for rep in range(args.repeats):
        load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
        print(f"-- repeat {rep + 1}: cpu_count={os.cpu_count()}, load average (1 min) {load:.2f}")
        for key, workers in (("1 worker", 1), ("2 workers", 2)):
            rate, rows = timed(f"local, {key}", n, workers=workers)
            best[key] = max(best.get(key, 0.0), rate)
            ref = ref or rows
            assert rows == ref, f"{key}: results differ from the first run"
        if distributed is not None:
            with (
                distributed.LocalCluster(
                    n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
                ) as cluster,
                distributed.Client(cluster) as client,
            ):
                rate, rows = timed("dask LocalCluster, 2 workers", n, scheduler=client)
            best["dask 2"] = max(best.get("dask 2", 0.0), rate)
            assert rows == ref, "Dask results differ from the in-process ones"
    print("best rates [pts/min]: " + ", ".join(f"{k}: {v:.1f}" for k, v in best.items()))
    print(f"speed-up local 2 workers / 1 worker: {best['2 workers'] / best['1 worker']:.2f}x")
    if "dask 2" in best:
        print(
            f"speed-up dask 2 workers / 1 worker: {best['dask 2'] / best['1 worker']:.2f}x; "
            f"dask / local 2 workers: {best['dask 2'] / best['2 workers']:.2f}x"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
