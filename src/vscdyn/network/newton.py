"""The Newton-Raphson iteration of the polar power flow (:func:`.powerflow.power_flow`): the
mismatch ``S(V) - S_spec`` at the PV and PQ buses and the Jacobian of ``S = V conj(Y V)`` in
the bus angles and magnitudes (plus the voltage-dependent loads), sparse, or dense for small
networks (the sparse matrices' overhead dominates below about a hundred buses)."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import MatrixRankWarning, spsolve

#: ``_Net``: the network arrays of :func:`.powerflow.power_flow` (``ybus``, the loads'
#: ``s_p``/``s_i``/``s_y``): not imported, the power flow imports this module
_Net = Any

#: networks of at most this many buses are solved with dense Jacobians
DENSE_MAX = 64


def _sparse_step(Y, V: np.ndarray, vm: np.ndarray, net: _Net, pvpq: np.ndarray,
                 pq: np.ndarray, F: np.ndarray) -> np.ndarray:
    """The Newton correction ``[d angle (PV, PQ); d |V| (PQ)]`` from the polar Jacobian
    ``dS/d angle = j diag(V) conj(diag(I) - Y diag(V))``, ``dS/d|V| = diag(V) conj(Y
    diag(V/|V|)) + conj(diag(I)) diag(V/|V|)`` (plus the voltage-dependent loads); NaN where
    the Jacobian is singular."""
    Ibus = Y @ V
    dV = sp.diags(V)
    dVn = sp.diags(np.divide(V, vm, out=np.zeros_like(V), where=vm > 0))
    dS_dVa = 1j * dV @ (sp.diags(Ibus) - Y @ dV).conj()
    dS_dVm = dV @ (Y @ dVn).conj() + sp.diags(np.conj(Ibus)) @ dVn
    dS_dVm = dS_dVm + sp.diags(net.s_i + 2 * net.s_y * vm)  # voltage-dependent loads
    J = sp.vstack([
        sp.hstack([dS_dVa[pvpq][:, pvpq].real, dS_dVm[pvpq][:, pq].real]),
        sp.hstack([dS_dVa[pq][:, pvpq].imag, dS_dVm[pq][:, pq].imag]),
    ], format="csc")
    with warnings.catch_warnings():
        warnings.simplefilter("error", MatrixRankWarning)
        try:
            return spsolve(J, -F)
        except (MatrixRankWarning, RuntimeError):
            return np.full(len(F), np.nan)


def _dense_step(Y: np.ndarray, V: np.ndarray, vm: np.ndarray, net: _Net, pvpq: np.ndarray,
                pq: np.ndarray, F: np.ndarray) -> np.ndarray:
    """:func:`_sparse_step` with ``Y`` a dense array (the same Jacobian, LAPACK's LU)."""
    Ibus = Y @ V
    vn = np.divide(V, vm, out=np.zeros_like(V), where=vm > 0)
    dS_dVa = -1j * V[:, None] * np.conj(Y * V[None, :])
    dS_dVa[np.diag_indices_from(dS_dVa)] += 1j * V * np.conj(Ibus)
    dS_dVm = V[:, None] * np.conj(Y * vn[None, :])
    dS_dVm[np.diag_indices_from(dS_dVm)] += np.conj(Ibus) * vn + net.s_i + 2 * net.s_y * vm
    J = np.block([[dS_dVa[np.ix_(pvpq, pvpq)].real, dS_dVm[np.ix_(pvpq, pq)].real],
                  [dS_dVa[np.ix_(pq, pvpq)].imag, dS_dVm[np.ix_(pq, pq)].imag]])
    try:
        return np.linalg.solve(J, -F)
    except np.linalg.LinAlgError:  # singular (spsolve's rank warning in the sparse path)
        return np.full(len(F), np.nan)


def newton(net: _Net, V: np.ndarray, pv: np.ndarray, pq: np.ndarray, s_gen: np.ndarray,
            extra: Callable[[np.ndarray], np.ndarray], tol: float, max_iter: int):
    """Solve from ``V``; return (V, converged, iterations, max mismatch, its bus index)."""
    # a small network in dense arrays: the same Newton steps without the sparse matrices'
    # overhead, which dominates below about a hundred buses
    dense = net.ybus.shape[0] <= DENSE_MAX
    Y = net.ybus.toarray() if dense else net.ybus
    pvpq = np.concatenate([pv, pq])
    npvpq = len(pvpq)

    def mismatch(V):
        vm = np.abs(V)
        spec = s_gen + extra(V) - (net.s_p + net.s_i * vm + net.s_y * vm**2)
        dS = V * np.conj(Y @ V) - spec
        return dS, np.concatenate([dS.real[pvpq], dS.imag[pq]])

    dS, F = mismatch(V)
    it = 0
    while True:
        err = np.max(np.abs(F)) if len(F) else 0.0
        if err < tol or it >= max_iter or not math.isfinite(err) or err > 1e10:
            break
        it += 1
        vm = np.abs(V)
        dx = (_dense_step if dense else _sparse_step)(Y, V, vm, net, pvpq, pq, F)
        if not np.all(np.isfinite(dx)):
            F = np.full_like(F, np.inf)
            break
        va = np.angle(V)
        va[pvpq] += dx[:npvpq]
        vm[pq] += dx[npvpq:]
        V = vm * np.exp(1j * va)
        dS, F = mismatch(V)
    err = float(np.max(np.abs(F))) if len(F) else 0.0
    where = np.concatenate([pvpq, pq])
    worst = int(where[np.argmax(np.abs(F))]) if len(F) else 0
    return V, bool(err < tol), it, err, worst
