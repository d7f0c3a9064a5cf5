"""The compiled TR-BDF2 step's Python side: when it applies, the arguments it is called with,
and the integrator state it shares with the Python path.

:class:`CompiledStepper` serves ``sim.simulate._run``: one call of
:func:`.stepkernel.trbdf2_step` per step does ``System.freeze_limits`` (its case with no
non-windup state near a limit), the two TR-BDF2 stages with the modified Newton iteration of
``Newton.solve`` (the same tolerance, rate estimate, LU age and refresh rules), the dense LU of
``M - d h J`` from the compiled Jacobian kernels, ``System.pin_crossings``' test,
``System.clip_limits`` and the finiteness check. Anything else (a crossing, a Newton
failure, a singular matrix) gives the step back: the stepper's state is as
before the call, it is handed to the Python integrator (:meth:`push`: the LU factors, their
key and age, the rate estimate, the predictor and the stage derivative) and the step is done
the Python way; :meth:`pull` takes the state back. The work counters are added to the
integrator's at the end (:meth:`flush`).

It applies to the ``trbdf2`` integrator with fixed steps, every block compiled, a system small
enough for a dense LU (:data:`STEP_DENSE_MAX`), numba available; ``VSCDYN_STEPPER=python``
keeps the Python path (the reference). A state near its limit: ``System.freeze_limits`` (its
general case, in Python) sets the held status, which the compiled step then uses.
"""

from __future__ import annotations

import contextlib
import functools
import os
import warnings

import numpy as np

from . import kernels
from .stepstatus import (  # noqa: F401
    CROSSED,
    FROZEN,
    NEAR_LIMIT,
    NEWTON_FAILED,
    NONFINITE,
    OK,
    SINGULAR,
)


def enabled() -> bool:
    """False when ``VSCDYN_STEPPER=python`` (the Python step everywhere)."""
    return os.environ.get("VSCDYN_STEPPER", "").strip().lower() != "python"


@functools.lru_cache(maxsize=1)
def kernel_module():
    """:mod:`.stepkernel` loaded from the kernel cache directory (as the generated kernels
    are: :func:`.kernels.load`), so that numba caches the driver there, with every other
    kernel, and not beside the package's sources (where an installation may not be
    writable, and where emptying ``VSCDYN_CACHE_DIR`` would not reach it)."""
    import hashlib
    from pathlib import Path

    from . import stepkernel

    text = Path(stepkernel.__file__).read_text(encoding="utf-8")
    rel = "from .stepstatus import"
    if rel not in text:  # pragma: no cover - a guard for edits of stepkernel's imports
        raise RuntimeError("stepkernel's import of stepstatus changed: update kernel_module")
    text = text.replace(rel, "from vscdyn.compile.stepstatus import")
    return kernels.load("stepkernel", hashlib.sha1(text.encode()).hexdigest()[:16], text)


class StepLU:
    """The stepper's LU factors for the Python integrator (``solve`` as ``DenseLU``'s):
    ``a`` LAPACK's factors transposed (a C array), ``piv`` its 1-based interchanges."""

    def __init__(self, a: np.ndarray, piv: np.ndarray):
        self.a, self.piv, self._solve = a, piv, kernel_module().lu_solve

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.ascontiguousarray(b, dtype=float)
        x = np.empty_like(b)
        self._solve(self.a, self.piv, b, x)
        return x


#: up to this many variables the compiled step applies, with its dense LU; above
#: ``DENSE_LU_MAX`` (99) the run's Python steps then factor dense too (``Newton.dense``).
#: Measured (docs/performance.md 7.3): twice as fast as the Python step with KLU at 100 and
#: 110 variables, 1.5 times slower at 158 (the dense solves)
STEP_DENSE_MAX = 120

_ENTRY: dict[tuple, object] = {}  # the driver's entry point by argument types, per process


@contextlib.contextmanager
def _compile_lock():
    """An exclusive lock on the driver's compilation (a file in the kernel cache directory),
    tried without waiting: yields False when another process holds it."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no lock
        yield True
        return
    try:
        f = open(kernels.cache_dir() / "stepkernel.lock", "a")  # noqa: SIM115 - closed below
    except OSError:
        yield True
        return
    try:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            yield False
            return
        yield True
    finally:
        f.close()


def driver_cached() -> bool:
    """True when numba's cache holds the compiled driver (the next run loads it)."""
    try:
        return kernels.is_cached(kernel_module().trbdf2_step)
    except Exception:  # noqa: BLE001 - no numba, or the driver's module cannot load
        return False


