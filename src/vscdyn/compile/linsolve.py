"""Sparse LU of the iteration matrix on a fixed pattern: KLU when available, else SuperLU.

KLU (SuiteSparse) keeps the symbolic analysis (block triangular form, fill-reducing ordering)
of a pattern and factors new values on it; its triangular solves are several times cheaper
than SuperLU's for the iteration matrices of power systems (measurements in
``docs/performance.md``). SuperLU (scipy) redoes the ordering at every factorisation.

Two bindings of KLU, both from the ``kvxopt`` package of the ``fast`` extra:

- :class:`KLUPattern` calls the library ``kvxopt`` ships through :mod:`.klu_ctypes`: the
  ordering is chosen (``VSCDYN_KLU_ORDER``: ``amd``, KLU's default; ``colamd``; ``metis``, a
  nested dissection by the optional ``pymetis``) and a new factorisation reuses the pivot
  sequence of an earlier one (``klu_refactor``) unless that lets the pivots grow: when the
  refactorisation meets a zero pivot, or its reciprocal pivot growth (``klu_rgrowth``) falls
  below :data:`RGROWTH_RATIO` times that of the last factorisation with partial pivoting, the
  values are factored afresh (``klu_factor``). ``VSCDYN_KLU_REFACTOR=0`` always factors afresh.
- :class:`KvxoptKLUPattern`, ``kvxopt``'s own ``klu`` module (AMD, a fresh numeric
  factorisation each time): the fallback when the library cannot be loaded directly (said
  once), or when ``VSCDYN_KLU=kvxopt``.

:func:`klu_pattern` picks one. A factorisation object stays valid while it is referenced:
the pattern refactors only the factors no one holds any more (the integrator's Newton keeps
one while the algebraic re-solve factors another matrix on the same pattern).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import scipy.sparse.linalg as spla

from . import kernels, klu_ctypes

try:  # optional
    from kvxopt import klu as _klu
    from kvxopt import matrix as _kmatrix
    from kvxopt import spmatrix as _kspmatrix
except Exception:  # pragma: no cover - depends on the installation
    _klu = None

#: a refactorisation is kept while its reciprocal pivot growth is at least this fraction of
#: that of the last factorisation with partial pivoting on the pattern: a growth a thousand
#: times partial pivoting's still solves to round-off for the Newton iteration; the bound
#: catches a pivot that the new values have made tiny
RGROWTH_RATIO = 1e-3


def _direct() -> bool:
    """True when the ctypes binding is to be used (found, and not switched off)."""
    if os.environ.get("VSCDYN_KLU", "").strip().lower() == "kvxopt":
        return False
    if klu_ctypes.load() is not None:
        return True
    if _klu is not None:
        kernels.note_once("klu_ctypes", f"KLU's library cannot be called directly "
                          f"({klu_ctypes.why_not()}); kvxopt's KLU binding is used (a fresh "
                          "factorisation each time)")
    return False


def klu_available() -> bool:
    return kernels.enabled() and (_klu is not None or klu_ctypes.load() is not None)


def klu_ordering() -> str:
    """The ordering of :class:`KLUPattern` (``VSCDYN_KLU_ORDER``; ``metis`` without
    ``pymetis`` installed falls back to AMD, said once)."""
    o = os.environ.get("VSCDYN_KLU_ORDER", "").strip().lower() or "amd"
    if o not in ("amd", "colamd", "metis"):
        kernels.note_once("klu_order", f"VSCDYN_KLU_ORDER={o!r} is not one of amd, colamd, "
                          "metis; AMD is used")
        return "amd"
    if o == "metis" and not klu_ctypes.metis_available():
        kernels.note_once("klu_metis", "VSCDYN_KLU_ORDER=metis needs pymetis (not installed); "
                          "AMD is used")
        return "amd"
    return o


def klu_pattern(n: int, indices: np.ndarray, indptr: np.ndarray):
    """The KLU symbolic analysis of one CSC pattern, by the direct binding when it loads."""
    if _direct():
        return KLUPattern(n, indices, indptr, klu_ordering())
    return KvxoptKLUPattern(n, indices, indptr)


class KLUPattern:
    """KLU's symbolic analysis of one sparsity pattern (CSC ``indices``/``indptr``, sorted),
    called through :mod:`.klu_ctypes`; :meth:`factor` returns a :class:`KLUFactor`."""

    def __init__(self, n: int, indices: np.ndarray, indptr: np.ndarray, ordering: str = "amd",
                 refactor: bool | None = None):
        self.n = int(n)
        self.ordering = ordering
        if refactor is None:
            refactor = os.environ.get("VSCDYN_KLU_REFACTOR", "1").strip() not in ("0", "no")
        self.refactor = refactor
        self._sym = None
        if self.n:
            try:
                self._sym = klu_ctypes.Symbolic(self.n, indptr, indices, ordering)
            except RuntimeError:  # the ordering failed (a METIS error): KLU's own AMD
                if ordering == "amd":
                    raise
                kernels.note_once("klu_order_failed", f"the {ordering} ordering failed on a "
                                  "pattern; AMD is used")
                self.ordering = "amd"
                self._sym = klu_ctypes.Symbolic(self.n, indptr, indices, "amd")
        # per kind of matrix: factors no KLUFactor holds any more, and the reciprocal pivot
        # growth of the last fresh factorisation
        self._free: dict[str, list[klu_ctypes.Numeric]] = {}
        self._rg_ref: dict[str, float] = {}
        self._x = np.zeros(self.n)  # the vector every solve works in (see KLUFactor.solve)
        #: factorisations with partial pivoting, refactorisations kept, refactorisations
        #: rejected (then factored afresh)
        self.counts = {"factor": 0, "refactor": 0, "rejected": 0}

    def factor(self, data: np.ndarray, kind: str = "") -> KLUFactor:
        """Factors of the matrix with values ``data`` on the pattern; RuntimeError if singular.

        ``kind`` names the kind of matrix (the iteration matrix, the algebraic re-solve's): a
        refactorisation reuses the pivots of the same kind only, since the pivots chosen for
        one kind can let the entries of the other's factors grow."""
        if self._sym is None:
            return KLUFactor(self, None, kind)
        Ax = np.ascontiguousarray(data, dtype=float)
        free = self._free.get(kind)
        num = free.pop() if free else None
        if num is not None and self.refactor:
            ref = self._rg_ref.get(kind)  # (None: the fresh factors' growth unknown)
            if ref is not None and num.refactor(Ax) and num.rgrowth(Ax) >= RGROWTH_RATIO * ref:
                self.counts["refactor"] += 1
                return KLUFactor(self, num, kind)
            self.counts["rejected"] += 1
        del num  # (freed: the factorisation below makes new factors)
        num = klu_ctypes.Numeric(self._sym, Ax)
        self.counts["factor"] += 1
        if self.refactor:  # the reference growth; none (no refactorisation) if KLU gives none
            rg = num.rgrowth(Ax)
            self._rg_ref[kind] = rg if rg > 0.0 else None
        return KLUFactor(self, num, kind)

    def _release(self, num, kind: str) -> None:
        free = self._free.setdefault(kind, [])
        if len(free) < 2:
            free.append(num)


class KLUFactor:
    """The ``solve`` of scipy's SuperLU object on one set of KLU factors of a
    :class:`KLUPattern` (the factors return to the pattern, for a refactorisation, when this
    object is deleted)."""

    __slots__ = ("_pat", "_num", "_kind", "_solve")

    def __init__(self, pat: KLUPattern, num, kind: str = ""):
        self._pat, self._num, self._kind = pat, num, kind
        self._solve = None if num is None else num.solver(pat._x)

    @property
    def fill(self) -> int:
        """Non-zeros of L + U (diagonals included)."""
        return 0 if self._num is None else self._num.fill()

    def solve(self, b: np.ndarray) -> np.ndarray:
        x = self._pat._x
        x[:] = b
        if self._solve is not None:
            self._solve()
        return x.copy()

    def __del__(self):
        if self._num is not None:
            try:
                self._pat._release(self._num, self._kind)
            except Exception:  # pragma: no cover - interpreter shutdown
                pass


class KvxoptKLUPattern:
    """KLU's symbolic factorisation of one sparsity pattern (CSC ``indices``/``indptr``) by
    ``kvxopt``'s ``klu`` module (AMD; every numeric factorisation afresh)."""

    def __init__(self, n: int, indices: np.ndarray, indptr: np.ndarray):
        self.n = n
        cols = np.repeat(np.arange(n), np.diff(indptr))
        self._I = _kmatrix(np.asarray(indices, dtype=np.int64).tolist(), tc="i")
        self._J = _kmatrix(cols.tolist(), tc="i")
        self._symbolic = None
        self._A: Any = None  # the matrix on this pattern, made at the first factorisation
        # the right-hand side of every solve, KLU's own vector and a numpy view of it: a
        # vector made per solve costs twice the solve of a small system
        self._x = _kmatrix(0.0, (n, 1))
        self._xv = np.frombuffer(self._x, dtype=float)

    def factor(self, data: np.ndarray, kind: str = "") -> KvxoptKLUFactor:
        values = _kmatrix(np.ascontiguousarray(data, dtype=float))
        A = self._A
        if A is not None:  # the pattern's matrix, its values replaced (no triplets to sort)
            A.V = values
        else:
            A = _kspmatrix(values, self._I, self._J, (self.n, self.n))
            # keep it when its values are in the order of ``data`` (sorted CSC indices)
            if np.array_equal(np.frombuffer(A.V, dtype=float), data):
                self._A = A
        if self._symbolic is None:
            self._symbolic = _klu.symbolic(A)
        try:
            N = _klu.numeric(A, self._symbolic)
        except ArithmeticError as exc:
            raise RuntimeError(f"Factor is exactly singular ({exc})") from None
        return KvxoptKLUFactor(A, self._symbolic, N, self._x, self._xv)


class KvxoptKLUFactor:
    """The ``solve`` of scipy's SuperLU object on kvxopt's KLU factors (``x``, ``xv``: the pattern's
    solution vector and its numpy view; each solve returns a copy)."""

    def __init__(self, A: Any, S: Any, N: Any, x: Any, xv: np.ndarray):
        self._A, self._S, self._N = A, S, N
        self._x, self._xv = x, xv

    def solve(self, b: np.ndarray) -> np.ndarray:
        self._xv[:] = b
        _klu.solve(self._A, self._S, self._N, self._x)
        return self._xv.copy()


def superlu(A) -> Any:
    """SuperLU of a CSC matrix (scipy; COLAMD ordering)."""
    return spla.splu(A)
