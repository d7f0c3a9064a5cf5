"""Compiling and caching the generated kernels.

The generated source of a model (:mod:`vscdyn.compile.codegen`) is written to a file named by
its hash in the kernel cache directory (``$VSCDYN_CACHE_DIR``, else
``$XDG_CACHE_HOME/vscdyn/kernels``, else ``~/.cache/vscdyn/kernels``; a temporary directory if
none is writable) and imported from there, so that numba's own cache (``cache=True``) keeps
the machine code beside it: the first run after an install compiles (and says how long it
took), later runs load.

numba is optional (the ``fast`` extra): :func:`numba_available` is False when it cannot be
imported or when ``VSCDYN_COMPILE=0``; the evaluator then keeps the numpy path and says so once.
"""

from __future__ import annotations

import contextlib
import importlib.util
import multiprocessing
import os
import sys
import tempfile
import time
from pathlib import Path
from types import ModuleType

_NOTES: set[str] = set()
_MODULES: dict[str, ModuleType] = {}
_numba_ok: bool | None = None
#: seconds (wall and CPU) spent compiling or loading kernels in this process, not counting the
#: wait for another process compiling the same kernel, and how many were compiled or loaded
STATS = {"compile_s": 0.0, "compile_cpu_s": 0.0, "compiled": 0, "loaded": 0}


def note_once(key: str, message: str) -> None:
    """Print ``message`` on stderr the first time ``key`` is seen in this process."""
    if key in _NOTES:
        return
    _NOTES.add(key)
    flag = f"VSCDYN_NOTED_{key.upper()}"
    if multiprocessing.parent_process() is not None or os.environ.get(flag):
        return  # a worker of a job pool or its fork server: the process that started it says it
    os.environ[flag] = "1"  # (processes started from here inherit it)
    print(f"vscdyn: {message}", file=sys.stderr)


def enabled() -> bool:
    """False when the environment switches compilation off (``VSCDYN_COMPILE=0``)."""
    return os.environ.get("VSCDYN_COMPILE", "1").strip().lower() not in ("0", "no", "off",
                                                                        "false")


def numba_available() -> bool:
    """True when numba imports (and compilation is enabled); the first failure is noted."""
    global _numba_ok
    if not enabled():
        return False
    if _numba_ok is None:
        try:
            import numba  # noqa: F401
            _numba_ok = True
        except Exception as exc:  # ImportError, or a broken installation
            _numba_ok = False
            note_once("numba", f"numba is not available ({type(exc).__name__}: {exc}); the "
                      "residual and Jacobian are evaluated by the numpy path (slower); "
                      "install the 'fast' extra (pip install vscdyn[fast]) to compile them")
    return _numba_ok


def note_if_missing() -> None:
    """Say once, in this process, that numba is not installed (a cheap look-up: numba is not
    imported). The command line calls it, so the note comes once even when every
    simulation runs in worker processes (which stay silent)."""
    if enabled() and importlib.util.find_spec("numba") is None:
        note_once("numba", "numba is not available (not installed); the residual and Jacobian are "
                  "evaluated by the numpy path (slower); install the 'fast' extra (pip install "
                  "vscdyn[fast]) to compile them")


def cache_dir() -> Path:
    """The directory of the generated kernel sources and numba's cache of them."""
    env = os.environ.get("VSCDYN_CACHE_DIR")
    if env:
        cands = [Path(env)]
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        base = Path(xdg) if xdg else Path.home() / ".cache"
        cands = [base / "vscdyn" / "kernels"]
    uid = os.getuid() if hasattr(os, "getuid") else os.environ.get("USERNAME", "user")
    cands.append(Path(tempfile.gettempdir()) / f"vscdyn-kernels-{uid}")  # (no getuid: Windows)
    for d in cands:
        try:
            d.mkdir(parents=True, exist_ok=True)
            if os.access(d, os.W_OK):
                return d
        except OSError:
            continue
    raise OSError("no writable directory for the compiled kernels (set VSCDYN_CACHE_DIR)")