def _entry(args):
    """The driver's compiled entry point for the types of ``args``: compiled once per
    installation (the time added to ``kernels.STATS`` as a kernel's) or loaded from numba's
    cache; None while another process is compiling it (this run then takes the Python
    step, so that the two processes of a job pool do not both compile it)."""
    import time

    from numba import typeof

    stepkernel = kernel_module()
    sig = tuple(typeof(a) for a in args)
    fn = _ENTRY.get(sig)
    if fn is not None:
        return fn
    disp = stepkernel.trbdf2_step
    with _compile_lock() as got:
        if not got and not kernels.is_cached(disp):
            return None
        t0, c0 = time.perf_counter(), time.process_time()
        with warnings.catch_warnings():  # (numba: "First-class function type feature is
            warnings.filterwarnings("ignore", message=".*[Ff]irst-class function")  # exp.")
            disp.compile(sig)
    kernels.STATS["compile_s"] += time.perf_counter() - t0
    kernels.STATS["compile_cpu_s"] += time.process_time() - c0
    stats = getattr(disp, "stats", None)
    hits = sum(stats.cache_hits.values()) if stats is not None else 0
    kernels.STATS["loaded" if hits else "compiled"] += 1
    fn = _ENTRY[sig] = disp.overloads[sig].entry_point
    return fn


def make(sysm, integ, adaptive: bool, z0: np.ndarray):
    """A :class:`CompiledStepper` for a run from ``z0``, or None when it does not apply."""
    from ..sim.integrator import TRBDF2

    if adaptive or type(integ) is not TRBDF2 or not enabled() or sysm.nz > STEP_DENSE_MAX:
        return None
    ev = getattr(sysm, "evaluator", None)
    if ev is None or not kernels.numba_available():
        return None
    if ev._lazy is not None or ev._unchecked:  # restored and checked (may drop a kernel),
        ev.residual(z0, 0.0)  # at the point where the Python path's first call would be
    if ev.fallback or not ev.kernels:
        return None
    global LAST_CODES, _BROKEN
    if _BROKEN:
        return None
    try:
        stp = CompiledStepper(sysm, integ)
        stp._fn = _entry(stp.arguments(z0, 0.0, 0.01, np.empty(z0.size)))
    except _NotApplicable:
        return None
    except Exception as exc:  # noqa: BLE001 - numba internals the driver uses may change:
        _BROKEN = True  # the Python step, said once
        first = str(exc).splitlines()[0][:200] if str(exc) else ""
        kernels.note_once("stepper", "the compiled integrator step is not available "
                          f"({type(exc).__name__}: {first}); the Python step runs")
        return None
    if stp._fn is None:
        return None
    integ.newton.dense = True  # (the steps given back: the stepper's kind of factors)
    LAST_CODES = stp.codes
    return stp


#: the status counts (:attr:`CompiledStepper.codes`) of the latest run that used the stepper
LAST_CODES: list[int] | None = None
#: set when the driver could not be built in this process (the Python step then runs)
_BROKEN = False


class _NotApplicable(Exception):
    pass


def _addresses(disp, sig) -> tuple[int, int]:
    """The cfunc-wrapper and numba addresses of ``disp``'s compiled overload for ``sig``."""
    cres = disp.overloads.get(sig.args)
    if cres is None:
        raise _NotApplicable
    lib = cres.library
    jit = lib.get_pointer_to_function(cres.fndesc.llvm_func_name)
    try:
        c = lib.get_pointer_to_function(cres.fndesc.llvm_cfunc_wrapper_name)
    except Exception:  # (not used while the numba address is set)
        c = jit
    if not jit:
        raise _NotApplicable
    return c or jit, jit


