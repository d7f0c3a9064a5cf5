"""What is imported once for the paper job's workers (:data:`.runs.PRELOAD`; by the process
that forks them, or by their fork server): the study's modules, matplotlib for the figures,
and one scenario of each kernel structure built once (:func:`warm`), so that each worker
forked from it starts with the models traced, their generated kernels imported and the
machine code numba's cache holds loaded, instead of doing it again in each worker (or
importing matplotlib for its figures). Kernels the cache does not hold are left to the
workers (:func:`vscdyn.compile.kernels.load_only`): two of them then compile different ones
at the same time.

Building a scenario is deterministic and the built systems are thrown away; a worker builds
its own from the same data (the damping scenarios' case and power flow, kept per process, are
the ones it would compute itself: they do not go through the kernels), so nothing it
computes depends on this warm-up. A failure here is ignored (the worker then does the work
itself, and reports any error with its job).
"""

from __future__ import annotations

from vscdyn.compile import kernels

from . import figure_jobs, tuning  # noqa: F401 - imported for the workers
from .runs import build_any
from .settings import default_machines

#: scenarios that hold every kernel structure of the job between them (each model's options
#: and instance count; the parameters are data): the damping scenarios' steady states are
#: kept per process, so their builds also spare the workers those power flows
WARM = ("ef_tef", "ef_pod", "pi_tef", "no_upfc")


def warm(machines: str | None = None) -> None:
    """Build the scenarios of :data:`WARM` once in this process, loading the cached kernels
    and compiling none. Nothing on an empty kernel cache (a first
    run after an install, told by the network product's kernel, which every run compiles):
    there the workers trace and compile in parallel what this process would trace alone."""
    if not kernels.numba_available() or not kernels.is_cached(kernels.network_kernel()):
        return
    machines = machines or default_machines()
    with kernels.load_only():
        for name in WARM:
            build_any(name, machines)


def figures() -> None:
    """matplotlib's pyplot on the Agg backend, imported for the figure jobs."""
    from vscdyn.plot import style

    style.batch()
    style.pyplot()


for _step in (warm, figures):
    try:
        _step()
    except Exception:  # noqa: BLE001, S110 - a warm-up only: the workers do the work themselves
        pass
