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
from numba.core.imputils import impl_ret_borrowed
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array
from numba.np.linalg import _LAPACK, ensure_lapack

from .stepstatus import CROSSED, NEAR_LIMIT, NEWTON_FAILED, NONFINITE, OK, SINGULAR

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


@intrinsic
def _view2d(typingctx, flat, off, rows, cols):
    """``flat[off:off + rows * cols]`` as a C array of shape ``(rows, cols)`` sharing
    ``flat``'s memory (numpy's ``reshape`` without its error paths, which cost most of this
    module's compile time)."""
    rettype = types.Array(flat.dtype, 2, "C")

    def codegen(context, builder, sig, args):
        fl, o, r, c = args
        src = make_array(sig.args[0])(context, builder, fl)
        dst = make_array(rettype)(context, builder)
        isz = context.get_abi_sizeof(context.get_data_type(flat.dtype))
        itemsize = context.get_constant(types.intp, isz)
        populate_array(dst, data=builder.gep(src.data, [o]),
                       shape=cgutils.pack_array(builder, [r, c]),
                       strides=cgutils.pack_array(builder, [builder.mul(c, itemsize), itemsize]),
                       itemsize=itemsize, meminfo=src.meminfo, parent=src.parent)
        return impl_ret_borrowed(context, builder, rettype, dst._getvalue())

    return rettype(flat, types.intp, types.intp, types.intp), codegen


@njit(cache=True, error_model="numpy")
def _residual(z, t, sys, F):
    """``F(z, t)``: the network product (scipy's summation order) then each kernel."""
    addrs, meta, Pf, gf, ff = sys[0], sys[1], sys[2], sys[3], sys[4]
    indptr, indices, ndata = sys[6], sys[7], sys[8]
    for r in range(indptr.size - 1):
        acc = 0.0
        for k in range(indptr[r], indptr[r + 1]):
            acc += ndata[k] * z[np.uint64(indices[k])]
        F[r] = acc
    for q in range(addrs.shape[0]):
        m = meta[q]
        P = _view2d(Pf, m[0], m[1], m[2])
        g = _view2d(gf, m[3], m[4], m[5])
        fr = _view2d(ff, m[10], m[11], m[12])
        fn = _res_fn(addrs[q, 0], addrs[q, 1])
        fn(z, t, P, g, F, m[9], fr)


@njit(cache=True, error_model="numpy")
def lu_factor(At, ipiv):
    """LAPACK's ``dgetrf`` in place on ``At``, a C array holding the matrix transposed (that
    is, the matrix in column-major order, as LAPACK reads it): the same routine and library
    as ``DenseLU`` (scipy's LAPACK, which numba calls), so the same factors to the bit;
    ``ipiv`` 1-based. Returns LAPACK's ``info`` (``> 0``: exactly singular)."""
    n = At.shape[0]
    return _getrf(_KIND, n, n, At.ctypes, n, ipiv.ctypes)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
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


@njit(cache=True, error_model="numpy")
def _factor(z, t, dh, sys, LU, piv, slot):
    """``M - dh J`` into ``LU[slot]`` and factored; the Jacobian's values on the pattern (the
    network's then each kernel's, as ``CompiledEvaluator.jacobian_values``)."""
    addrs, meta, Pf, gf, ff, pf = sys[0], sys[1], sys[2], sys[3], sys[4], sys[5]
    ndata_pat, keys, M = sys[9], sys[10], sys[11]
    n = M.size
    data = ndata_pat.copy()
    for q in range(addrs.shape[0]):
        m = meta[q]
        P = _view2d(Pf, m[0], m[1], m[2])
        g = _view2d(gf, m[3], m[4], m[5])
        pos = _view2d(pf, m[6], m[7], m[8])
        fr = _view2d(ff, m[10], m[11], m[12])
        fn = _jac_fn(addrs[q, 2], addrs[q, 3])
        fn(z, t, P, g, data, pos, m[9], fr)
    A = LU[slot]  # M - dh J transposed (column-major), as DenseLU hands it to LAPACK
    mdh = -dh
    mz = 0.0 * mdh  # (-0.0: the zeros of J scaled by -dh, as in Newton._factor)
    for i in range(n):
        for j in range(n):
            A[i, j] = mz
    for k in range(data.size):
        c = keys[k] // n  # (the pattern's key: column * n + row)
        A[c, keys[k] - c * n] = data[k] * mdh
    for i in range(n):
        A[i, i] += M[i]
    return lu_factor(A, piv[slot])


