#!/usr/bin/env python
"""Wall time of a command and the CPU time of its whole process tree (Linux).

    python bench/tree_time.py python -m vscdyn.cli paper --out DIR

This process becomes a child subreaper (``prctl(PR_SET_CHILD_SUBREAPER)``), so every
descendant that outlives its parent (a fork server, a resource tracker, a background
compiler) is handed to it and waited for: their CPU time is counted, and the time they
outlive the command is printed (``after``). ``/usr/bin/time`` counts only the descendants
their parents waited for. Prints one line: ``wall S cpu S (user S) rc N after K process(es)
(S s)``, and the load average before and after. The command's output goes to
``tree_time.err`` (stderr) in the current folder and nowhere (stdout).
"""

from __future__ import annotations

import ctypes
import os
import resource
import subprocess
import sys
import time

PR_SET_CHILD_SUBREAPER = 36


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    with open("tree_time.err", "w") as err:
        p = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=err)
        p.wait()
    t1 = time.perf_counter()
    left = 0
    while True:
        try:
            os.waitpid(-1, 0)
            left += 1
        except ChildProcessError:
            break
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    print(f"wall {t1 - t0:.2f} cpu {ru.ru_utime + ru.ru_stime:.2f} (user {ru.ru_utime:.2f}) "
          f"rc {p.returncode} after {left} process(es) ({time.perf_counter() - t1:.2f} s) "
          f"load {load0:.2f}-{os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
