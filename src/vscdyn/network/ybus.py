"""Bus admittance matrix.

Branch pi model with the ideal transformer ``t = tap*exp(j*shift)`` at the from side
(PSS/E and MATPOWER convention)::

    y_s = 1/(r + j x)
    Y_ff = (y_s + j b/2) / |t|^2      Y_ft = -y_s / conj(t)
    Y_tf = -y_s / t                   Y_tt =  y_s + j b/2

Shunts add ``(g_mw + j b_mvar)/S_b`` on the diagonal (``b_mvar`` injected at 1 pu, i.e.
capacitive positive).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..case.data import Case


@dataclass
class BusIndex:
    """Maps bus names to positions 0..n-1 (the order of ``case.buses``)."""

    names: list[str]

    def __post_init__(self) -> None:
        self.pos = {n: i for i, n in enumerate(self.names)}

    def __len__(self) -> int:
        return len(self.names)

    def __getitem__(self, name: str) -> int:
        return self.pos[str(name)]


def branch_admittances(case: Case, only_in_service: bool = True):
    """Return (from index, to index, Yff, Yft, Ytf, Ytt) arrays of the case's branches."""
    idx = BusIndex([b.name for b in case.buses])
    brs = [b for b in case.branches if b.status or not only_in_service]
    f = np.array([idx[b.from_bus] for b in brs], dtype=int)
    t = np.array([idx[b.to_bus] for b in brs], dtype=int)
    z = np.array([complex(b.r, b.x) for b in brs], dtype=complex)
    ys = 1.0 / z if len(brs) else np.zeros(0, complex)
    bc = np.array([b.b for b in brs], dtype=float)
    tap = np.array([b.tap * np.exp(1j * np.deg2rad(b.shift)) for b in brs], dtype=complex)
    yff = (ys + 0.5j * bc) / (tap * np.conj(tap))
    yft = -ys / np.conj(tap)
    ytf = -ys / tap
    ytt = ys + 0.5j * bc
    return f, t, yff, yft, ytf, ytt


def shunt_admittance(case: Case) -> np.ndarray:
    """Diagonal admittance per bus from fixed shunts, in pu."""
    idx = BusIndex([b.name for b in case.buses])
    y = np.zeros(len(idx), dtype=complex)
    for sh in case.shunts:
        if sh.status:
            y[idx[sh.bus]] += complex(sh.g_mw, sh.b_mvar) / case.base_mva
    return y


def build_ybus(case: Case, extra_shunt: np.ndarray | None = None) -> sp.csr_matrix:
    """The complex bus admittance matrix (sparse CSR, pu on ``case.base_mva``)."""
    n = len(case.buses)
    f, t, yff, yft, ytf, ytt = branch_admittances(case)
    rows = np.concatenate([f, f, t, t, np.arange(n)])
    cols = np.concatenate([f, t, f, t, np.arange(n)])
    ysh = shunt_admittance(case)
    if extra_shunt is not None:
        ysh = ysh + extra_shunt
    vals = np.concatenate([yff, yft, ytf, ytt, ysh])
    return sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