@njit(cache=True, error_model="numpy")
def _refactor(z0, t, dh, sys, st, fs, ist, cnt, LU, piv):
    """``Newton._factor``: a fresh LU at ``z0`` (into the slot the step did not start with, so
    that those factors survive a step given back); False if singular."""
    slot = 1 - st[0] if ist[2] == st[0] else ist[2]
    cnt[2] += 1
    if _factor(z0, t, dh, sys, LU, piv, slot):
        return False
    cnt[3] += 1
    ist[2] = slot
    ist[1] = 1
    fs[0] = dh
    ist[0] = 0
    return True


@njit(cache=True, error_model="numpy")
def _stage_residual(stage, z, zref, expl, t, dh, sys, F):
    """Stage 1: ``M (z - zref) - dh (F(z) + expl)``; stage 2: ``M (z - zref) - dh F(z)`` (the
    operations of ``TRBDF2.step``'s ``r1`` / ``r2``, in their order); False if not finite."""
    _residual(z, t, sys, F)
    M = sys[11]
    mdh = -dh
    finite = True
    for i in range(z.size):
        f = F[i]
        if stage == 1:
            f += expl[i]
        f *= mdh
        f += (z[i] - zref[i]) * M[i]
        F[i] = f
        if not f - f == 0.0:  # inf or NaN
            finite = False
    return finite


@njit(cache=True, error_model="numpy")
def _chord(z, dz):
    """``z -= dz``; returns ``max |dz|`` (a NaN propagates, as numpy's maximum)."""
    nd = 0.0
    for i in range(z.size):
        z[i] -= dz[i]
        a = abs(dz[i])
        if a > nd or a != a:
            nd = a
    return nd


@njit(cache=True, error_model="numpy")
def _newton(stage, z0, zref, expl, t, dh, sys, st, fs, ist, cnt, LU, piv, ints, tol):
    """``Newton.solve`` for one stage (:func:`_stage_residual`); returns (status, z).
    ``fs = [key, eta]``, ``ist = [age, lu_valid, slot, ...]``, ``ints = [max_iter, max_age,
    slow_iter, 1, 2]`` (the stage numbers from an array: one compiled function for both)."""
    max_iter, max_age, slow_iter = ints[0], ints[1], ints[2]
    fresh = False
    if ist[1] == 0 or abs(fs[0] - dh) > 1e-12 * abs(dh) or ist[0] >= max_age:
        if not _refactor(z0, t, dh, sys, st, fs, ist, cnt, LU, piv):
            return SINGULAR, z0
        fresh = True
    F = np.empty(z0.size)
    dz = np.empty(z0.size)
    for _att in range(2):
        z = z0.copy()
        prev = 0.0
        has_prev = False
        ok = False
        eta = max(fs[1], 1e-4) ** 0.8
        it = 0
        for it in range(max_iter):  # noqa: B007 - read after the loop, as Newton.solve's
            finite = _stage_residual(stage, z, zref, expl, t, dh, sys, F)
            cnt[1] += 1
            cnt[4] += 1
            if not finite:
                break
            lu_solve(LU[ist[2]], piv[ist[2]], F, dz)
            nd = _chord(z, dz)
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
        if not _refactor(z0, t, dh, sys, st, fs, ist, cnt, LU, piv):
            return SINGULAR, z0
        fresh = True
    return NEWTON_FAILED, z0


@njit(cache=True, error_model="numpy")
def _near(z, nw):
    """``System.freeze_limits``' test: a non-windup state at or near a limit."""
    g, near_lo, near_hi = nw[0], nw[1], nw[2]
    for j in range(g.size):
        x = z[g[j]]
        if x >= near_hi[j] or x <= near_lo[j]:
            return True
    return False


@njit(cache=True, error_model="numpy")
def _crossed(z, nw, held, given):
    """``System.pin_crossings``' test: a free state (not ``held``, when ``given``) beyond its
    limit."""
    g, beyond_lo, beyond_hi = nw[0], nw[3], nw[4]
    for j in range(g.size):
        if given and held[j]:
            continue
        x = z[g[j]]
        if x > beyond_hi[j] or x < beyond_lo[j]:
            return True
    return False


