"""The warm-up of the paper job's workers (:mod:`._preload` runs it in the process their
worker pool forks them from): the study's modules, matplotlib for the figures, and one
scenario of each kernel structure built once (:func:`warm`), so that each worker forked from
that process starts with the models traced, their generated kernels imported and the
machine code numba's cache holds loaded, instead of doing it again in each worker (or
importing matplotlib for its figures).

Kernels the cache does not hold (a first run after an install) are either left to the
workers (:func:`vscdyn.compile.kernels.load_only`: two of them then compile different ones
at the same time), or, with ``defer``, handed to low-priority background compilers for later
runs (:mod:`vscdyn.compile.background`) while the models they belong to run on the numpy
path for the whole job (:func:`vscdyn.compile.kernels.defer_uncached`): numba's compilation
of the UPFC's kernels costs more than the job's runs.

Then, with every kernel in the cache, one short job is rehearsed (:data:`REHEARSAL`: a run
of the first scenario through the fault and the whole of a run's job on it: CSV excepted,
series, energy, metrics, modes), so that what a process does the first time it simulates
and analyses (the compiled step's driver loaded, LAPACK's routines looked up, the
interpreter's first passes over that code) is done once here, not in each worker's first
job.

Building a scenario is deterministic and the built systems and the rehearsal's results are
thrown away; a worker builds its own from the same data (the damping scenarios' case and
power flow, kept per process, are the ones it would compute itself: they do not go through
the kernels), so nothing it computes depends on this warm-up.
"""

from __future__ import annotations

from vscdyn.compile import background, kernels, stepper

from . import figure_jobs, tuning  # noqa: F401 - imported for the workers
from .runs import RunSpec, build_any, work
from .settings import DT, default_machines

#: scenarios that hold every kernel structure of the job between them (each model's options
#: and instance count; the parameters are data): the damping scenarios' steady states are
#: kept per process, so their builds also spare the workers those power flows
WARM = ("ef_tef", "ef_pod", "pi_tef", "no_upfc")

#: the rehearsed job's length (s): through the fault, and past the 600 samples above which
#: the swing metrics' mode fit resamples the record
REHEARSAL = 7.0

_DONE: set[str] = set()


def warm(machines: str | None = None, defer: bool = False) -> background.Background | None:
    """Build the scenarios of :data:`WARM` once in this process (again: nothing), loading the
    cached kernels. Kernels not cached: with ``defer``, handed to background compilers (which
    are returned; the caller detaches or stops them), their models on the numpy path;
    without, none compiled, and nothing built at all on an empty kernel cache (told by the
    network product's kernel, which every compiled run uses): there the workers trace and
    compile in parallel what this process would trace alone."""
    if not kernels.numba_available():
        return None
    machines = machines or default_machines()
    if machines in _DONE:
        return None
    if not defer and not kernels.is_cached(kernels.network_kernel()):
        return None
    _DONE.add(machines)
    before = set(kernels.DEFERRED)
    with kernels.defer_uncached() if defer else kernels.load_only():
        built = [build_any(name, machines) for name in WARM]
        if all(_compiled(b) for b in built) and stepper.driver_cached():
            _rehearse(machines)  # (within the block: it compiles nothing either)
    new = {k: c for k, c in kernels.DEFERRED.items() if k not in before}
    if not new:
        return None
    # a later job in this process warms up again while those kernels may still be compiling
    # (it defers them again instead of waiting for the low-priority compilers' locks)
    _DONE.discard(machines)
    bg = background.start(list(new.values()), kernels.cache_dir(), step=True)
    if bg is None:  # no compiler could start: the job compiles them itself (and says so)
        for k in new:
            kernels.DEFERRED.pop(k, None)
    return bg


def _compiled(built) -> bool:
    """Every model of a built system on a compiled kernel (none left on the numpy path)."""
    ev = getattr(built.system, "evaluator", None)
    return ev is not None and not ev.fallback


def _rehearse(machines: str) -> None:
    """One short job of :data:`WARM`'s first scenario (:func:`.runs.work`, no CSV), its
    results thrown away; a failure is ignored (a warm-up only: the jobs report their own)."""
    try:
        work(RunSpec(WARM[0], machines, DT, REHEARSAL, None))
    except Exception:  # noqa: BLE001, S110
        pass


def figures() -> None:
    """matplotlib's figure, axes and Agg modules imported for the figure jobs, without pyplot
    and without choosing a backend: this may be the caller's own process (workers forked from
    it), whose backend is its own. The figure jobs need no more: they draw on their own Agg
    canvases (:mod:`vscdyn.plot.batch`), never through pyplot, and write the PNGs with
    :mod:`vscdyn.plot.png`."""
    import matplotlib.axes  # noqa: F401
    import matplotlib.backends.backend_agg  # noqa: F401
    import matplotlib.figure  # noqa: F401
    import matplotlib.ticker  # noqa: F401

    import vscdyn.plot.png  # noqa: F401
