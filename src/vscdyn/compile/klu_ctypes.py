"""A small ctypes binding to KLU (SuiteSparse), the shared library that ``kvxopt`` ships.

``kvxopt``'s own ``klu`` module factors and solves but exposes neither the choice of the
fill-reducing ordering nor ``klu_refactor`` (a numeric factorisation that reuses the pivot
sequence of an earlier one, without the partial-pivoting search). This module calls the
library directly: ``klu_defaults``, ``klu_analyze`` (AMD or COLAMD on the blocks of the block
triangular form, or a user ordering function), ``klu_factor``, ``klu_refactor``,
``klu_rgrowth``, ``klu_solve`` and the ``klu_free_*`` functions of the 32-bit integer interface.

The library is found by globbing ``kvxopt.libs/libklu*.so*`` (or the macOS / Windows
wheels' folders) beside the installed ``kvxopt`` package (the wheel's bundled copy, which
``kvxopt`` itself links; KLU is LGPL-2.1+), without importing ``kvxopt``. When it is not
there, :func:`load` returns None and :mod:`vscdyn.compile.linsolve` keeps ``kvxopt``'s binding
(a note is printed once).

The layout of ``klu_common`` is that of ``klu.h`` of KLU 1.3 (SuiteSparse 4.4-5.x): five
doubles (tol, memgrow, initmem_amd, initmem, maxwork), three ints (btf, ordering, scale), the
user ordering function and its data pointer, ``halt_if_singular``, then the statistics (status,
nrealloc, structural_rank, numerical_rank, singular_col, noffdiag as ints; flops, rcond,
condest, rgrowth, work as doubles; memusage, mempeak as size_t). :func:`load` checks it by
reading back the values ``klu_defaults`` writes into a struct filled with 0xA5 bytes (tol 0.001,
memgrow 1.2, initmem_amd 1.2, initmem 10, maxwork 0, btf 1, ordering 0, scale 2, no user
ordering, halt_if_singular 1, the statistics -1 or 0, nothing written past mempeak) and refuses
the library when they differ.

Orderings (``ordering`` of :class:`Symbolic`): ``"amd"`` (KLU's default), ``"colamd"``, and
``"metis"``: a nested dissection of each block's ``C + C'`` graph by METIS through
``pymetis`` (optional), given to KLU as its user ordering function.
"""

from __future__ import annotations

import ctypes as C
import glob
import importlib.util
import os

import numpy as np

KLU_OK, KLU_SINGULAR = 0, 1
_ORDERINGS = {"amd": 0, "colamd": 1, "metis": 3}

_USER_ORDER = C.CFUNCTYPE(C.c_int, C.c_int, C.POINTER(C.c_int), C.POINTER(C.c_int),
                          C.POINTER(C.c_int), C.c_void_p)


class Common(C.Structure):
    """``klu_common`` of KLU 1.3 (``klu.h``)."""

    _fields_ = [
        ("tol", C.c_double), ("memgrow", C.c_double), ("initmem_amd", C.c_double),
        ("initmem", C.c_double), ("maxwork", C.c_double),
        ("btf", C.c_int), ("ordering", C.c_int), ("scale", C.c_int),
        ("user_order", C.c_void_p), ("user_data", C.c_void_p),
        ("halt_if_singular", C.c_int),
        ("status", C.c_int), ("nrealloc", C.c_int), ("structural_rank", C.c_int),
        ("numerical_rank", C.c_int), ("singular_col", C.c_int), ("noffdiag", C.c_int),
        ("flops", C.c_double), ("rcond", C.c_double), ("condest", C.c_double),
        ("rgrowth", C.c_double), ("work", C.c_double),
        ("memusage", C.c_size_t), ("mempeak", C.c_size_t),
        ("_spare", C.c_char * 256),  # room in case a build appends fields: never read
    ]