@njit(cache=True, error_model="numpy")
def _accept(z, z1, base, h, dh, M, nw, ist, fnext, zdot, out, aux, sync):
    """The stage derivative and the predictor kept (``TRBDF2.step``), ``System.clip_limits``
    on ``out`` and the finiteness test; ``aux`` = the largest and smallest of ``out[sync]``
    (the rotor angles)."""
    for i in range(z.size):
        fnext[i] = (z1[i] - base[i]) * M[i] / dh
        zdot[i] = (z1[i] - z[i]) / h
        out[i] = z1[i]
    ist[3] = 1
    ist[4] = 1
    g, lo, hi = nw[0], nw[5], nw[6]
    for j in range(g.size):  # clip, then the derivative is re-evaluated
        k = g[j]
        x = out[k]
        c = min(max(x, lo[j]), hi[j])
        if c != x and x == x:  # (a NaN stays, and is reported)
            out[k] = c
            ist[3] = 0
    for i in range(out.size):
        if not out[i] - out[i] == 0.0:  # inf or NaN
            return False
    if sync.size:
        a = out[sync[0]]
        b = a
        for k in sync:
            a = max(a, out[k])
            b = min(b, out[k])
        aux[0] = a
        aux[1] = b
    else:  # (no machine in service)
        aux[0] = -np.inf
        aux[1] = np.inf
    return True


@njit(cache=True, error_model="numpy")
def _put(a, b):
    for i in range(a.size):
        a[i] = b[i]


@njit(cache=True, error_model="numpy")
def trbdf2_step(z, t, h, sys, nw, co, fs, ist, cnt, LU, piv, fnext, zdot, ints, tol, out,
                aux, sync, held):
    """One TR-BDF2 step from ``(t, z)`` of length ``h`` into ``out``; returns a status (OK:
    ``out`` holds the accepted, clipped point and the state is advanced; NONFINITE: the same,
    not finite; any other: the state is as before the call, ``out`` undefined).

    ``sys``: the system's arrays (see ``CompiledStepper.rebuild``); ``nw = (g, near_lo,
    near_hi, beyond_lo, beyond_hi, lo, hi)``: the non-windup states and the thresholds of
    ``System.freeze_limits`` / ``pin_crossings``; ``co = [gamma, d, c1, c0]`` (``dh = d h``);
    ``fs = [key, eta]``; ``ist = [age, lu_valid, slot, has_f, has_zdot]``; ``cnt = [steps,
    nfev, njev, nlu, newton_iters]``; ``LU``/``piv`` two slots of factors (the factors the
    step starts with are kept, so that a step given back to Python starts from them);
    ``aux``: the extremes of ``out[sync]``; ``ints[5]`` 1 when the caller has frozen the
    limits (``held``: which non-windup states are held, the kernels' status in ``sys``), else
    0 (the freeze test here: no state near a limit, none held)."""
    given = ints[5] != 0  # the held status set by System.freeze_limits (in the kernels' ff)
    if not given and _near(z, nw):
        return NEAR_LIMIT
    n = z.size
    M = sys[11]
    fs0 = fs.copy()
    ist0 = ist.copy()
    cnt0 = cnt.copy()
    st = np.empty(1, dtype=np.int64)
    st[0] = ist[2]
    gam, c1, c0 = co[0], co[2], co[3]
    dh = co[1] * h
    expl = np.empty(n)
    if ist[3] == 0:
        _residual(z, t, sys, expl)
        cnt[1] += 1
        for i in range(n):
            if M[i] == 0.0:
                expl[i] = 0.0
    else:
        for i in range(n):
            expl[i] = fnext[i]
    zg0 = z.copy()
    if ist[4] != 0:
        gh = gam * h
        for i in range(n):
            zg0[i] = zdot[i] * gh + z[i]
    status, zg = _newton(ints[3], zg0, z, expl, t + gam * h, dh, sys, st, fs, ist, cnt, LU, piv,
                         ints, tol)
    base = np.empty(n)
    if status == OK:
        z10 = np.empty(n)
        for i in range(n):
            base[i] = c1 * zg[i] - c0 * z[i]
            z10[i] = (zg[i] - z[i]) / gam + z[i]
        status, z1 = _newton(ints[4], z10, base, expl, t + h, dh, sys, st, fs, ist, cnt, LU, piv,
                             ints, tol)
        if status == OK and _crossed(z1, nw, held, given):
            status = CROSSED
    if status != OK:
        _put(fs, fs0)  # (loops: a slice assignment's shape check costs seconds of compile)
        _put(ist, ist0)
        _put(cnt, cnt0)
        return status
    cnt[0] += 1
    if not _accept(z, z1, base, h, dh, M, nw, ist, fnext, zdot, out, aux, sync):
        return NONFINITE
    return OK
