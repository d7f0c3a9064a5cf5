"""The one way to run many jobs: in this process, in local worker processes, or on Dask.

::

    from vscdyn.jobs import run_jobs
    results = run_jobs(fn, [(key, arg), ...], workers=2)       # list[JobResult], item order
    for r in results:
        r.key, r.value, r.error      # error = "ExcType: message" when fn(arg) raised

``fn(arg)`` runs once per item; ``fn`` and every ``arg`` must be picklable for the process
and Dask backends (a module-level function, a :func:`functools.partial` of one, a dataclass
instance with ``__call__``). An ordinary exception in ``fn`` becomes the job's ``error`` and
the other jobs go on; ``KeyboardInterrupt`` (Ctrl-C) and :class:`vscdyn.errors.Terminated`
(SIGTERM, see :func:`terminate_on_sigterm`) stop every job: the workers are ended, the
results so far have already been handed to ``on_result``, and the exception propagates.

Backends:

- ``"local"`` (default): a process pool, ``workers`` processes (default: the number of
  cores), each with one BLAS thread; with one worker or one job it runs inline. The workers
  are forked from this process on Linux when it runs no other thread (they start with what
  it has imported and loaded), else from a fork server (``forkserver`` where available, else
  ``spawn``), which imports ``fn``'s module (one of this package's) and the modules
  ``preload=`` names once; when forking from this process, it imports those modules itself
  first. Each worker watches the process that started it and exits within about a second
  when that process dies (even by SIGKILL), so no orphan keeps running.
- ``"inline"``: one job after the other in this process.
- ``"dask"``: ``scheduler`` is a Dask scheduler address or a ``distributed.Client``.

``progress``: ``None``/``False`` quiet; ``True`` or a label string: a tqdm bar when stderr is
a terminal (and tqdm is installed), else a plain line every few seconds; a callable is called
as ``progress(done, total)`` in this process after each job.
``on_result(result)`` is called in this process as each job ends (in completion order), for
example to flush results to disk incrementally.
"""

from __future__ import annotations

from ._core import JobResult, default_workers, run_jobs
from ._local import start_method
from ._signals import terminate_on_sigterm

__all__ = ["JobResult", "default_workers", "run_jobs", "start_method", "terminate_on_sigterm"]
