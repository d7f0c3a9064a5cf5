"""ZIP load device: equilibrium, Jacobian, and its power against the closed-form ZIP law.

On the island case (generator at bus 1, load at bus 2) the load is re-modelled as 40 %
constant current and 30 % constant power (P), 100 % constant power (Q). A resistive shunt
switched on at bus 2 lowers the voltage; at any instant the load's consumption must equal the
ZIP law evaluated at the simulated voltage, computed here independently from the network
side: the current the bus draws through the remaining admittance plus what the device draws.
"""

from __future__ import annotations

import numpy as np
import pytest

from models.smib import island
from models.test_model_equations import central_jacobian
from vscdyn.case.data import PQ, SLACK, Branch, Bus, Case, DynRecord, Generator, Load
from vscdyn.errors import CaseError
from vscdyn.network.powerflow import power_flow
from vscdyn.sim import Fault, simulate
from vscdyn.sim.build import build, make_models

P0, Q0 = 120.0, 24.0


def zip_island(ip=0.4, iq=0.0, pp=0.3, pq=1.0):
    c = Case("zip", buses=[Bus("1", SLACK, v=1.0), Bus("2", PQ)],
             generators=[Generator("G", "1", v_set=1.0, mbase=200.0, x_source=0.25)],
             loads=[Load("LD", "2", p_mw=P0, q_mvar=Q0)],
             branches=[Branch("L", "1", "2", r=0.005, x=0.05)],
             dynamics=[DynRecord("GENCLS", "G", {"H": 4.0, "D": 1.0})])
    c.validate()
    pf = power_flow(c)
    v0 = abs(pf.V[1])
    c.dynamics.append(DynRecord("ZIP", "LD", {"_attrs": {"bus": "2"}, "p_mw": P0, "q_mvar": Q0,
                                              "ip": ip, "iq": iq, "pp": pp, "pq": pq}))
    return build(c, pf, make_models(c)), v0


def test_equilibrium_and_jacobian():
    b, _ = zip_island()
    F = b.system.residual(b.z0, 0.0)
    assert np.max(np.abs(F)) < 1e-8
    z = b.z0 + 1e-3 * np.random.default_rng(2).standard_normal(len(b.z0))
    J = b.system.jacobian(z, 0.0).toarray()
    Jc = central_jacobian(b.system, z)
    assert np.max(np.abs(J - Jc) / np.maximum(1.0, np.abs(Jc))) < 1e-5


def law(v, v0, frac_z, frac_i, frac_p, s0, v_low=0.7):
    """ZIP consumption (same units as s0) at voltage v, fall-back below v_low."""
    if v >= v_low:
        return s0 * (frac_z * (v / v0) ** 2 + frac_i * v / v0 + frac_p)
    return s0 * (frac_z * (v / v0) ** 2 + frac_i * (v_low / v0) * (v / v_low) ** 2
                 + frac_p * (v / v_low) ** 2)


@pytest.mark.parametrize("r_fault, expect_low", [(2.0, False), (0.15, True)])
def test_load_power_follows_the_zip_law(r_fault, expect_low):
    b, v0 = zip_island()
    res = simulate(b, 1.5, [Fault("2", 0.5, 1.0, r=r_fault, x=0.0)], dt=0.005)
    sysm = b.system
    k = int(np.argmin(np.abs(res.t - 0.9)))  # during the disturbance
    vc = res["bus.2.vr"][k] + 1j * res["bus.2.vi"][k]
    v = abs(vc)
    assert (v < 0.7) == expect_low
    assert v < v0 - 0.01
    # network side: power drawn at bus 2 through the load admittance kept in Y (the whole
    # load at V0) minus what the device gives back (its injection), in MW / Mvar
    y0 = np.conj(complex(P0, Q0)) / 100.0 / v0**2
    zip_blk = next(blk for blk in sysm.blocks if blk.model.name == "ZIP")
    u = res.Z[k, zip_blk.gidx]
    from vscdyn.models.base import VarView
    inj = zip_blk.model.residual(VarView(u, zip_blk.pos), 0.0)
    i_dev = complex(inj["vr"][0], inj["vi"][0])
    s_net = (vc * np.conj(y0 * vc - i_dev)) * 100.0
    p_law = law(v, v0, 0.3, 0.4, 0.3, P0)
    q_law = law(v, v0, 0.0, 0.0, 1.0, Q0)
    assert s_net.real == pytest.approx(p_law, rel=1e-9)
    assert s_net.imag == pytest.approx(q_law, rel=1e-9)
    assert res["load.LD.p"][k] == pytest.approx(law(v, v0, 0.0, 0.4, 0.3, P0), rel=1e-9)


def test_constant_power_load_draws_more_current_at_low_voltage_than_impedance():
    """Physical direction: at a sag (above 0.7 pu) a constant-power load keeps its MW, a
    constant-impedance one loses them, so the generator supplies more with the ZIP device."""
    b_z = island(machine="GENCLS")
    b_p, _ = zip_island(ip=0.0, iq=0.0, pp=1.0, pq=1.0)
    ev = [Fault("2", 0.5, None, r=2.0, x=0.0)]
    r_z = simulate(b_z, 0.8, ev, dt=0.005)
    r_p = simulate(b_p, 0.8, ev, dt=0.005)
    assert r_p["gen.G.p"][-1] > r_z["gen.G.p"][-1]


def test_fractions_above_one_are_refused():
    with pytest.raises(CaseError, match="ZIP LD: fractions ip \\+ pp exceed 1"):
        zip_island(ip=0.8, pp=0.3)
