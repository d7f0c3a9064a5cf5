"""Bench ``sssc_smib``: an SSSC steering the power of one of two parallel paths from a machine
to an infinite bus.

Buses: ``1`` (machine G, classical with damping D = 8, PV 1.0 pu, 0.8 pu), ``2`` (sending end of
the SSSC), ``3`` (the SSSC's output node), ``4`` (infinite bus). Lines: 1-2 ``j0.05``, 3-4
``j0.4`` and the parallel path 1-4 ``j0.4`` (resistance 1% of the reactance). The SSSC
(``bus = 2``, ``to = 3``) holds the power into line 3-4 at ``P_ref`` with ``i_d`` and its DC
voltage with ``i_q``.

Steady state (solved here): unknowns the machine bus angle, the complex voltages of buses 2
and 3 and the series current; equations the machine's active power, the current balances of
buses 2 and 3, ``P_L = P_ref`` and the DC link's balance ``Re(V_dc u conj(i)) = V_dc*^2/R_dc``.

Scenarios: ``p_ref_step`` (``P_ref`` +0.05 pu at 0.05 s), ``sag`` (infinite bus 1.0 -> 0.9 pu
for 0.1 s).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.optimize import fsolve

from ..case.data import PQ, PV, SLACK, Branch, Bus, Case, DynRecord, Generator
from ..errors import PowerFlowError
from ..network.ybus import build_ybus
from ..sim.events import SetpointStep
from .base import Bench, pf_object

DEVICE: dict[str, Any] = {"model": "SSSC", "name": "C1", "bus": "2", "to": "3", "R": 0.0033,
                          "X": 0.10, "H_dc": 0.005, "R_dc": 100.0, "vdc_ref": 1.0,
                          "u_max": 1.0}
P_GEN, P_REF = 0.8, 0.45


def sssc_smib(p_ref: float = P_REF, **device: Any) -> Bench:
    """The bench; ``p_ref`` is the scheduled power of the SSSC's path (pu)."""
    dev = dict(DEVICE, **device)
    case = Case("sssc_smib", base_mva=100.0, freq_hz=60.0,
                buses=[Bus("1", PV), Bus("2", PQ), Bus("3", PQ), Bus("4", SLACK)],
                generators=[Generator("G", "1", p_mw=P_GEN * 100, x_source=0.3),
                            Generator("INF", "4")],
                branches=[Branch("L12", "1", "2", r=0.0005, x=0.05),
                          Branch("L34", "3", "4", r=0.004, x=0.4),
                          Branch("L14", "1", "4", r=0.004, x=0.4)],
                dynamics=[DynRecord("GENCLS", "G", {"H": 3.5, "D": 8.0, "xd1": 0.3}),
                          DynRecord("INFBUS", "INF", {})],
                devices=[dev], description="SSSC in one of two parallel paths of a SMIB")
    case.validate()
    V, s_gen, i_s = _steady_state(case, dev, p_ref)
    s_line = V[2] * np.conj(i_s)
    dev["p0"], dev["q0"] = float(s_line.real), float(s_line.imag)
    ev = {"p_ref_step": [SetpointStep("sssc.C1.p_ref", 0.05, delta=0.05)],
          "sag": [SetpointStep("gen.INF.v0", 0.05, value=0.9),
                  SetpointStep("gen.INF.v0", 0.15, value=1.0)]}
    return Bench("sssc_smib", case, pf_object(V, s_gen, case.base_mva), "sssc.C1", ev,
                 rated={"i": 1.0, "vdc": float(dev["vdc_ref"])},
                 scenario_tf={"p_ref_step": 0.6, "sag": 0.6}, description=case.description)


def _steady_state(case: Case, dev: dict[str, Any], p_ref: float):
    Y = build_ybus(case).toarray()
    R, X = float(dev["R"]), float(dev["X"])
    vdc, R_dc = float(dev["vdc_ref"]), float(dev["R_dc"])
    i_ext = float(dev.get("i_ext", 0.0))

    def unpack(x):
        V = np.array([np.exp(1j * x[0]), x[1] + 1j * x[2], x[3] + 1j * x[4], 1.0 + 0j])
        return V, x[5] + 1j * x[6]

    def mismatch(x):
        V, i = unpack(x)
        I = Y @ V
        S1 = V[0] * np.conj(I[0])
        vc = V[1] - V[2] - (R + 1j * X) * i
        return [S1.real - P_GEN, (I[1] + i).real, (I[1] + i).imag, (I[2] - i).real,
                (I[2] - i).imag, (V[2] * np.conj(i)).real - p_ref,
                (vc * np.conj(i)).real - vdc * (vdc / R_dc - i_ext)]

    x0 = [0.3, 1.0, 0.1, 1.0, 0.05, p_ref, 0.0]
    x, _info, ok, msg = fsolve(mismatch, x0, full_output=True, xtol=1e-13)
    if ok != 1 or np.max(np.abs(mismatch(x))) > 1e-10:
        raise PowerFlowError(f"sssc_smib: steady state not found ({msg})")
    V, i = unpack(x)
    S = V * np.conj(Y @ V)
    return V, {"G": complex(S[0]), "INF": complex(S[3])}, i