def load(name: str, digest: str, text: str) -> ModuleType:
    """The module of one generated source (written once, imported once per process)."""
    key = f"{name}_{digest}"
    mod = _MODULES.get(key)
    if mod is not None:
        return mod
    d = cache_dir()
    path = d / f"vscdyn_vk_{key.lower()}.py"
    if not path.exists() or path.read_text() != text:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    _write_bytecode(path)
    modname = f"vscdyn_vk_{key.lower()}"
    spec = importlib.util.spec_from_file_location(modname, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[modname] = mod  # numba's cache finds the functions' module by name
    spec.loader.exec_module(mod)  # our own generated file, never data
    _MODULES[key] = mod
    return mod


def _write_bytecode(path: Path) -> None:
    """Write the bytecode of a generated module beside it once (``__pycache__``, checked
    against the source's time and size by the import), even when Python writes none
    (``PYTHONDONTWRITEBYTECODE``): the sources of the larger models run to about 100 kB,
    which each process would otherwise compile again. Without it the import compiles."""
    import py_compile

    try:
        if not os.path.exists(importlib.util.cache_from_source(str(path))):
            py_compile.compile(str(path), doraise=True)
    except (OSError, py_compile.PyCompileError):
        pass


@contextlib.contextmanager
def compile_lock(fn, block: bool = True):
    """Hold an exclusive lock on ``fn``'s cache (a lock file per function of a generated
    module) while it compiles, so that processes started together (worker pools) compile a
    kernel once and the others load it. Yields False, without the lock, when ``block`` is
    False and another process holds it."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no lock, at worst compiled twice
        yield True
        return
    code = fn.py_func.__code__
    path = Path(code.co_filename).with_suffix(f".{code.co_name}.lock")
    try:
        f = open(path, "a")  # noqa: SIM115 - closed below
    except OSError:
        yield True
        return
    try:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | (0 if block else fcntl.LOCK_NB))
        except BlockingIOError:
            yield False
            return
        yield True
    finally:
        f.close()  # releases the lock


_LOAD_ONLY = False


def is_cached(fn) -> bool:
    """True when numba's cache holds machine code for ``fn`` (its index file exists; False
    when that cannot be told), so that calling it loads rather than compiles."""
    try:
        return os.path.exists(fn._cache._cache_file._index_path)
    except AttributeError:  # another numba's internals: say no
        return False


@contextlib.contextmanager
def load_only():
    """Within the block, the systems built load the kernels numba's cache holds and compile
    none: a model with a kernel not in the cache stays on the numpy path in them
    (:func:`uncached`). For a warm-up whose systems are thrown away (the fork server of a job
    pool: its workers inherit what it loaded, and compile the rest themselves, each a
    different one)."""
    global _LOAD_ONLY
    prev, _LOAD_ONLY = _LOAD_ONLY, True
    try:
        yield
    finally:
        _LOAD_ONLY = prev


#: the kernels left to the background compiler (:func:`defer_uncached`), by function, with
#: the calls that compile them: the models they belong to stay on the numpy path in this
#: process and in the processes forked from it, for the whole job, whenever the background
#: compiler finishes them (the job removes its entries when it ends)
DEFERRED: dict[str, tuple] = {}
_DEFER = False


def _key(fn) -> str:
    return f"{fn.py_func.__module__}.{fn.__name__}"


@contextlib.contextmanager
def defer_uncached():
    """Within the block, a model with a kernel that is neither in this process nor in numba's
    cache stays on the numpy path and its kernels not cached are added to :data:`DEFERRED`
    (to be compiled in the background, :mod:`.background`), instead of being compiled
    now."""
    global _DEFER
    prev, _DEFER = _DEFER, True
    try:
        yield
    finally:
        _DEFER = prev


def uncached(calls: list[tuple]) -> bool:
    """True when the model of ``calls`` (``(fn, *args)``, its kernels' first calls) stays on
    the numpy path: one of its kernels is in :data:`DEFERRED`, or, under :func:`load_only`
    or :func:`defer_uncached`, is neither in this process nor in numba's cache (calling it
    would compile it; :func:`defer_uncached` then adds it to :data:`DEFERRED`). Otherwise
    False."""
    if DEFERRED and any(_key(c[0]) in DEFERRED for c in calls):
        return True
    if not (_LOAD_ONLY or _DEFER):
        return False
    todo = [c for c in calls if not (len(c[0].signatures) or is_cached(c[0]))]
    if todo and _DEFER and not _LOAD_ONLY:
        DEFERRED.update((_key(c[0]), c) for c in todo)
    return bool(todo)


def timed_first_call(fn, *args, block: bool = True) -> bool:
    """Call ``fn`` once (compiling or loading it) and add the time to :data:`STATS`. With
    ``block`` False, return False without calling it when another process is compiling it."""
    before = len(fn.signatures)
    if before:  # compiled or loaded earlier in this process: no lock, nothing to time
        fn(*args)
        return True
    # in numba's cache: loaded without the lock (another process compiling or loading
    # another kernel of the module need not be waited for; at worst, a cache entry for
    # another signature, it compiles here once more)
    lock = contextlib.nullcontext(True) if is_cached(fn) else compile_lock(fn, block)
    with lock as got:
        if not got:
            return False
        t0, c0 = time.perf_counter(), time.process_time()
        fn(*args)
        dt, dc = time.perf_counter() - t0, time.process_time() - c0
    if len(fn.signatures) > before:
        STATS["compile_s"] += dt
        STATS["compile_cpu_s"] += dc
        stats = getattr(fn, "stats", None)
        hits = sum(stats.cache_hits.values()) if stats is not None else 0
        STATS["loaded" if hits else "compiled"] += 1
    return True


def first_calls(calls: list[tuple]) -> None:
    """:func:`timed_first_call` for each ``(fn, *args)``: first those no other process is
    compiling, then (waiting for them) the others, so that two processes that need the same
    kernels at once compile different ones."""
    pending = [c for c in calls if not timed_first_call(*c, block=False)]
    for c in pending:
        timed_first_call(*c)


NETWORK_SOURCE = '''"""The network product of vscdyn.compile (written by kernels.py)."""
import numpy as np
from numba import njit


@njit(cache=True)
def csr_matvec(indptr, indices, data, z, out):
    for r in range(indptr.size - 1):
        acc = 0.0
        for k in range(indptr[r], indptr[r + 1]):
            # an unsigned index: no negative-index wrap-around test in the inner loop
            acc += data[k] * z[np.uint64(indices[k])]
        out[r] = acc
'''


def network_kernel():
    """``csr_matvec(indptr, indices, data, z, out)``: ``out = A z`` for a CSR matrix ``A`` (the
    summation order of scipy's, so the result is the same to the bit)."""
    import hashlib

    mod = load("network", hashlib.sha1(NETWORK_SOURCE.encode()).hexdigest()[:16],
               NETWORK_SOURCE)
    return mod.csr_matvec
