"""The shunt channel of the energy-function damping (TEFSH) in paper3m: its measurement, and
what it does to the shunt term ``dQ_i d(ln V_i)/dt`` of the energy rate (eq. 2 of
vscdyn.models.damping.tef)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from vscdyn.paper import damping as D


def test_q0_is_the_upfcs_injection_seen_by_the_network():
    """The channel's reference Q_i0 (from the UPFC's branch currents) equals the reactive
    power the network takes at bus 9, computed from Y V (no other device is at bus 9)."""
    b = D.build_damping_scenario("ef_tef", "detailed")
    s, z = b.system, b.z0
    V = z[s.vr_idx] + 1j * z[s.vi_idx]
    k9 = [bus.name for bus in b.case.buses].index("9")
    s_net = V[k9] * np.conj((s.Y @ V)[k9])  # power injected into the network at bus 9
    q0 = [blk.model for blk in s.blocks if blk.model.name == "TEFSH"][0].p.q0[0]
    assert q0 == pytest.approx(s_net.imag, abs=1e-8)
    assert z[s.index["upfc.U1.v_aux"]] == 0.0


def _shunt_term(name: str, tf: float) -> float:
    """Integral of dQ_i d(ln V_i)/dt at bus 9 from 0.15 s after clearing to ``tf``."""
    res, _ = D.run_damping_scenario(name, "detailed", tf=tf)
    t = res.t
    keep = np.concatenate([np.diff(t) > 0, [True]])  # event instants are stored twice
    t = t[keep]

    def g(k):
        return res[k][keep]

    V = g("bus.9.vr") + 1j * g("bus.9.vi")
    current = -((g("upfc.U1.ishr") + g("upfc.U1.isr")) + 1j * (g("upfc.U1.ishi")
                                                               + g("upfc.U1.isi")))
    q = (V * np.conj(current)).imag
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nu = np.gradient(np.log(np.abs(V)), t)
    m = t > 1.3
    y, tt = (q - q[0])[m] * nu[m], t[m]
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(tt)))


def test_the_shunt_channel_makes_the_shunt_term_remove_energy():
    """Without the channel (series TEF only) the UPFC's voltage control adds energy through the
    shunt term (+0.017 pu over 1.3-8 s, measured); with it the term removes energy (-0.027).
    Less than eq. (3)'s ideal -0.12: the voltage loop tracks V_ref + v_aux with a lag and the
    offset sits at its limit early on (the derivation's assumptions, in its docstring)."""
    with_ch, without = _shunt_term("ef_tef", 8.0), _shunt_term("ef_tef_series", 8.0)
    assert without > 0
    assert with_ch < 0
