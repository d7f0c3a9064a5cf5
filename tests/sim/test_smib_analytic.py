"""The engine against closed-form answers on the classical SMIB."""

from __future__ import annotations

import numpy as np
import pytest
from sim.smib_fixture import XD1, XL, H, internal_emf, smib_case

from vscdyn.analysis.eig import eigenanalysis
from vscdyn.sim import Fault, SetpointStep, simulate
from vscdyn.sim.build import build, make_models
from vscdyn.sim.simulate import LossOfSynchronism

W_B = 2 * np.pi * 60


def built(D=0.0):
    c, pf = smib_case(D=D)
    return build(c, pf, make_models(c))


def natural_frequency() -> float:
    E, d0 = internal_emf()
    ks = E * 1.0 * np.cos(d0) / (XD1 + XL)  # synchronising power coefficient
    return np.sqrt(W_B * ks / (2 * H)) / (2 * np.pi)


def test_initial_point_is_equilibrium():
    b = built()
    F = b.system.residual(b.z0, 0.0)
    assert np.max(np.abs(F)) < 1e-12
    E, d0 = internal_emf()
    assert b.z0[b.system.index["gen.G.delta"]] == pytest.approx(d0, abs=1e-12)


def test_eigenvalues_match_closed_form():
    b = built()
    er = eigenanalysis(b.system, b.z0)
    osc = er.electromechanical()
    assert len(osc) == 1
    assert osc[0]["real"] == pytest.approx(0.0, abs=1e-5)
    assert osc[0]["freq_hz"] == pytest.approx(natural_frequency(), rel=1e-5)
    # participation: rotor angle and speed share the mode equally
    part = osc[0]["participation"]
    assert part["gen.G.delta"] == pytest.approx(0.5, abs=1e-6)


def test_small_oscillation_frequency_in_time_domain():
    b = built()
    res = simulate(b, 6.0, [SetpointStep("gen.G.tm0", t=0.0, delta=0.005)], dt=0.002)
    d = res["gen.G.delta"] - np.mean(res["gen.G.delta"])
    t = res.t
    s = np.sign(d)
    up = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
    # linear interpolation of upward zero crossings
    tc = t[up] - d[up] * (t[up + 1] - t[up]) / (d[up + 1] - d[up])
    f = (len(tc) - 1) / (tc[-1] - tc[0])
    # the mean over a finite record of a non-sinusoidal (nonlinear) swing is not exactly the
    # centre; 0.2 % covers the small-amplitude nonlinearity at 0.005 pu torque step
    assert f == pytest.approx(natural_frequency(), rel=2e-3)


def test_energy_is_conserved_without_damping():
    """Lossless classical SMIB: kinetic + potential energy is constant after clearing."""
    b = built()
    res = simulate(b, 4.0, [Fault("1", 0.2, 0.3)], dt=0.002)
    E, _ = internal_emf()
    pm = res["gen.G.tm"][0]
    d = res["gen.G.delta"]
    w = res["gen.G.omega"]
    after = res.t > 0.3
    # transient energy: H*w_b*(w-1)^2 - pm*delta - E*V/X*cos(delta), per unit energy*w_b
    V = H * W_B * (w - 1) ** 2 - pm * d - E * 1.0 / (XD1 + XL) * np.cos(d)
    Va = V[after]
    assert np.ptp(Va) < 2e-4 * np.max(np.abs(Va))


def equal_area_cct() -> float:
    """Solid three-phase fault at the machine terminal (P_e = 0 while on), cleared without a
    line trip. Equal areas: ``pm (dc - d0) = int_dc^dmax (pmax sin d - pm) dd`` with
    ``dmax = pi - d0`` gives ``cos dc = (pm/pmax)(dmax - d0) + cos dmax``; on the fault the
    rotor accelerates uniformly, ``t_c = sqrt(4 H (dc - d0) / (w_b pm))``."""
    E, d0 = internal_emf()
    pmax = E / (XD1 + XL)
    pm = pmax * np.sin(d0)
    dmax = np.pi - d0
    dc = np.arccos(pm / pmax * (dmax - d0) + np.cos(dmax))
    return float(np.sqrt(4 * H * (dc - d0) / (W_B * pm)))


def test_critical_clearing_time_equal_area():
    from vscdyn.analysis.stability import bus_fault_cct

    c, pf = smib_case()
    b = build(c, pf, make_models(c))
    # the fault reactance 1e-9 pu makes the terminal voltage zero to 1e-9 (P_e = 0 while on)
    r = _cct(b)
    assert abs(r - equal_area_cct()) < 1e-3, (r, equal_area_cct())
    assert bus_fault_cct  # the public routine is exercised by test_cct_public_routine


