"""The compiled evaluation of a whole system's residual and Jacobian.

:class:`CompiledEvaluator` serves :meth:`System.residual`, :meth:`System.jacobian` and
:meth:`System.jacobian_dense` (and the integrator's iteration matrix) when it is attached to a
:class:`~vscdyn.sim.system.System`:

- every model whose ``equations`` trace (:mod:`vscdyn.compile.trace`) is evaluated by its
  numba kernels, which loop over the instances and add into ``F`` / the Jacobian's values;
- the other models keep the system's own numpy (or scalar) path and finite-difference
  Jacobian (one stacked evaluation per local variable for all instances, which is a column
  colouring: instances do not share local variables);
- the network rows are the sparse product ``J_net z``.

The Jacobian has one sparsity pattern, the union of the network's, every compiled entry, every
finite-difference block and the diagonal (for ``M - d h J``), computed once in CSC order with
the position of every contribution in the value array; each refresh zeroes the values and adds
into them in place. A network change (fault, line trip) keeps the pattern when its entries are
in it (as they are, a fault shunt being on the diagonal), else the pattern is rebuilt.

Nothing here loops over instances in Python; loops are over models.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import scipy.sparse as sp

from . import kernels, linsolve
from .model import ModelKernel
from .trace import TraceError


class _Pattern:
    """The fixed CSC pattern and the positions of every contribution in its values."""

    def __init__(self, nz: int, groups: list[tuple[np.ndarray, np.ndarray]]):
        self.nz = nz
        keys = [c.ravel() * nz + r.ravel() for r, c in groups]
        diag = np.arange(nz, dtype=np.int64)
        allk = np.concatenate(keys + [diag * nz + diag])
        uniq = np.unique(allk)
        self.keys = uniq
        self.indices = (uniq % nz).astype(np.int32)
        counts = np.bincount(uniq // nz, minlength=nz)
        self.indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
        self.nnz = uniq.size
        self.pos = [np.searchsorted(uniq, k).reshape(r.shape) for k, (r, _c) in
                    zip(keys, groups, strict=True)]
        self.diag = np.searchsorted(uniq, diag * nz + diag)
        self.flat = (uniq % nz) * nz + uniq // nz  # row-major position in a dense matrix

    def find(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray | None:
        """Positions of the entries ``(rows, cols)``, or None if one is not in the pattern."""
        k = cols.astype(np.int64) * self.nz + rows
        p = np.searchsorted(self.keys, k)
        p = np.minimum(p, self.nnz - 1)
        if not np.array_equal(self.keys[p], k):
            return None
        return p


def _not_compiled(m: Any, exc: Exception) -> None:
    kernels.note_once(f"numba:{m.name}", f"{m.name}: kernel not compiled "
                      f"({type(exc).__name__}: {str(exc).splitlines()[0][:200]})"
                      "; its residual stays on the numpy path")


class CompiledEvaluator:
    """See the module docstring; built by :func:`vscdyn.compile.attach`."""

    def __init__(self, system: Any):
        self.sys = system
        # compile (or load) every kernel: first those no other process is compiling, then,
        # waiting for them, the others (two workers starting together compile different ones)
        pending: list[tuple[int, ModelKernel, list[tuple]]] = []
        for j, b in enumerate(system.blocks):
            m = b.model
            try:
                k = ModelKernel(m)
                calls = k.first_calls(np.zeros(system.nz), b.gidx, 1,
                                      np.zeros((k.rows.size, m.n), dtype=np.int64))
                if kernels.uncached(calls):  # a warm-up that compiles nothing: numpy path
                    continue
                calls = [c for c in calls if not kernels.timed_first_call(*c, block=False)]
            except TraceError as exc:
                kernels.note_once(f"trace:{m.name}", f"{m.name}: equations not traced ({exc}); "
                                  "its residual stays on the numpy path")
                continue
            except Exception as exc:  # a numba compilation failure: keep the numpy path
                _not_compiled(m, exc)
                continue
            pending.append((j, k, calls))
        ready: dict[int, ModelKernel] = {}
        for j, k, calls in pending:
            try:
                for c in calls:
                    kernels.timed_first_call(*c)
            except Exception as exc:  # a numba compilation failure: keep the numpy path
                _not_compiled(k.model, exc)
                continue
            ready[j] = k
        self.kernels = dict(sorted(ready.items()))  # the blocks' order (summation order)
        self.fallback = [b for j, b in enumerate(system.blocks) if j not in self.kernels]
        self._set_calls()
        self._lazy: list[int] | None = None  # kernels to re-make after unpickling
        self._matvec = kernels.network_kernel()
        self._net_csr = None  # the J_net whose arrays _net_arrays holds
        self._net_arrays: tuple | None = None
        self._unchecked = set(self.kernels)
        self._pattern: _Pattern | None = None
        self._net_src = None
        self._net_pos: np.ndarray | None = None
        self._net_data: np.ndarray | None = None
        self._klu: linsolve.KLUPattern | None = None
        self._klu_for: _Pattern | None = None
        #: the sparse LU: "klu" (symbolic analysis and pivots reused; linsolve) or "superlu"
        self.lu_kind = (os.environ.get("VSCDYN_LU", "").strip().lower()
                        or ("klu" if linsolve.klu_available() else "superlu"))

    @property
    def n_compiled(self) -> int:
        return len(self.kernels) if self._lazy is None else len(self._lazy)

    # pickling (worker processes): numba dispatchers are re-made from the cache on arrival
    def __getstate__(self) -> dict:
        d = self.__dict__.copy()
        d["kernels"] = sorted(self.kernels)
        d["_pattern"] = None
        d["_net_src"] = None
        d["_unchecked"] = set()
        d["_klu"] = d["_klu_for"] = None
        d["_net_csr"] = d["_net_arrays"] = None
        d["_calls"] = []
        d.pop("_net_fn", None)
        del d["_matvec"]
        return d

    def __setstate__(self, d: dict) -> None:
        # the system is not complete yet while it is being unpickled: restore at first use
        idx = d.pop("kernels")
        self.__dict__.update(d)
        self._lazy = idx
        self.kernels = {}

    def _restore(self) -> None:
        idx, self._lazy = self._lazy, None
        self.kernels = {j: ModelKernel(self.sys.blocks[j].model) for j in idx}
        self._set_calls()
        self._matvec = kernels.network_kernel()

    # ------------------------------------------------------------- residual
    def _check(self, z: np.ndarray, t: float) -> None:
        """At the first evaluation, each kernel against the model's numpy residual; a kernel
        that disagrees is dropped (noted once) and the model keeps the numpy path."""
        sys = self.sys
        for j in sorted(self._unchecked):
            b = sys.blocks[j]
            Fk = np.zeros(sys.nz)
            self.kernels[j].residual(z, t, b.gidx, Fk, b.frozen)
            with np.errstate(all="ignore"):
                Fn = np.bincount(b.gflat, sys._local(b, z[b.gidx], t).ravel(),
                                 minlength=sys.nz)
            bad = ~(np.abs(Fk - Fn) <= 1e-9 * (1.0 + np.abs(Fn)))
            if bad.any() and np.isfinite(Fn).all():
                k = int(np.flatnonzero(bad)[0])
                kernels.note_once(f"check:{b.model.name}",
                                  f"{b.model.name}: the compiled residual differs from the "
                                  f"numpy one at {sys.addresses[k]} ({Fk[k]!r} against "
                                  f"{Fn[k]!r}); the model keeps the numpy path")
                del self.kernels[j]
                self._set_calls()
                self.fallback = [bb for jj, bb in enumerate(sys.blocks)
                                 if jj not in self.kernels]
                self._pattern = None
        self._unchecked = set()

    def residual(self, z: np.ndarray, t: float) -> np.ndarray:
        # the hot path (several calls per step): the kernels called directly, no wrapper
        if z.dtype != np.float64 or not z.flags.c_contiguous or z.ndim != 1:
            z = np.ascontiguousarray(z, dtype=float).reshape(-1)
        if self._lazy is not None:
            self._restore()
        if self._unchecked:
            self._check(z, t)
        sys = self.sys
        if sys.J_net is not self._net_csr:
            self._net_update()
        F = np.empty(sys.nz)
        self._net_fn(*self._net_arrays, z, F)
        t = float(t)
        for fn, k, b in self._calls:
            fn(z, t, k.params(), b.gidx, F, *k._frozen(b.frozen))
        if not self._resolved:  # (after one call through the dispatchers: all compiled)
            self._resolve(z)
        if self.fallback:
            return sys.add_blocks(F, z, t, self.fallback)
        return F

    def _set_calls(self) -> None:
        """``[residual function, kernel, block]`` of every compiled model, in the blocks'
        order (the residual's loop), re-made whenever ``kernels`` changes; the function is the
        kernel's numba dispatcher until :meth:`_resolve` finds its compiled entry point."""
        blocks = self.sys.blocks
        self._calls = [[k._res, k, blocks[j]] for j, k in self.kernels.items()]
        self._resolved = False

    def _resolve(self, z: np.ndarray) -> None:
        """Call each residual kernel's compiled entry point directly, without the dispatcher's
        type resolution (about half of a small kernel's call). The argument types are fixed
        by construction: ``z`` and ``F`` float64 C vectors (checked / allocated by
        :meth:`residual`), the parameter matrix and the held status C arrays of float64 and
        bool (``ModelKernel.params`` / ``_frozen``), ``gidx`` the block's own array; the entry
        point is the dispatcher's overload for exactly those types, else the dispatcher stays."""
        from numba import typeof

        self._resolved = True
        self._net_entry()
        for c in self._calls:
            disp, k, b = c[0], c[1], c[2]
            if not hasattr(disp, "overloads"):
                continue
            sig = (typeof(z), typeof(0.0), typeof(k.params()), typeof(b.gidx), typeof(z),
                   typeof(0), typeof(k._no_frozen))
            cres = disp.overloads.get(sig)
            if cres is not None:
                c[0] = cres.entry_point

    def _net_update(self) -> None:
        J = self.sys.J_net.tocsr()
        J.sort_indices()
        self._net_arrays = (J.indptr, J.indices, np.ascontiguousarray(J.data, dtype=float))
        self._net_csr = self.sys.J_net
        self._net_entry()

    def _net_entry(self) -> None:
        """The product's compiled entry point for the current index types once it has been
        compiled for them (see :meth:`_resolve`), else its dispatcher."""
        self._net_fn = self._matvec
        if self._net_arrays is not None and hasattr(self._matvec, "overloads"):
            from numba import typeof

            z = np.zeros(1)
            cres = self._matvec.overloads.get(tuple(typeof(a) for a in self._net_arrays + (z, z)))
            if cres is not None:
                self._net_fn = cres.entry_point

    def _net_product(self, z: np.ndarray) -> np.ndarray:
        """``J_net z`` by the compiled CSR product (one call, no scipy dispatch)."""
        if self.sys.J_net is not self._net_csr:
            self._net_update()
        F = np.empty(self.sys.nz)
        self._matvec(*self._net_arrays, z, F)
        return F

    # ------------------------------------------------------------- Jacobian
    def _groups(self) -> list[tuple[np.ndarray, np.ndarray]]:
        sys = self.sys
        groups = []
        for j, k in self.kernels.items():
            g = sys.blocks[j].gidx
            groups.append((g[k.rows], g[k.cols]))
        for b in self.fallback:
            g = b.gidx
            shape = (g.shape[0], g.shape[0], g.shape[1])
            groups.append((np.broadcast_to(g[:, None, :], shape),
                           np.broadcast_to(g[None, :, :], shape)))
        return groups

    def pattern(self) -> _Pattern:
        """The pattern, (re)built when missing or when the network left it."""
        sys = self.sys
        coo = sys._net_coo
        pat = self._pattern
        if pat is not None and coo is self._net_src:
            return pat
        if pat is not None:
            pos = pat.find(coo.row, coo.col)
        if pat is None or pos is None:
            groups = self._groups()
            pat = self._pattern = _Pattern(sys.nz, [(coo.row.astype(np.int64),
                                                     coo.col.astype(np.int64))] + groups)
            pos = pat.pos[0]
            self._block_pos = pat.pos[1:]
        self._net_src = coo
        self._net_data = np.bincount(pos, coo.data.astype(float),
                                     minlength=pat.nnz).astype(float)
        return pat

    def jacobian_values(self, z: np.ndarray, t: float) -> np.ndarray:
        """The values of ``dF/dz`` on :meth:`pattern`."""
        sys = self.sys
        if self._lazy is not None:
            self._restore()
        pat = self.pattern()
        z = np.ascontiguousarray(z, dtype=float)
        data = self._net_data.copy()
        blocks = sys.blocks
        bpos = self._block_pos
        for q, (j, k) in enumerate(self.kernels.items()):
            b = blocks[j]
            k.jacobian(z, t, b.gidx, data, bpos[q], b.frozen)
        if self.fallback:
            off = len(self.kernels)
            for q, (_b, dR) in enumerate(sys._block_derivatives(z, t, self.fallback)):
                data += np.bincount(bpos[off + q].ravel(), dR.ravel(), minlength=pat.nnz)
        return data

    def jacobian(self, z: np.ndarray, t: float) -> sp.csc_matrix:
        data = self.jacobian_values(z, t)
        pat = self._pattern
        return sp.csc_matrix((data, pat.indices, pat.indptr), shape=(pat.nz, pat.nz))

    def jacobian_dense(self, z: np.ndarray, t: float) -> np.ndarray:
        data = self.jacobian_values(z, t)
        pat = self._pattern
        J = np.zeros(pat.nz * pat.nz)
        J[pat.flat] = data
        return J.reshape(pat.nz, pat.nz)

    def iteration_matrix(self, z: np.ndarray, t: float, dh: float) -> sp.csc_matrix:
        """``M - dh J`` in CSC form on the fixed pattern."""
        data = self.jacobian_values(z, t)
        data *= -dh
        pat = self._pattern
        data[pat.diag] += self.sys.M
        return sp.csc_matrix((data, pat.indices, pat.indptr), shape=(pat.nz, pat.nz))

    def algebraic_factor(self, z: np.ndarray, t: float, a: np.ndarray):
        """KLU factors of ``diag(1 - a) + diag(a) J`` on the fixed pattern (the re-solve of the
        algebraic variables, ``a`` = 1 on their rows), reusing the pattern's symbolic analysis;
        None without KLU. RuntimeError if singular."""
        if self.lu_kind != "klu" or not linsolve.klu_available():
            return None
        data = self.jacobian_values(z, t)
        pat = self._pattern
        data *= a[pat.indices]  # CSC: the row of each entry
        data[pat.diag] += 1.0 - a
        if self._klu is None or self._klu_for is not pat:
            self._klu = linsolve.klu_pattern(pat.nz, pat.indices, pat.indptr)
            self._klu_for = pat
        return self._klu.factor(data, "algebraic")

    def factor(self, z: np.ndarray, t: float, dh: float):
        """LU factors of ``M - dh J`` with a ``solve`` method (KLU with the symbolic analysis
        of the pattern kept and, through the direct binding, the pivot sequence reused while
        the pivots stay sound; or SuperLU; see :mod:`vscdyn.compile.linsolve`); RuntimeError
        if singular."""
        if self.lu_kind != "klu" or not linsolve.klu_available():
            return linsolve.superlu(self.iteration_matrix(z, t, dh))
        data = self.jacobian_values(z, t)
        data *= -dh
        pat = self._pattern
        data[pat.diag] += self.sys.M
        if self._klu is None or self._klu_for is not pat:
            self._klu = linsolve.klu_pattern(pat.nz, pat.indices, pat.indptr)
            self._klu_for = pat
        return self._klu.factor(data)