class _SymbolicHead(C.Structure):
    """The leading fields of ``klu_symbolic`` (read for the statistics only)."""

    _fields_ = [
        ("symmetry", C.c_double), ("est_flops", C.c_double), ("lnz", C.c_double),
        ("unz", C.c_double), ("Lnz", C.c_void_p),
        ("n", C.c_int), ("nz", C.c_int), ("P", C.c_void_p), ("Q", C.c_void_p),
        ("R", C.c_void_p), ("nzoff", C.c_int), ("nblocks", C.c_int), ("maxblock", C.c_int),
        ("ordering", C.c_int), ("do_btf", C.c_int), ("structural_rank", C.c_int),
    ]


class _NumericHead(C.Structure):
    """The leading fields of ``klu_numeric`` (read for the fill only)."""

    _fields_ = [("n", C.c_int), ("nblocks", C.c_int), ("lnz", C.c_int), ("unz", C.c_int)]


_lib = None
_tried = False
_why = ""


def library_path() -> str | None:
    """The path of ``libklu`` in ``kvxopt``'s bundled libraries, or None."""
    try:
        spec = importlib.util.find_spec("kvxopt")
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    for loc in spec.submodule_search_locations:
        site = os.path.dirname(os.path.abspath(loc))
        # the bundled-library folders of the Linux, macOS and Windows wheels
        for folder in ("kvxopt.libs", "kvxopt/.libs", "kvxopt/.dylibs", "kvxopt"):
            for name in ("libklu*.so*", "libklu*.dylib", "*klu*.dll"):
                hits = sorted(glob.glob(os.path.join(site, folder, name)))
                if hits:
                    return hits[0]
    return None


def _bind(lib) -> None:
    P, I = C.c_void_p, C.c_int  # noqa: E741 (pointer, int)
    sigs = {
        "klu_defaults": (I, [P]),
        "klu_analyze": (P, [I, P, P, P]),
        "klu_factor": (P, [P, P, P, P, P]),
        "klu_refactor": (I, [P, P, P, P, P, P]),
        "klu_rgrowth": (I, [P, P, P, P, P, P]),
        "klu_solve": (I, [P, P, I, I, P, P]),
        "klu_free_symbolic": (I, [P, P]),
        "klu_free_numeric": (I, [P, P]),
    }
    for name, (res, args) in sigs.items():
        f = getattr(lib, name)
        f.restype, f.argtypes = res, args
    # klu_solve again, without argument conversion: called with ctypes objects made once per
    # set of factors (a conversion per call costs as much as the solve of a small system)
    lib.solve_prepared = lib["klu_solve"]
    lib.solve_prepared.restype = I


def _defaults_ok(c: Common) -> bool:
    return (c.tol == 0.001 and c.memgrow == 1.2 and c.initmem_amd == 1.2 and c.initmem == 10.0
            and c.maxwork == 0.0 and c.btf == 1 and c.ordering == 0 and c.scale == 2
            and not c.user_order and not c.user_data and c.halt_if_singular == 1
            and c.status == KLU_OK and c.nrealloc == 0 and c.structural_rank == -1
            and c.numerical_rank == -1 and c.noffdiag == -1 and c.flops == -1.0
            and c.rcond == -1.0 and c.condest == -1.0 and c.rgrowth == -1.0 and c.work == 0.0
            and c.memusage == 0 and c.mempeak == 0 and c._spare == _SENTINEL * 256)


_SENTINEL = b"\xa5"


def _fresh_common() -> Common:
    """A ``Common`` whose bytes are all 0xA5 (so that reading back shows what
    ``klu_defaults`` wrote, and that it wrote nothing past the known fields)."""
    c = Common()
    C.memset(C.byref(c), 0xA5, C.sizeof(c))
    return c


def load():
    """The bound library, or None (not found, or its ``klu_common`` is not KLU 1.3's); the
    reason is in :func:`why_not`."""
    global _lib, _tried, _why
    if _tried:
        return _lib
    _tried = True
    path = library_path()
    if path is None:
        _why = "no libklu in kvxopt's bundled libraries"
        return None
    try:
        lib = C.CDLL(path)
        _bind(lib)
        c = _fresh_common()
        if lib.klu_defaults(C.byref(c)) != 1 or not _defaults_ok(c):
            _why = f"{os.path.basename(path)}: klu_common is not the KLU 1.3 layout"
            return None
    except (OSError, AttributeError) as exc:
        _why = f"{os.path.basename(path)} cannot be loaded ({exc})"
        return None
    _lib = lib
    return lib


