"""The compiled TR-BDF2 step: one numba function that does what ``sim.simulate._step``,
``TRBDF2.step`` and ``Newton.solve`` do for the common case (see :mod:`.stepper`).

The models' kernels are called through first-class function values made from their addresses
(:func:`_res_fn`, :func:`_jac_fn`), so that this one function serves every system and is
compiled once and cached: the kernels' addresses, parameter matrices, index arrays and held
status arrive as flat arrays with a table of offsets and shapes.

The step (the equations in ``sim/integrator.py``'s module docstring, Bank et al. 1985):

    M (z_g - z_n)  = (gamma h / 2) (F(z_g) + F(z_n))
    M (z_1 - [z_g - (1-gamma)^2 z_n] / (gamma (2-gamma))) = ((1-gamma)/(2-gamma)) h F(z_1)

each stage solved by the modified Newton iteration of ``Newton.solve`` (Hairer & Wanner IV.8:
``eta = theta / (1 - theta)``, the LU of ``M - d h J`` kept while it contracts), the LU dense
by LAPACK's ``getrf`` (as ``DenseLU``).
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.linalg import _LAPACK, ensure_lapack

from .stepper import CROSSED, NEAR_LIMIT, NEWTON_FAILED, NONFINITE, OK, SINGULAR

_f64v = types.float64[::1]
_f64m = types.float64[:, ::1]
_i64m = types.int64[:, ::1]
_bm = types.boolean[:, ::1]
#: the kernels' signatures (``compile/codegen.py``)
RES_SIG = types.none(_f64v, types.float64, _f64m, _i64m, _f64v, types.int64, _bm)
JAC_SIG = types.none(_f64v, types.float64, _f64m, _i64m, _f64v, _i64m, types.int64, _bm)
ensure_lapack()
_getrf = _LAPACK().numba_xxgetrf(types.float64)  # (numba's binding of scipy's LAPACK)
_KIND = ord("d")
_RES_T = types.FunctionType(RES_SIG)
_JAC_T = types.FunctionType(JAC_SIG)


def _fn_codegen(ftype):
    def codegen(context, builder, sig, args):
        st = cgutils.create_struct_proxy(ftype)(context, builder)
        vp = ir.IntType(8).as_pointer()
        st.c_addr = builder.inttoptr(args[0], vp)
        st.py_addr = cgutils.get_null_value(vp)
        st.jit_addr = builder.inttoptr(args[1], vp)
        return st._getvalue()
    return codegen


@intrinsic
def _res_fn(typingctx, c_addr, jit_addr):
    """A residual kernel as a first-class function from its cfunc and numba addresses."""
    return _RES_T(types.int64, types.int64), _fn_codegen(_RES_T)


@intrinsic
def _jac_fn(typingctx, c_addr, jit_addr):
    return _JAC_T(types.int64, types.int64), _fn_codegen(_JAC_T)


@njit(cache=True)
def _residual(z, t, addrs, meta, Pf, gf, ff, indptr, indices, ndata, F):
    """``F(z, t)``: the network product (scipy's summation order) then each kernel."""
    for r in range(indptr.size - 1):
        acc = 0.0
        for k in range(indptr[r], indptr[r + 1]):
            acc += ndata[k] * z[np.uint64(indices[k])]
        F[r] = acc
    for q in range(addrs.shape[0]):
        m = meta[q]
        P = Pf[m[0]:m[0] + m[1] * m[2]].reshape((m[1], m[2]))
        g = gf[m[3]:m[3] + m[4] * m[5]].reshape((m[4], m[5]))
        fr = ff[m[10]:m[10] + m[11] * m[12]].reshape((m[11], m[12]))
        fn = _res_fn(addrs[q, 0], addrs[q, 1])
        fn(z, t, P, g, F, m[9], fr)


@njit(cache=True)
def lu_factor(At, ipiv):
    """LAPACK's ``dgetrf`` in place on ``At``, a C array holding the matrix transposed (that
    is, the matrix in column-major order, as LAPACK reads it): the same routine and library
    as ``DenseLU`` (scipy's LAPACK, which numba calls), so the same factors to the bit;
    ``ipiv`` 1-based. Returns LAPACK's ``info`` (``> 0``: exactly singular)."""
    n = At.shape[0]
    return _getrf(_KIND, n, n, At.ctypes, n, ipiv.ctypes)


@njit(cache=True, fastmath={"contract"})
def lu_solve(At, ipiv, b, x):
    """``x = A^-1 b`` from :func:`lu_factor`'s factors (``dgetrs``: the row interchanges,
    then the unit lower and the upper triangular solves column by column, as the reference
    BLAS ``dtrsv``; multiply-adds may be fused, as OpenBLAS's kernels fuse them)."""
    n = At.shape[0]
    for i in range(n):
        x[i] = b[i]
    for k in range(n):
        p = ipiv[k] - 1
        if p != k:
            tmp = x[k]
            x[k] = x[p]
            x[p] = tmp
    for j in range(n):
        xj = x[j]
        if xj != 0.0:
            col = At[j]
            for i in range(j + 1, n):
                x[i] -= xj * col[i]
    for j in range(n - 1, -1, -1):
        if x[j] != 0.0:
            col = At[j]
            xj = x[j] / col[j]
            x[j] = xj
            for i in range(j):
                x[i] -= xj * col[i]


@njit(cache=True)
def _factor(z, t, dh, addrs, meta, Pf, gf, ff, pf, ndata_pat, keys, M, LU, piv, slot):
    """``M - dh J`` into ``LU[slot]`` and factored; the Jacobian's values on the pattern (the
    network's then each kernel's, as ``CompiledEvaluator.jacobian_values``)."""
    n = M.size
    data = ndata_pat.copy()
    for q in range(addrs.shape[0]):
        m = meta[q]
        P = Pf[m[0]:m[0] + m[1] * m[2]].reshape((m[1], m[2]))
        g = gf[m[3]:m[3] + m[4] * m[5]].reshape((m[4], m[5]))
        pos = pf[m[6]:m[6] + m[7] * m[8]].reshape((m[7], m[8]))
        fr = ff[m[10]:m[10] + m[11] * m[12]].reshape((m[11], m[12]))
        fn = _jac_fn(addrs[q, 2], addrs[q, 3])
        fn(z, t, P, g, data, pos, m[9], fr)
    A = LU[slot]  # M - dh J transposed (column-major), as DenseLU hands it to LAPACK
    mdh = -dh
    A[:, :] = 0.0 * mdh  # (-0.0: the zeros of J scaled by -dh, as in Newton._factor)
    Af = A.reshape(n * n)
    for k in range(data.size):
        Af[keys[k]] = data[k] * mdh
    for i in range(n):
        A[i, i] += M[i]
    return lu_factor(A, piv[slot])


@njit(cache=True)
def _newton(stage, z0, zref, expl, t, dh, sys, st, fs, ist, cnt, LU, piv, ints, tol):
    """``Newton.solve`` for stage 1 (``M (y - zref) - dh (F(y) + expl)``) or stage 2
    (``M (y - zref) - dh F(y)``); returns (status, z). ``fs = [key, eta]``, ``ist = [age,
    lu_valid, slot, ...]``; ``ints = [max_iter, max_age, slow_iter]``."""
    addrs, meta, Pf, gf, ff, pf, indptr, indices, ndata, ndata_pat, keys, M = sys
    n = z0.size
    max_iter, max_age, slow_iter = ints[0], ints[1], ints[2]
    fresh = False
    if ist[1] == 0 or abs(fs[0] - dh) > 1e-12 * abs(dh) or ist[0] >= max_age:
        slot = 1 - st[0] if ist[2] == st[0] else ist[2]  # keep the step's first factors
        cnt[2] += 1
        if _factor(z0, t, dh, addrs, meta, Pf, gf, ff, pf, ndata_pat, keys, M, LU, piv, slot):
            return SINGULAR, z0
        cnt[3] += 1
        ist[2] = slot
        ist[1] = 1
        fs[0] = dh
        ist[0] = 0
        fresh = True
    mdh = -dh
    F = np.empty(n)
    dz = np.empty(n)
    for _att in range(2):
        z = z0.copy()
        prev = 0.0
        has_prev = False
        ok = False
        eta = max(fs[1], 1e-4) ** 0.8
        it = 0
        for it in range(max_iter):  # noqa: B007 - read after the loop, as Newton.solve's
            _residual(z, t, addrs, meta, Pf, gf, ff, indptr, indices, ndata, F)
            cnt[1] += 1
            cnt[4] += 1
            finite = True
            for i in range(n):
                f = F[i]
                if stage == 1:
                    f += expl[i]
                f *= mdh
                f += (z[i] - zref[i]) * M[i]
                F[i] = f
                if not np.isfinite(f):
                    finite = False
            if not finite:
                break
            lu_solve(LU[ist[2]], piv[ist[2]], F, dz)
            nd = 0.0
            for i in range(n):
                z[i] -= dz[i]
                a = abs(dz[i])
                if a > nd or a != a:  # (a NaN propagates, as numpy's maximum)
                    nd = a
            if has_prev:
                theta = nd / prev if prev > 0 else 0.0
                if theta > 0.9:
                    break
                eta = theta / (1.0 - theta)
            if eta * nd <= tol or nd <= 1e-3 * tol:
                ok = True
                break
            prev = nd
            has_prev = True
        if ok:
            fs[1] = eta
            ist[0] += 1
            if it >= slow_iter:
                ist[0] = max_age
            return OK, z
        fs[1] = 1.0
        if fresh:
            break
        slot = 1 - st[0] if ist[2] == st[0] else ist[2]
        cnt[2] += 1
        if _factor(z0, t, dh, addrs, meta, Pf, gf, ff, pf, ndata_pat, keys, M, LU, piv, slot):
            return SINGULAR, z0
        cnt[3] += 1
        ist[2] = slot
        ist[1] = 1
        fs[0] = dh
        ist[0] = 0
        fresh = True
    return NEWTON_FAILED, z0


@njit(cache=True)
def trbdf2_step(z, t, h, sys, nw, co, fs, ist, cnt, LU, piv, fnext, zdot, ints, tol, out):
    """One TR-BDF2 step from ``(t, z)`` of length ``h`` into ``out``; returns a status (OK:
    ``out`` holds the accepted, clipped point and the state is advanced; any other: the state
    is as before the call, ``out`` undefined).

    ``sys``: the system's arrays (see :func:`_newton`); ``nw = (g, near_lo, near_hi,
    beyond_lo, beyond_hi, lo, hi)``: the non-windup states and the thresholds of
    ``System.freeze_limits`` / ``pin_crossings``; ``co = [gamma, d, c1, c0]`` (``dh = d h``);
    ``fs = [key, eta]``; ``ist = [age, lu_valid, slot, has_f, has_zdot]``; ``cnt = [steps,
    nfev, njev, nlu, newton_iters]``; ``LU``/``piv`` two slots of factors (the factors the
    step starts with are kept, so that a step given back to Python starts from them)."""
    addrs, meta, Pf, gf, ff, pf, indptr, indices, ndata, ndata_pat, keys, M = sys
    g, near_lo, near_hi, beyond_lo, beyond_hi, lo, hi = nw
    # freeze_limits' fast case: no non-windup state near its limit
    for j in range(g.size):
        x = z[g[j]]
        if x >= near_hi[j] or x <= near_lo[j]:
            return NEAR_LIMIT
    n = z.size
    fs0 = fs.copy()
    ist0 = ist.copy()
    cnt0 = cnt.copy()
    st = np.empty(1, dtype=np.int64)
    st[0] = ist[2]
    gam, c1, c0 = co[0], co[2], co[3]
    dh = co[1] * h
    expl = np.empty(n)
    if ist[3] == 0:
        _residual(z, t, addrs, meta, Pf, gf, ff, indptr, indices, ndata, expl)
        cnt[1] += 1
        for i in range(n):
            if M[i] == 0.0:
                expl[i] = 0.0
    else:
        expl[:] = fnext
    tg = t + gam * h
    if ist[4] == 0:
        zg0 = z.copy()
    else:
        zg0 = np.empty(n)
        gh = gam * h
        for i in range(n):
            zg0[i] = zdot[i] * gh + z[i]
    status, zg = _newton(1, zg0, z, expl, tg, dh, sys, st, fs, ist, cnt, LU, piv, ints, tol)
    if status == OK:
        base = np.empty(n)
        z10 = np.empty(n)
        for i in range(n):
            base[i] = c1 * zg[i] - c0 * z[i]
            z10[i] = (zg[i] - z[i]) / gam + z[i]
        t1 = t + h
        status, z1 = _newton(2, z10, base, expl, t1, dh, sys, st, fs, ist, cnt, LU, piv, ints,
                             tol)
    if status == OK:
        for j in range(g.size):  # pin_crossings: a free state beyond its limit
            x = z1[g[j]]
            if x > beyond_hi[j] or x < beyond_lo[j]:
                status = CROSSED
                break
    if status != OK:
        fs[:] = fs0
        ist[:] = ist0
        cnt[:] = cnt0
        return status
    for i in range(n):
        fnext[i] = (z1[i] - base[i]) * M[i] / dh
        zdot[i] = (z1[i] - z[i]) / h
        out[i] = z1[i]
    ist[3] = 1
    ist[4] = 1
    cnt[0] += 1
    for j in range(g.size):  # clip_limits, then the derivative is re-evaluated
        k = g[j]
        x = out[k]
        c = min(max(x, lo[j]), hi[j])
        if c != x and x == x:  # (a NaN stays, and is reported below)
            out[k] = c
            ist[3] = 0
    for i in range(n):
        if not np.isfinite(out[i]):
            return NONFINITE
    return OK
