"""A lossless single machine - infinite bus case with its power flow solved in closed form.

Machine (GENCLS) at bus 1 behind x'd, line x_l to the infinite bus 2 (1.0 pu, 0 deg). The
generator holds |V1| = 1 and delivers P; the exact power flow is ``sin(theta) = P x_l``.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from vscdyn.case.data import PV, SLACK, Branch, Bus, Case, DynRecord, Generator

P, XL, XD1, H = 0.8, 0.5, 0.3, 3.0


def smib_case(D: float = 0.0, p: float = P) -> tuple[Case, SimpleNamespace]:
    c = Case("smib_test", buses=[Bus("1", PV), Bus("2", SLACK)],
             generators=[Generator("G", "1", p_mw=100 * p, mbase=100, x_source=XD1),
                         Generator("INF", "2")],
             branches=[Branch("L", "1", "2", r=0.0, x=XL)],
             dynamics=[DynRecord("GENCLS", "G", {"H": H, "D": D}), DynRecord("INFBUS", "INF")])
    c.validate()
    th = np.arcsin(p * XL)
    V = np.array([np.exp(1j * th), 1.0 + 0j])
    current = (V[0] - V[1]) / (1j * XL)
    s1 = V[0] * np.conj(current)
    s2 = -V[1] * np.conj(current)
    pf = SimpleNamespace(V=V, p_mw={"G": 100 * s1.real, "INF": 100 * s2.real},
                         q_mvar={"G": 100 * s1.imag, "INF": 100 * s2.imag})
    return c, pf


def internal_emf(p: float = P) -> tuple[float, float]:
    """|E'| and delta0 of the machine (closed form)."""
    c, pf = smib_case(p=p)
    i = np.conj(complex(pf.p_mw["G"], pf.q_mvar["G"]) / 100 / pf.V[0])
    e = pf.V[0] + 1j * XD1 * i
    return abs(e), float(np.angle(e))