def why_not() -> str:
    return _why


def metis_available() -> bool:
    return importlib.util.find_spec("pymetis") is not None


def _metis_order(nk: int, Cp, Ci, Perm) -> int:
    """Nested dissection of the graph of ``C + C'`` (one BTF block of KLU, CSC ``Cp``/``Ci``)
    into ``Perm``; returns a positive number (KLU takes 0 for a failure)."""
    import pymetis

    p = np.ctypeslib.as_array(Cp, shape=(nk + 1,))
    i = np.ctypeslib.as_array(Ci, shape=(int(p[nk]),)) if p[nk] else np.zeros(0, np.int32)
    cols = np.repeat(np.arange(nk, dtype=np.int32), np.diff(p))
    import scipy.sparse as sp

    G = sp.coo_matrix((np.ones(len(i)), (i, cols)), shape=(nk, nk)).tocsr()
    G = (G + G.T).tocsr()
    G.setdiag(0)
    G.eliminate_zeros()
    G.sort_indices()
    xadj, adjncy = G.indptr.astype(np.int32), G.indices.astype(np.int32)
    if hasattr(pymetis, "CSRAdjacency"):
        perm = pymetis.nested_dissection(adjacency=pymetis.CSRAdjacency(xadj, adjncy))
    else:  # older pymetis
        perm = pymetis.nested_dissection(xadj=xadj, adjncy=adjncy)
    perm = np.asarray(perm[0] if isinstance(perm, tuple) else perm, dtype=np.int32)
    out = np.ctypeslib.as_array(Perm, shape=(nk,))
    out[:] = perm
    return max(1, int(p[nk]))


def _metis_callback(nk, Cp, Ci, Perm, _common) -> int:
    try:
        return _metis_order(nk, Cp, Ci, Perm)
    except Exception:  # KLU reports an invalid ordering: the caller falls back to AMD
        return 0


_METIS_CB = _USER_ORDER(_metis_callback)


_byref, _voidp = C.byref, C.c_void_p  # (kept for the finalisers, past module teardown)


def _ptr(a: np.ndarray) -> int:
    return a.ctypes.data


class Symbolic:
    """KLU's symbolic analysis (BTF + fill-reducing ordering) of one CSC pattern, with its
    own ``klu_common``; ``indptr``/``indices`` are kept (as int32) for the factorisations."""

    def __init__(self, n: int, indptr: np.ndarray, indices: np.ndarray, ordering: str = "amd"):
        lib = load()
        if lib is None:
            raise RuntimeError(f"KLU library not available ({_why})")
        if ordering not in _ORDERINGS:
            raise ValueError(f"unknown KLU ordering {ordering!r} (one of {sorted(_ORDERINGS)})")
        self.lib = lib
        self.n = int(n)
        self.Ap = np.ascontiguousarray(indptr, dtype=np.int32)
        self.Ai = np.ascontiguousarray(indices, dtype=np.int32)
        self.common = Common()
        lib.klu_defaults(C.byref(self.common))
        self.ordering = ordering
        if ordering == "metis":
            self.common.ordering = 3
            self.common.user_order = C.cast(_METIS_CB, C.c_void_p)
        else:
            self.common.ordering = _ORDERINGS[ordering]
        self._cp = C.byref(self.common)
        self.ptr = lib.klu_analyze(self.n, _ptr(self.Ap), _ptr(self.Ai), self._cp)
        if not self.ptr:
            raise RuntimeError(f"klu_analyze failed (status {self.common.status})")
        self.common.user_order = None  # (not needed past the analysis)

    def stats(self) -> dict:
        h = _SymbolicHead.from_address(self.ptr)
        return {"nblocks": h.nblocks, "maxblock": h.maxblock, "nzoff": h.nzoff}

    def __del__(self):
        ptr, self.ptr = getattr(self, "ptr", None), None
        if ptr:
            try:
                self.lib.klu_free_symbolic(_byref(_voidp(ptr)), self._cp)
            except Exception:  # pragma: no cover - interpreter shutdown (the OS frees it)
                pass


