#!/usr/bin/env python
"""Time the paper reproduction: all five 20-s scenarios of ``paper3m`` (the target is 20 s wall
on a 2-core machine, the goal 3 s), or with ``--full`` the whole default job of
``vscdyn paper`` (half-step check, damping study and its tuning, figures; the goal 3 s wall
warm).

    PYTHONPATH=src python bench/paper_bench.py [--machines classical|detailed]
        [--dt 0.01] [--workers N] [--repeat N] [--profile] [--out DIR] [--full]

Prints one JSON object: wall time of the five scenarios run by
:func:`vscdyn.studies.paper3m.run_paper` (no dt check, no figures), the CPU time (which load
from other processes inflates less; the first run's includes the imports), each scenario's
own wall time and work counters (last run), the machine's load average, with ``--repeat N``
the best of N runs and each run's times, and with ``--profile`` the functions where one
scenario (``ef``) spends its time. With ``--full`` the CPU time is this process's plus its
workers' (forked from it: their whole CPU time; from a fork server: their jobs',
``workers_job_cpu_s``, the server's imports and warm-up not in it; ``--workers 1`` gives the
whole CPU time in one process),
and the kernel compilation the run did (``compile``; on an empty kernel cache, the kernels
left to the background compilers, whose models ran on the numpy path). ``--timeline``: when
each job ran and in which process (0: this one, the others: the workers).
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import pstats
import resource
import sys
import tempfile
import time


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--machines", default=None, help="classical or detailed (default: detailed"
                    " when available)")
    ap.add_argument("--dt", type=float, default=0.01)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--repeat", type=int, default=1, help="run the reproduction this many "
                    "times and report the best wall and CPU time (a loaded machine is noisy)")
    ap.add_argument("--profile", action="store_true", help="profile one scenario (ef)")
    ap.add_argument("--out", default=None, help="output folder (default: a temporary one)")
    ap.add_argument("--full", action="store_true", help="the whole default job of "
                    "`vscdyn paper` (dt check, damping study, figures)")
    ap.add_argument("--timeline", action="store_true", help="with --full: each job's start "
                    "and end (s from the start of the last run) and the process that ran it")
    args = ap.parse_args(argv)

    from vscdyn.studies.paper3m import run_paper
    from vscdyn.studies.paper3m.runs import run_scenario
    from vscdyn.studies.paper3m.settings import default_machines

    machines = args.machines or default_machines()
    out = args.out or tempfile.mkdtemp(prefix="paper_bench_")
    def cpu_time() -> float:
        return (resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
                + resource.getrusage(resource.RUSAGE_SELF).ru_utime)

    from vscdyn.jobs import start_method

    forked = start_method() == "fork"
    load0 = os.getloadavg()
    runs = []
    for k in range(max(1, args.repeat)):
        c0 = cpu_time() if k else 0.0  # the first run's CPU time includes the imports
        t0 = time.perf_counter()
        full = args.full
        tl: list = []
        m = run_paper(out, progress=False, machines=machines, dt=args.dt, check_dt=full,
                      damping=full, figures=full, workers=args.workers, timeline=tl)
        t_start = time.time() - (time.perf_counter() - t0)
        comp = m.get("compile", {})
        runs.append({"wall_s": time.perf_counter() - t0,
                     # forked workers are this process's children (waited for, so counted);
                     # a fork server's are not: their jobs' CPU is added
                     "cpu_s": cpu_time() - c0 + (0.0 if forked else
                                                 comp.get("workers_job_cpu_s", 0.0)),
                     "loadavg": os.getloadavg(), "compile": comp})
    wall = min(r["wall_s"] for r in runs)
    cpu = min(r["cpu_s"] for r in runs)
    report = {
        "machines": machines, "dt_s": args.dt, "scenarios": list(m["scenarios"]),
        "job": "full" if args.full else "five scenarios",
        "wall_s": wall, "cpu_s": cpu, "target_s": 3.0 if args.full else 20.0, "goal_s": 3.0,
        "within_target": wall < (3.0 if args.full else 20.0),
        "compile": runs[-1]["compile"], "loadavg_before": load0, "loadavg_after": os.getloadavg(),
        "runs": runs if len(runs) > 1 else None,
        "per_scenario": {n: {k: s["stats"].get(k) for k in ("wall_s", "steps", "nfev", "njev",
                                                             "nlu")}
                         for n, s in m["scenarios"].items()},
        "out": out,
    }
    if args.timeline:
        pids = sorted({p for _, p, _, _ in tl})
        report["timeline"] = [f"{pids.index(p)} {a - t_start:6.2f} {b - t_start:6.2f} {lab}"
                              for lab, p, a, b in sorted(tl, key=lambda x: x[2])]
    if args.profile:
        prof = cProfile.Profile()
        prof.enable()
        run_scenario("ef", machines, dt=args.dt)
        prof.disable()
        buf = io.StringIO()
        pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(15)
        report["profile_ef"] = buf.getvalue().splitlines()[:40]
    json.dump(report, sys.stdout, indent=2)
    print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
