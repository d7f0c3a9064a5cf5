"""Small-signal analysis from the simulation's own Jacobian.

At an equilibrium ``z0`` of ``M z' = F(z)``, split the variables into states ``x`` (``M > 0``)
and algebraic variables ``y`` (``M = 0``) and the Jacobian into ``fx, fy, gx, gy``. Then::

    A = M_x^{-1} (fx - fy gy^{-1} gx)

The eigenvalues ``lambda = sigma + j w`` give frequency ``w / 2 pi`` and damping ratio
``-sigma / |lambda|``; participation factors ``p_ki = |l_ki r_ki| / sum_k |l_ki r_ki|`` from the
right (``r``) and left (``l``) eigenvectors (normalised per mode, as in Kundur ch. 12).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import SimulationError


@dataclass
class EigResult:
    """Eigenvalues of the linearised system, with state names and participation factors."""

    eigenvalues: np.ndarray
    state_names: list[str]
    participation: np.ndarray  # (n_states, n_modes)
    right: np.ndarray
    A: np.ndarray
    modes: list[dict] = field(default_factory=list)

    def electromechanical(self, fmin: float = 0.1, fmax: float = 3.0) -> list[dict]:
        """Oscillatory modes (positive imaginary part) in ``[fmin, fmax]`` Hz."""
        return [m for m in self.modes if m["imag"] > 0 and fmin <= m["freq_hz"] <= fmax]

    def to_dict(self, top: int = 5) -> dict:
        return {"modes": [dict(m, participation=dict(list(m["participation"].items())[:top]))
                          for m in self.modes]}


def state_matrix(sysm, z0: np.ndarray, t: float = 0.0) -> tuple[np.ndarray, list[str]]:
    """``A = M_x^{-1}(fx - fy gy^{-1} gx)`` and the names of the states."""
    J = sp.csr_matrix(sysm.jacobian(z0, t))
    xs = np.flatnonzero(~sysm.is_alg)
    ys = np.flatnonzero(sysm.is_alg)
    fx = J[xs][:, xs].toarray()
    fy = J[xs][:, ys]
    gx = J[ys][:, xs]
    gy = J[ys][:, ys].tocsc()
    try:
        lu = spla.splu(gy)
    except RuntimeError as exc:
        raise SimulationError(f"the algebraic Jacobian gy is singular ({exc}): the network "
                              "cannot be solved at this operating point") from None
    Ared = fx - fy @ lu.solve(gx.toarray())
    A = Ared / sysm.M[xs][:, None]
    return np.asarray(A), [sysm.addresses[k] for k in xs]


def eigenanalysis(sysm, z0: np.ndarray, t: float = 0.0) -> EigResult:
    """Eigenvalues, damping, frequency and participation factors of the linearised system."""
    A, names = state_matrix(sysm, z0, t)
    lam, vl, vr = la.eig(A, left=True, right=True)
    order = np.lexsort((-np.abs(lam.imag), lam.real))[::-1]
    lam, vl, vr = lam[order], vl[:, order], vr[:, order]
    # normalise left vectors so that l_i^H r_i = 1
    scale = np.einsum("ij,ij->j", vl.conj(), vr)
    vl = vl / scale.conj()
    pf = np.abs(vl.conj() * vr)
    pf = pf / np.maximum(pf.sum(axis=0, keepdims=True), 1e-300)
    modes = []
    for k, l in enumerate(lam):
        mag = abs(l)
        damping = float(-l.real / mag) if mag > 1e-12 else 1.0
        part = {names[i]: float(pf[i, k]) for i in np.argsort(-pf[:, k])[:10]}
        modes.append({"real": float(l.real), "imag": float(l.imag),
                      "freq_hz": float(abs(l.imag) / (2 * np.pi)), "damping": damping,
                      "participation": part})
    return EigResult(lam, names, pf, vr, A, modes)