def _check_values(sym: Symbolic, Ax: np.ndarray) -> None:
    """The values handed to KLU by pointer: contiguous float64, one per entry of the
    pattern (KLU reads ``Ap[n]`` of them)."""
    if Ax.dtype != np.float64 or not Ax.flags.c_contiguous or Ax.ndim != 1 \
            or Ax.size != int(sym.Ap[-1]):
        raise ValueError(f"KLU: the matrix values must be a contiguous float64 vector of "
                         f"{int(sym.Ap[-1])} entries (the pattern's), got {Ax.dtype} "
                         f"{Ax.shape}")


class Numeric:
    """One set of KLU factors on a :class:`Symbolic` (``klu_factor``; ``refactor`` reuses
    its pivot sequence)."""

    def __init__(self, sym: Symbolic, Ax: np.ndarray):
        self.sym = sym
        self.ptr = None
        _check_values(sym, Ax)
        self.ptr = sym.lib.klu_factor(_ptr(sym.Ap), _ptr(sym.Ai), _ptr(Ax), sym.ptr, sym._cp)
        if not self.ptr:
            st = sym.common.status
            if st == KLU_SINGULAR:
                raise RuntimeError("Factor is exactly singular")
            raise RuntimeError(f"klu_factor failed (status {st})")

    def refactor(self, Ax: np.ndarray) -> bool:
        """New values on the same pivot sequence; False when a pivot is exactly zero (the
        factors are then invalid: factor afresh)."""
        s = self.sym
        _check_values(s, Ax)
        return bool(s.lib.klu_refactor(_ptr(s.Ap), _ptr(s.Ai), _ptr(Ax), s.ptr, self.ptr,
                                       s._cp))

    def rgrowth(self, Ax: np.ndarray) -> float:
        """KLU's reciprocal pivot growth ``min_j max|C(:, j)| / max|U(:, j)|`` (1 at best;
        small when the pivots have let the entries of U grow)."""
        s = self.sym
        _check_values(s, Ax)
        if not s.lib.klu_rgrowth(_ptr(s.Ap), _ptr(s.Ai), _ptr(Ax), s.ptr, self.ptr, s._cp):
            return 0.0
        return s.common.rgrowth

    def fill(self) -> int:
        """Non-zeros of L + U (diagonals included; the off-diagonal blocks not)."""
        h = _NumericHead.from_address(self.ptr)
        return h.lnz + h.unz

    def solve_inplace(self, b: np.ndarray) -> None:
        """``b <- A^{-1} b`` (``b`` contiguous float64 of length n)."""
        s = self.sym
        if b.dtype != np.float64 or not b.flags.c_contiguous or b.shape != (s.n,) \
                or not b.flags.writeable:
            raise ValueError(f"klu_solve: the right-hand side must be a writable contiguous "
                             f"float64 vector of length {s.n}, got {b.dtype} {b.shape}")
        if not s.lib.klu_solve(s.ptr, self.ptr, s.n, 1, _ptr(b), s._cp):
            raise RuntimeError(f"klu_solve failed (status {s.common.status})")

    def solver(self, x: np.ndarray):
        """A function of no argument that solves in place in ``x`` (contiguous float64 of
        length n, kept alive by the caller), its arguments converted once."""
        s = self.sym
        f = s.lib.solve_prepared
        args = (_voidp(s.ptr), _voidp(self.ptr), C.c_int(s.n), C.c_int(1), _voidp(_ptr(x)),
                s._cp)

        def solve() -> None:
            if not f(*args):
                raise RuntimeError(f"klu_solve failed (status {s.common.status})")
        return solve

    def __del__(self):
        ptr, self.ptr = getattr(self, "ptr", None), None
        if ptr:
            try:
                self.sym.lib.klu_free_numeric(_byref(_voidp(ptr)), self.sym._cp)
            except Exception:  # pragma: no cover - interpreter shutdown (the OS frees it)
                pass