def _cct(b, tol=2.5e-4, dt=0.001):
    from vscdyn.analysis.stability import bus_fault_cct

    r = bus_fault_cct(b, "1", tol=tol, t_min=0.1, t_max=0.4, dt=dt, t_post=2.0, x_fault=1e-9)
    return r.midpoint


def test_cct_public_routine():
    from vscdyn.analysis.stability import bus_fault_cct

    c, pf = smib_case()
    b = build(c, pf, make_models(c))
    r = bus_fault_cct(b, "1", tol=2e-3, t_max=0.6, dt=0.002, t_post=2.0, x_fault=1e-9)
    assert abs(r.cct_s - equal_area_cct()) < 3e-3
    assert r.bracket[0] <= r.cct_s <= r.bracket[1]


def test_loss_of_synchronism_is_reported():
    b = built()
    with pytest.warns(LossOfSynchronism, match="machine G"):
        res = simulate(b, 5.0, [Fault("1", 0.1, 0.6)], dt=0.005)
    assert res.status == "loss_of_synchronism"
    assert "machine G" in res.message and "t = " in res.message
    assert res.t[-1] < 5.0  # stopped early, results so far kept
    assert len(res["gen.G.delta"]) == len(res.t)


def test_adaptive_steps_follow_a_fine_fixed_step_run():
    """Adaptive TR-BDF2 (error estimate of Hosea & Shampine) against a fixed 0.5 ms run."""
    b = built(D=2.0)
    ev = [Fault("1", 0.2, 0.3)]
    fine = simulate(b, 5.0, ev, dt=0.0005)
    ad = simulate(b, 5.0, ev, dt=0.002, adaptive=True, rtol=1e-5, atol=1e-6, dt_max=0.05)
    d_ad = np.interp(fine.t, ad.t, ad["gen.G.delta"])
    err = np.max(np.abs(d_ad - fine["gen.G.delta"]))
    # local error control: the global error is that of a fixed step of about 5 ms (0.1 deg
    # measured), plus the linear interpolation of the coarse output
    assert np.rad2deg(err) < 0.25
    tighter = simulate(b, 5.0, ev, dt=0.002, adaptive=True, rtol=1e-6, atol=1e-7, dt_max=0.05)
    err2 = np.max(np.abs(np.interp(fine.t, tighter.t, tighter["gen.G.delta"])
                         - fine["gen.G.delta"]))
    assert err2 < err / 2  # the error follows the tolerance
    # far fewer steps than the fixed run; each event restarts with dt, then the step grows
    assert ad.stats["steps"] < fine.stats["steps"] / 5
    h = np.diff(ad.t)
    after = np.flatnonzero(ad.t[:-1] >= 0.3 - 1e-12)
    first = after[h[after] > 0][0]
    assert h[first] == pytest.approx(0.002)
    assert h.max() > 3 * 0.002


def test_eigenvalue_predicts_the_simulated_mode():
    """The damped mode from the Jacobian equals the one matrix pencil finds in a small-disturbance
    simulation of the same case (within 2 % in frequency and damping ratio)."""
    from vscdyn.analysis.modes import dominant_mode, matrix_pencil

    b = built(D=4.0)
    lam = [m for m in eigenanalysis(b.system, b.z0).electromechanical()][0]
    res = simulate(b, 8.0, [SetpointStep("gen.G.tm0", t=0.5, delta=0.01)], dt=0.002)
    sel = res.t > 0.6
    m = dominant_mode(matrix_pencil(res.t[sel], res["gen.G.delta"][sel]))
    assert m.freq_hz == pytest.approx(lam["freq_hz"], rel=0.02)
    assert m.damping_ratio == pytest.approx(lam["damping"], rel=0.02)


def test_outputs_use_the_parameters_in_force():
    """A generator trip sets status = 0: its power output is zero after the trip only."""
    from vscdyn.sim import GeneratorTrip

    b = built(D=2.0)
    res = simulate(b, 1.0, [GeneratorTrip("G", t=0.5)], dt=0.01)
    p = res["gen.G.p"]
    assert p[0] == pytest.approx(80.0, rel=1e-9)  # 0.8 pu on 100 MVA before the trip
    assert np.all(np.abs(p[res.t > 0.5 + 1e-9]) < 1e-9)  # the event time appears twice
    assert np.all(np.abs(p[res.t < 0.5 - 1e-9] - 80.0) < 1e-6)
