#!/usr/bin/env python
"""CPU time of the paper job's 13 figures, in the job and drawn again in one process.

    python bench/paper_figures_time.py [--out DIR] [--repeat 3] [--pngs DIR]

Runs ``vscdyn paper --out DIR`` in this process with the figure jobs' function wrapped (the
workers forked from this process inherit the wrapper): each figure job's CPU time in its
worker (``time.process_time``) is recorded with its arguments. Then the 13 figures are
drawn again here from those arguments, in the job's order: once (``first``: this process
has drawn none before) and ``--repeat`` times more (``best``). ``--pngs DIR`` keeps the
last drawing's files, to compare them with another tree's. Prints the load average.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=None,
                    help="the job's output folder (default: a temporary one)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--pngs", default=None, help="folder for the figures drawn again")
    a = ap.parse_args(argv)
    import pickle

    from vscdyn import cli
    from vscdyn.studies.paper3m import figure_jobs

    draw = figure_jobs.draw
    with tempfile.TemporaryDirectory() as tmp:
        rec = os.path.join(tmp, "jobs")
        os.makedirs(rec)

        def timed(group, out, fname, data):
            t = time.process_time()
            try:
                return draw(group, out, fname, data)
            finally:
                with open(os.path.join(rec, fname + ".pkl"), "wb") as fh:
                    pickle.dump((os.getpid(), time.process_time() - t, time.time(),
                                 (group, fname, data)), fh)

        figure_jobs.draw = timed
        load0 = os.getloadavg()[0]
        out = a.out or os.path.join(tmp, "paper")
        rc = cli.main(["paper", "--out", out])
        figure_jobs.draw = draw
        if rc not in (0, None):
            print(f"the paper job failed (exit {rc})", file=sys.stderr)
            return 1
        jobs = []
        for name in os.listdir(rec):
            with open(os.path.join(rec, name), "rb") as fh:
                jobs.append(pickle.load(fh))
        jobs.sort(key=lambda j: j[2])  # the order they ended in
        per_pid: dict[int, float] = {}
        for pid, dt, _end, _args in jobs:
            per_pid[pid] = per_pid.get(pid, 0.0) + dt
        print(f"in the job: {len(jobs)} figures, {sum(per_pid.values()):.3f} CPU-s "
              f"({', '.join(f'{v:.3f}' for v in per_pid.values())} by worker)")
        pngs = a.pngs or os.path.join(tmp, "pngs")
        os.makedirs(pngs, exist_ok=True)
        rounds = []
        for _ in range(1 + a.repeat):
            t0 = time.process_time()
            for _pid, _dt, _end, (group, fname, data) in jobs:
                figure_jobs.draw(group, pngs, fname, data)
            rounds.append(time.process_time() - t0)
        print(f"in one process: first {rounds[0]:.3f} CPU-s, then "
              f"{' '.join(f'{r:.3f}' for r in rounds[1:])} (best {min(rounds[1:]):.3f})")
    print(f"load average {load0:.2f} -> {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
