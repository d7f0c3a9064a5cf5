"""Assembly of the differential-algebraic system ``M z' = F(z, t)``.

``z`` holds every variable of the case: the bus voltages (``bus.<name>.vr``, ``.vi``, real and
imaginary parts in the network frame) and each model's states and algebraic variables, in that
order. ``M`` is diagonal: a model's ``T_s`` for its states, 0 for algebraic variables, so that
one residual function and one Jacobian serve the integrator, the algebraic re-solution at
events and the small-signal analysis (``A = fx - fy gy^-1 gx`` is the Schur complement of the
zero-mass block).

The bus rows hold the current balance ``0 = sum(I_injected) - (Y V)`` in real form; devices
add their injections through their ``vr``/``vi`` links, constant-impedance loads and faults are
in ``Y``.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass
from operator import itemgetter

import numpy as np
import scipy.sparse as sp

from ..errors import SimulationError
from ..models.base import Model, VarView
from .limits import LimitHolding

#: up to this many variables ``J_net z`` is a dense product (cheaper than scipy's sparse one);
#: below OpenBLAS's threading threshold for gemv (m n < 9216), so that no BLAS threads spin
DENSE_NET_MAX = 95


@dataclass
class Block:
    """One model and the global indices of its local variables (shape (n_local, n_inst))."""

    model: Model
    gidx: np.ndarray
    pos: dict[str, int]
    n_own: int
    nw_rows: list[tuple[int, np.ndarray, np.ndarray]]  # (local row, lower, upper)
    frozen: list[np.ndarray] | None = None  # limit status held during a step (freeze_limits)
    vec_fd: bool | None = None  # stacked differences work for this model (None: untested)
    scalar: bool = False  # single-point residuals through Model.residual_scalar (rule 9)
    scalar_checked: bool = False  # the scalar path was compared with the numpy one

    def __post_init__(self) -> None:
        m = self.model
        self.names = m.local_names()
        self.gflat = self.gidx.ravel()
        #: per instance, the global index of each local variable (scalar path)
        self.inst_addr = [dict(zip(self.names, col, strict=True))
                          for col in self.gidx.T.tolist()]
        #: (state, lower-limit parameter, upper-limit parameter)
        self.nw_names = [(st, lo, hi) for st, (lo, hi) in m.nonwindup.items()]
        self.scalar = type(m).has_scalar() and 0 < m.n <= m.scalar_max_n
        self._scalar_views()

    def _scalar_views(self) -> None:
        """The scalar path's view of one instance's variables (a namedtuple: attributes by
        name), and per instance the getter of its values from ``z`` as a list."""
        self.vtype = namedtuple(f"{self.model.name}_vars", self.names)
        self.getters = [itemgetter(*col) if len(col) > 1 else itemgetter(slice(col[0],
                                                                               col[0] + 1))
                        for col in self.gidx.T.tolist()]

    # the namedtuple class is made here, so it is not picklable: rebuilt on unpickling
    def __getstate__(self) -> dict:
        d = self.__dict__.copy()
        del d["vtype"], d["getters"]
        return d

    def __setstate__(self, d: dict) -> None:
        self.__dict__.update(d)
        self._scalar_views()


def _compiled_evaluator(system: System):
    """The compiled evaluator of ``system`` (:func:`vscdyn.compile.attach`), or None."""
    from ..compile import attach

    return attach(system)


class System(LimitHolding):
    """The assembled DAE of a case; see the module docstring."""

    def __init__(self, bus_names: list[str], models: list[Model], base_mva: float,
                 freq_hz: float):
        self.bus_names = list(bus_names)
        self.nb = len(bus_names)
        self.base_mva = base_mva
        self.freq_hz = freq_hz
        self.w_b = 2 * np.pi * freq_hz
        self.models = [m for m in models if m.n > 0]
        addresses: list[str] = []
        for b in self.bus_names:
            addresses += [f"bus.{b}.vr", f"bus.{b}.vi"]
        for m in self.models:
            m.sbase = base_mva
            m.w_b = self.w_b
            m.f_n = freq_hz
            for i in range(m.n):
                for var in m.states + m.algebs:
                    addresses.append(m.address(i, var))
        self.addresses = addresses
        self.index = {a: k for k, a in enumerate(addresses)}
        if len(self.index) != len(addresses):
            dup = [a for a in addresses if addresses.count(a) > 1][:5]
            raise SimulationError(f"duplicate variables {dup}: two devices with the same name?")
        self.nz = len(addresses)
        self.vr_idx = np.arange(0, 2 * self.nb, 2)
        self.vi_idx = np.arange(1, 2 * self.nb, 2)
        self.blocks: list[Block] = []
        for m in self.models:
            names = m.local_names()
            gidx = np.empty((len(names), m.n), dtype=np.int64)
            for i in range(m.n):
                for k, var in enumerate(names):
                    a = m.address(i, var)
                    if a not in self.index:  # an optional input without its provider
                        a = m.fallback_address(i, var) or a
                    if a not in self.index:
                        raise SimulationError(
                            f"{m.name} {m.names[i]!r}: its input {var!r} refers to {a!r}, "
                            "which no device or bus provides (missing machine or unknown bus?)")
                    gidx[k, i] = self.index[a]
            pos = {n: k for k, n in enumerate(names)}
            nw = []
            for st, (lo, hi) in m.nonwindup.items():
                nw.append((pos[st], getattr(m.p, lo), getattr(m.p, hi)))
            self.blocks.append(Block(m, gidx, pos, len(m.states) + len(m.algebs), nw))
        self.refresh_mass()
        self.J_net = sp.csr_matrix((self.nz, self.nz))
        self._J_dense: np.ndarray | None = None
        self._net_coo = self.J_net.tocoo()
        self._jflat: np.ndarray | None = None  # flat (row, col) of every block derivative
        self._nw_cache = None  # see _nw_all
        self._nw_thresholds = None
        self._none_held = False  # freeze_limits found no state near a limit
        self._nw_step = None  # what freeze_limits read of _nw_all, until release_limits
        self._nw_read = False  # (True once it has: _nw_step may be None, no such state)
        # --- compiled evaluation (vscdyn.compile): when an evaluator is attached, residual,
        # jacobian and jacobian_dense delegate to it; None keeps the numpy path below
        self.evaluator = _compiled_evaluator(self)

    # ------------------------------------------------------------------ mass
    def refresh_mass(self) -> None:
        """(Re)compute ``M`` from the models' time constants."""
        M = np.zeros(self.nz)
        for b in self.blocks:
            ms = b.model.mass()
            for k, st in enumerate(b.model.states):
                M[b.gidx[k]] = ms.get(st, 1.0)
        self.M = M
        self.is_alg = M == 0.0

    # --------------------------------------------------------------- network
    def set_ybus(self, Y: sp.spmatrix) -> None:
        """Install the network admittance matrix (complex, bus order) as ``-Y V`` rows."""
        Y = sp.coo_matrix(Y)
        G, B = Y.data.real, Y.data.imag
        r, c = Y.row, Y.col
        rows = np.concatenate([2 * r, 2 * r, 2 * r + 1, 2 * r + 1])
        cols = np.concatenate([2 * c, 2 * c + 1, 2 * c, 2 * c + 1])
        vals = np.concatenate([-G, B, -B, -G])
        self.J_net = sp.csr_matrix((vals, (rows, cols)), shape=(self.nz, self.nz))
        self._J_dense = self.J_net.toarray() if self.nz <= DENSE_NET_MAX else None
        self._net_coo = self.J_net.tocoo()
        self.Y = sp.csr_matrix(Y)

    def voltages(self, z: np.ndarray) -> np.ndarray:
        return z[self.vr_idx] + 1j * z[self.vi_idx]

    # -------------------------------------------------------------- residual
    def _local(self, b: Block, u: np.ndarray, t: float) -> np.ndarray:
        r = b.model.residual(VarView(u, b.pos), t)
        R = np.zeros(u.shape)
        pos = b.pos
        for name, val in r.items():
            R[pos[name]] = val
        for j, (k, lo, hi) in enumerate(b.nw_rows):
            x = u[k]
            f = R[k]
            stop = (((x >= hi) & (f > 0)) | ((x <= lo) & (f < 0)) if b.frozen is None
                    else b.frozen[j])
            R[k] = np.where(stop, 0.0, f)
        return R

    def residual(self, z: np.ndarray, t: float) -> np.ndarray:
        """``F(z, t)``.

        Models with a scalar path (contract rule 9) are evaluated instance by instance on
        Python floats and summed into a list; the others as arrays (``_local``)."""
        if self.evaluator is not None:  # (a new array in both cases: callers may edit it)
            return self.evaluator.residual(z, t)
        return self.add_blocks(self._net_product(z), z, t, self.blocks)

    def add_blocks(self, F: np.ndarray, z: np.ndarray, t: float, blocks) -> np.ndarray:
        """``F`` plus the residuals of ``blocks`` (numpy or scalar path, as each block has);
        the compiled evaluator uses it for the models it does not compile."""
        scalar = []
        for b in blocks:
            if b.scalar:
                scalar.append(b)
            else:
                F += np.bincount(b.gflat, self._local(b, z[b.gidx], t).ravel(),
                                 minlength=self.nz)
        if not scalar:
            return F
        Fl = F.tolist()
        zl = z.tolist()
        for b in scalar:
            self._scalar_block(b, z, t, Fl, zl)
        return np.array(Fl)

    def _net_product(self, z: np.ndarray) -> np.ndarray:
        """``J_net z`` (dense for small systems: scipy's per-call overhead dominates)."""
        Jd = self._J_dense
        if Jd is not None:
            return Jd @ z
        return self.J_net @ z

    def _scalar_block(self, b: Block, z: np.ndarray, t: float, Fl: list[float],
                      zl: list[float] | None = None) -> None:
        """Add one block's residual, from :meth:`Model.residual_scalar`, into ``Fl``
        (``zl``: ``z`` as a list, if the caller has it)."""
        m = b.model
        make = b.vtype._make
        if zl is None:
            zl = z.tolist()
        try:
            f = m.residual_scalar
            ps = m.scalar_params()
            if len(ps) == 1:
                out = [f(make(b.getters[0](zl)), ps[0], t)]
            else:
                out = [f(make(get(zl)), p, t) for get, p in zip(b.getters, ps, strict=True)]
            if b.nw_names:
                self._scalar_nonwindup(b, zl, out, ps)
        except (ArithmeticError, ValueError):  # Python raised where numpy gives inf or nan
            R = self._local(b, z[b.gidx], t)
            for k, val in zip(b.gflat.tolist(), R.ravel().tolist(), strict=True):
                Fl[k] += val
            return
        if not b.scalar_checked:
            self._check_scalar(b, z, t, out)
        if len(out) == 1:
            g = b.inst_addr[0]
            for name, val in out[0].items():
                Fl[g[name]] += val
            return
        for g, r in zip(b.inst_addr, out, strict=True):
            for name, val in r.items():
                Fl[g[name]] += val

    @staticmethod
    def _scalar_nonwindup(b: Block, zl: list[float], out: list[dict], ps: list) -> None:
        """The non-windup rule of :meth:`_local` on the scalar path's dicts (``zl``: the
        point as a list)."""
        for j, (st, lo, hi) in enumerate(b.nw_names):
            for i, r in enumerate(out):
                f = r.get(st)
                if f is None:
                    continue
                if b.frozen is None:
                    x = zl[b.inst_addr[i][st]]
                    p = ps[i]
                    stop = (x >= getattr(p, hi) and f > 0) or (x <= getattr(p, lo) and f < 0)
                else:
                    stop = b.frozen[j][i]
                if stop:
                    r[st] = 0.0

    def _check_scalar(self, b: Block, z: np.ndarray, t: float, out: list[dict]) -> None:
        """Compare the first scalar evaluation of a block with its numpy residual."""
        b.scalar_checked = True
        R = self._local(b, z[b.gidx], t)
        Rs = np.zeros_like(R)
        for i, r in enumerate(out):
            for name, val in r.items():
                Rs[b.pos[name], i] = val
        scale = 1e-9 * np.maximum(1.0, np.abs(R))
        bad = ~(np.abs(Rs - R) <= scale)
        if bad.any() and np.all(np.isfinite(R)):
            j, i = (int(x[0]) for x in np.nonzero(bad))
            raise SimulationError(
                f"{b.model.name} {b.model.names[i]}: residual_scalar disagrees with residual in "
                f"the equation of {b.names[j]!r} ({Rs[j, i]!r} against {R[j, i]!r}); the two "
                "paths of contract rule 9 must be the same equations")

    def jacobian(self, z: np.ndarray, t: float) -> sp.csc_matrix:
        """``dF/dz``: the network block exactly, each model by forward differences
        (:meth:`_block_derivatives`)."""
        if self.evaluator is not None:
            return self.evaluator.jacobian(z, t)
        coo = self._net_coo
        rows, cols, vals = [coo.row], [coo.col], [coo.data]
        for b, dR in self._block_derivatives(z, t):
            # dR[j, k, i] = d R_j / d u_k for instance i
            nzm = dR != 0.0
            r_idx = np.broadcast_to(b.gidx[:, None, :], dR.shape)
            c_idx = np.broadcast_to(b.gidx[None, :, :], dR.shape)
            rows.append(r_idx[nzm])
            cols.append(c_idx[nzm])
            vals.append(dR[nzm])
        J = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(self.nz, self.nz))
        return J.tocsc()

    def jacobian_dense(self, z: np.ndarray, t: float) -> np.ndarray:
        """:meth:`jacobian` as a dense array (for small systems, where building the sparse
        matrix costs more than the differences)."""
        if self.evaluator is not None:
            return self.evaluator.jacobian_dense(z, t)
        nz = self.nz
        if self._jflat is None:
            self._jflat = np.concatenate(
                [(b.gidx[:, None, :] * nz + b.gidx[None, :, :]).ravel() for b in self.blocks]
                + [np.zeros(0, dtype=np.int64)])
        vals = [dR.ravel() for _b, dR in self._block_derivatives(z, t)]
        J = np.bincount(self._jflat, np.concatenate(vals + [np.zeros(0)]),
                        minlength=nz * nz).reshape(nz, nz)
        J += self.J_net.toarray() if self._J_dense is None else self._J_dense
        return J

    def _block_derivatives(self, z: np.ndarray, t: float,
                           blocks: list[Block] | None = None) -> list[tuple[Block, np.ndarray]]:
        """Per block (of ``blocks``, default all), ``dR[j, k, i] = d R_j / d u_k`` of instance
        ``i`` by forward differences.

        All perturbations of a block are evaluated in one residual call: the local array gets a
        middle axis, ``(n_local, 1 + n_local, n_inst)``, slice 0 unperturbed and slice ``k + 1``
        with variable ``k`` perturbed (the contract makes residuals valid for any trailing
        shape). The first time, the result is compared with one call per variable; a model
        whose residual does not broadcast falls back to that loop.
        """
        out = []
        for b in self.blocks if blocks is None else blocks:
            u0 = z[b.gidx]
            h = 1e-7 * np.maximum(1.0, np.abs(u0))  # (n_local, n_inst)
            if b.vec_fd is not False:
                dR = self._fd_stacked(b, u0, h, t)
                if b.vec_fd is None:
                    ref = self._fd_loop(b, u0, h, t)
                    ok = dR is not None and dR.shape == ref.shape and np.allclose(
                        dR, ref, rtol=1e-6, atol=1e-6 * max(1.0, float(np.abs(ref).max())))
                    b.vec_fd = bool(ok)
                    dR = dR if ok else ref
            else:
                dR = self._fd_loop(b, u0, h, t)
            out.append((b, dR))
        return out

    def _fd_stacked(self, b: Block, u0: np.ndarray, h: np.ndarray, t: float):
        nl, n = u0.shape
        U = np.repeat(u0[:, None, :], nl + 1, axis=1)
        k = np.arange(nl)
        U[k, k + 1, :] += h
        try:
            with np.errstate(all="ignore"):
                R = self._local(b, U, t)
        except Exception:  # a residual that does not broadcast: use the loop
            b.vec_fd = False
            return None
        if R.shape != U.shape:
            b.vec_fd = False
            return None
        return (R[:, 1:, :] - R[:, :1, :]) / h[None, :, :]

    def _fd_loop(self, b: Block, u0: np.ndarray, h: np.ndarray, t: float) -> np.ndarray:
        nl, n = u0.shape
        R0 = self._local(b, u0, t)
        dR = np.empty((nl, nl, n))
        for k in range(nl):
            u = u0.copy()
            u[k] += h[k]
            dR[:, k, :] = (self._local(b, u, t) - R0) / h[k]
        return dR

    # ---------------------------------------------------------- diagnostics
    def worst(self, F: np.ndarray, mask: np.ndarray | None = None) -> tuple[str, float]:
        """The variable whose equation has the largest residual."""
        a = np.abs(F) if mask is None else np.where(mask, np.abs(F), 0.0)
        k = int(np.argmax(a))
        return self.addresses[k], float(a[k])

    def discrete_update(self, z: np.ndarray, t: float) -> list[str]:
        """Run every model's discrete logic (contract rule 11) at the point ``z``; returns
        the log lines of the actions taken (parameters changed in place)."""
        out: list[str] = []
        blocks = self.__dict__.get("_discrete_blocks")
        if blocks is None:  # (the blocks are fixed once assembled)
            blocks = self._discrete_blocks = [b for b in self.blocks
                                              if type(b.model).has_discrete()]
        for b in blocks:
            if not b.model.discrete_idle(z, b.gidx, b.pos):
                out += b.model.discrete(VarView(z[b.gidx], b.pos), t)  # (fancy index: a copy)
        return out

    def local_trajectory(self, b: Block, Z: np.ndarray) -> VarView:
        """A view of a block's variables over a trajectory ``Z`` (nt, nz): arrays (nt, n)."""
        u = np.moveaxis(Z[:, b.gidx], 0, 1)  # (n_local, nt, n_inst)
        return VarView(u, b.pos)