class CompiledStepper:
    """See the module docstring; made by :func:`make`."""

    def __init__(self, sysm, integ):
        from ..sim.integrator import D_TRBDF2, GAMMA

        sk = self.sk = kernel_module()
        self.sys = sysm
        self.ev = sysm.evaluator
        n = sysm.nz
        nt = integ.newton
        c1 = 1.0 / (GAMMA * (2.0 - GAMMA))  # as TRBDF2.step
        c0 = (1.0 - GAMMA) ** 2 * c1
        self.co = np.array([GAMMA, D_TRBDF2, c1, c0])
        self.ints = np.array([nt.max_iter, nt.max_age, nt.slow_iter, 1, 2, 0], dtype=np.int64)
        self.tol = float(nt.tol)
        self.fs = np.array([0.0, 1.0])
        self.ist = np.zeros(5, dtype=np.int64)  # age, lu_valid, slot, has_f, has_zdot
        self.cnt = np.zeros(5, dtype=np.int64)  # steps, nfev, njev, nlu, newton_iters
        self.LU = np.zeros((2, n, n))
        from numba.np.linalg import F_INT_nptype

        self.piv = np.ones((2, n), dtype=F_INT_nptype)  # LAPACK's 1-based row interchanges
        self.fnext = np.zeros(n)
        self.zdot = np.zeros(n)
        addrs = []
        for k in self.ev.kernels.values():
            addrs.append(_addresses(k._res, sk.RES_SIG) + _addresses(k._jac, sk.JAC_SIG))
        self.addrs = np.array(addrs, dtype=np.int64).reshape(-1, 4)
        self._fn = None
        #: the rotor angles' indices (``_run``'s synchronism test) and, after a step taken,
        #: their largest and smallest value
        self.sync = np.zeros(0, dtype=np.int64)
        self.aux = np.zeros(2)
        #: how many steps ended with each status (0: taken; the others: given back)
        self.codes = [0] * 7
        self.rebuild()

    def rebuild(self) -> None:
        """The argument arrays from the system's current parameters, network and limits
        (after an event, a discrete action, a network change)."""
        sysm, ev = self.sys, self.ev
        if len(ev.kernels) != self.addrs.shape[0]:  # (never after make's first residual)
            raise RuntimeError("compiled step: the evaluator's kernels changed after the "
                               "stepper was made; its kernel addresses are stale")
        if sysm.J_net is not ev._net_csr:
            ev._net_update()
        pat = ev.pattern()
        meta, Ps, gs, ps, frs = [], [], [], [], []
        offs = [0, 0, 0, 0]
        disc = []  # (kernel, offset, shape) of the blocks with discrete logic
        held = []  # (block, offset, shape) of the kernels' held status
        for q, (j, k) in enumerate(ev.kernels.items()):
            b = sysm.blocks[j]
            P = np.ascontiguousarray(k.params(), dtype=float)
            pos = np.ascontiguousarray(ev._block_pos[q], dtype=np.int64)
            fr = (np.zeros((k.n_nw, b.model.n), dtype=np.bool_) if k.n_nw
                  else np.zeros((0, b.model.n), dtype=np.bool_))
            g = np.ascontiguousarray(b.gidx, dtype=np.int64)
            meta.append([offs[0], *P.shape, offs[1], *g.shape, offs[2], *pos.shape,
                         1 if k.n_nw else 0, offs[3], *fr.shape])
            if type(b.model).has_discrete():
                disc.append((k, offs[0], P.shape))
            if k.n_nw:
                held.append((b, offs[3], fr.shape))
            for a, i in ((P, 0), (g, 1), (pos, 2), (fr, 3)):
                offs[i] += a.size
            Ps.append(P.ravel())
            gs.append(g.ravel())
            ps.append(pos.ravel())
            frs.append(fr.ravel())
        indptr, indices, ndata = ev._net_arrays
        self.args_sys = (self.addrs, np.array(meta, dtype=np.int64).reshape(-1, 13),
                         np.concatenate(Ps), np.concatenate(gs), np.concatenate(frs),
                         np.concatenate(ps), indptr.astype(np.int64),
                         indices.astype(np.int64), np.ascontiguousarray(ndata, dtype=float),
                         np.ascontiguousarray(ev._net_data, dtype=float),
                         np.ascontiguousarray(pat.keys, dtype=np.int64),
                         np.ascontiguousarray(sysm.M, dtype=float))
        ff = self.args_sys[4]
        self._held = [(b, ff[o:o + sh[0] * sh[1]].reshape(sh)) for b, o, sh in held]
        Pf = self.args_sys[2]
        self._disc = [(k, Pf[o:o + sh[0] * sh[1]].reshape(sh)) for k, o, sh in disc]
        self._disc_nw = any(sysm.blocks[j].nw_rows and type(sysm.blocks[j].model).has_discrete()
                            for j in ev.kernels)
        self._set_nw()

    def _set_nw(self) -> None:
        nw = self.sys._nw_all()
        if nw is None:
            e = np.zeros(0)
            self.args_nw = (np.zeros(0, dtype=np.int64), e, e, e, e, e, e)
            self.held = np.zeros(0, dtype=np.bool_)
        else:
            _b, g, lo, hi, (nlo, nhi, blo, bhi) = nw
            self.held = np.zeros(g.size, dtype=np.bool_)
            f64 = [np.ascontiguousarray(a, dtype=float) for a in (nlo, nhi, blo, bhi, lo, hi)]
            self.args_nw = (np.ascontiguousarray(g, dtype=np.int64), *f64)

    def after_discrete(self) -> None:
        """After a discrete update that took no action: the parameters of the blocks with
        discrete logic copied again (it may change some in place, e.g. a timer), and their
        limits."""
        for k, view in self._disc:
            P = k.params()
            if P.shape != view.shape:
                self.rebuild()
                return
            np.copyto(view, P)
        if self._disc_nw:
            self._set_nw()

    def step(self, z: np.ndarray, t: float, h: float):
        """``(status, z1)``: status OK and the accepted point (:attr:`aux` the extremes of
        its rotor angles), else the status (the step is to be done by the Python path; the
        state is as before)."""
        # the entry point checks no argument (layout, type, size): the arrays are made
        # here, as the compiled signature has them
        z = np.ascontiguousarray(z, dtype=float)
        if z.shape != (self.sys.nz,):
            raise ValueError(f"the state has {z.shape} entries, the system {self.sys.nz}")
        out = np.empty(z.size)
        st = self._fn(z, t, h, self.args_sys, self.args_nw, self.co, self.fs, self.ist,
                      self.cnt, self.LU, self.piv, self.fnext, self.zdot, self.ints, self.tol,
                      out, self.aux, self.sync, self.held)
        if st == NEAR_LIMIT:  # a state near its limit: frozen here, the step compiled
            st = self._step_frozen(z, t, h, out)
            self.codes[FROZEN] += 1
        self.codes[st] += 1
        return st, out

    def _step_frozen(self, z: np.ndarray, t: float, h: float, out: np.ndarray) -> int:
        """The step with ``System.freeze_limits``' held status (its general case, in
        Python) given to the kernels; CROSSED gives the step back (``pin_crossings``' redo is
        the Python path's)."""
        sysm = self.sys
        z0 = np.ascontiguousarray(sysm.freeze_limits(z, t), dtype=float)
        try:
            for b, view in self._held:
                view[:] = b.frozen
            np.concatenate([f for b in sysm._nw_all()[0] for f in b.frozen], out=self.held)
            f_saved = self.ist[3]
            if z0 is not z:  # (TRBDF2.forget_derivative, as _step)
                self.ist[3] = 0
            self.ints[5] = 1
            st = self._fn(z0, t, h, self.args_sys, self.args_nw, self.co, self.fs, self.ist,
                          self.cnt, self.LU, self.piv, self.fnext, self.zdot, self.ints,
                          self.tol, out, self.aux, self.sync, self.held)
            if st not in (OK, NONFINITE):
                self.ist[3] = f_saved  # (given back: the state as before)
            return st
        finally:
            self.ints[5] = 0
            for _b, view in self._held:
                view[:] = False
            sysm.release_limits()

    def arguments(self, z: np.ndarray, t: float, h: float, out: np.ndarray) -> tuple:
        """The driver's arguments for a step (what :meth:`step` passes)."""
        return (z, t, h, self.args_sys, self.args_nw, self.co, self.fs, self.ist, self.cnt,
                self.LU, self.piv, self.fnext, self.zdot, self.ints, self.tol, out, self.aux,
                self.sync, self.held)

    # ------------------------------------------------------ state sharing
    def push(self, integ) -> None:
        """The stepper's state into the Python integrator (before a step done the Python
        way, an event, a reset)."""
        nt = integ.newton
        slot = int(self.ist[2])
        valid = bool(self.ist[1])
        nt.lu = StepLU(self.LU[slot].copy(), self.piv[slot].copy()) if valid else None
        if valid:
            nt.key = float(self.fs[0])
        nt.age = int(self.ist[0])
        nt.eta = float(self.fs[1])
        integ._f_next = self.fnext.copy() if self.ist[3] else None
        integ._zdot = self.zdot.copy() if self.ist[4] else None

    def pull(self, integ) -> bool:
        """The Python integrator's state into the stepper; False if its LU is of a kind the
        stepper cannot use (then the Python path goes on)."""
        from ..sim.integrator import DenseLU

        nt = integ.newton
        lu = nt.lu
        slot = int(self.ist[2])
        if lu is None or nt.key is None:
            self.ist[1] = 0
        elif isinstance(lu, StepLU):
            self.LU[slot] = lu.a
            self.piv[slot] = lu.piv
            self.ist[1] = 1
        elif isinstance(lu, DenseLU):  # LAPACK getrf's factors (scipy's pivots 0-based)
            self.LU[slot] = lu._lu.T
            self.piv[slot] = lu._piv + 1
            self.ist[1] = 1
        else:
            return False
        self.fs[0] = nt.key if nt.key is not None else 0.0
        self.fs[1] = nt.eta
        self.ist[0] = nt.age
        self.ist[3] = integ._f_next is not None
        if integ._f_next is not None:
            self.fnext[:] = integ._f_next
        self.ist[4] = integ._zdot is not None
        if integ._zdot is not None:
            self.zdot[:] = integ._zdot
        return True

    def flush(self, counters) -> None:
        """Add the stepper's work counters to the integrator's (and zero them)."""
        c = self.cnt
        counters.steps += int(c[0])
        counters.nfev += int(c[1])
        counters.njev += int(c[2])
        counters.nlu += int(c[3])
        counters.newton_iters += int(c[4])
        c[:] = 0
