"""A child process for the interruption tests: runs slow jobs, flushing each result.

    python jobs_script.py OUT_FILE N_JOBS SECONDS [WORKERS]

Prints "ready PID..." (its worker pids) once the first job has finished, so that the test
knows when to send its signal; exits 130 on SIGINT and 143 on SIGTERM like the CLI.
"""

import os
import signal
import sys
import time

from vscdyn.errors import Terminated
from vscdyn.jobs import run_jobs, terminate_on_sigterm


def slow(arg):
    time.sleep(arg)
    return os.getpid()


def main() -> int:
    signal.signal(signal.SIGINT, signal.default_int_handler)  # a background job ignores it
    out, n, secs = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    workers = int(sys.argv[4]) if len(sys.argv) > 4 else 2
    seen = []

    def on_result(r):
        with open(out, "a") as fh:
            fh.write(f"{r.key} {r.value}\n")
        seen.append(r.value)
        if len(seen) == 1:
            print("ready", flush=True)

    try:
        with terminate_on_sigterm():
            run_jobs(slow, [(i, secs if i else 0.05) for i in range(n)], workers=workers,
                     on_result=on_result)
    except Terminated as exc:
        return 128 + exc.signum
    except KeyboardInterrupt:
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())


def square(x):
    return x * x


def fail_on_odd(x):
    if x % 2:
        raise ValueError(f"odd {x}")
    return x


def crash(x):
    if x == 1:
        os._exit(3)  # a worker that dies (segfault, OOM kill)
    return x


def unpicklable(x):
    return lambda: x


def freeze_count(_arg):
    """The number of objects in this worker's permanent generation (``gc.freeze``)."""
    import gc

    return gc.get_freeze_count()
