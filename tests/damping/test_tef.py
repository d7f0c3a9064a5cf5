"""The energy-function damping controller on the SMIB with an ideal series injector, where its
derivation is exact: measured dW/dt against the predicted rate, eigenvalues against gain,
matrix pencil against eigenvalues."""

from __future__ import annotations

import numpy as np
import pytest
from cases import smib_series

from vscdyn.analysis.eig import eigenanalysis
from vscdyn.analysis.energy import system_energy
from vscdyn.analysis.modes import dominant_mode, matrix_pencil
from vscdyn.sim.events import SetpointStep
from vscdyn.sim.simulate import simulate

T0, T1 = 0.2, 0.3


def pulse(d: float) -> list[SetpointStep]:
    return [SetpointStep("gen.G.tm0", T0, delta=d), SetpointStep("gen.G.tm0", T1, delta=-d)]


def em_mode(built) -> dict:
    modes = eigenanalysis(built.system, built.z0).electromechanical(0.5, 3.0)
    assert len(modes) == 1
    return modes[0]


@pytest.mark.parametrize("mesh, k_q", [(False, 0.0), (True, 2.0)])
def test_measured_energy_rate_equals_the_derivation(mesh, k_q):
    """dW/dt from the energy function (numerical derivative of W(t)) equals eq. (2) of
    vscdyn.models.damping.tef, ``-dP_L d(theta_i - theta_j)/dt + dQ_L d(ln V_j)/dt``,
    evaluated from the controller's outputs and the bus voltages; the energy falls. With
    ``mesh`` node j's voltage swings and the Q channel does part of the work."""
    built = smib_series("TEF", mesh=mesh, K_p=0.15, K_q=k_q, T_w=0.05, T_v=0.05)
    res = simulate(built, 1.6, pulse(0.5), dt=0.005, tol=1e-10)
    e = system_energy(res)
    m = res.t > T1 + 1e-9
    t, w = res.t[m], e.w[m]
    th = np.unwrap(res["bus.2.angle"][m]) - np.unwrap(res["bus.3.angle"][m])
    lv = np.log(res["bus.3.v"][m])
    dp, dq = res["tef.D1.p_out"][m], res["tef.D1.q_out"][m]
    assert np.allclose(res["sinj.S1.p_aux"][m], dp) and np.allclose(res["sinj.S1.q_aux"][m], dq)
    rate_q = dq * np.gradient(lv, t)
    pred = -dp * np.gradient(th, t) + rate_q
    meas = np.gradient(w, t)
    scale = np.max(np.abs(pred))
    assert scale > 0.02  # the controller does real work (0.11 pu, 0.04 pu with the mesh)
    if k_q:
        assert np.max(np.abs(rate_q)) > 0.05 * scale  # and the Q channel takes part (13 %)
    # interior points (np.gradient is first order at the ends): 4e-4 measured at 5 ms,
    # 1.6e-3 at 10 ms (second order)
    err = np.abs(meas - pred)[2:-2] / scale
    assert err.max() < 2e-3
    assert w[-1] < 0.8 * w[0]  # 0.25 and 0.64 measured


def test_without_controller_the_injector_does_no_work():
    """Constant series injection: W (with the injector's constant-power terms) is constant."""
    built = smib_series(None)
    res = simulate(built, 1.6, pulse(0.5), dt=0.01, tol=1e-10)
    e = system_energy(res)
    m = res.t > T1 + 1e-9
    assert np.ptp(e.w_kin[m]) > 0.3 * e.w[m].mean()
    assert np.ptp(e.w[m]) < 1e-3 * np.ptp(e.w_kin[m])


def test_operating_point_unchanged_by_the_controller():
    base, tef = smib_series(None), smib_series("TEF", K_p=0.3, K_q=0.5)
    for name in ("bus.1.vr", "bus.2.vr", "bus.3.vi", "gen.G.delta", "sinj.S1.p_aux"):
        assert tef.z0[tef.system.index[name]] == pytest.approx(
            base.z0[base.system.index[name]], abs=1e-12)


def test_electromechanical_damping_rises_with_gain_to_an_optimum():
    gains = [0.0, 0.05, 0.1, 0.15, 0.3, 1.0]
    zeta = np.array([em_mode(smib_series("TEF", K_p=k, T_w=0.05))["damping"] for k in gains])
    assert abs(zeta[0]) < 1e-4  # undamped without control (classical, D = 0)
    k = int(np.argmax(zeta))
    assert 0 < k < len(gains) - 1  # an interior optimum (0.15 measured: 0.082)
    assert np.all(np.diff(zeta[: k + 1]) > 0) and np.all(np.diff(zeta[k:]) < 0)
    assert zeta[k] > 0.05


def test_matrix_pencil_on_simulation_agrees_with_eigenvalues():
    """Time-domain damping (matrix pencil on the machine's power after a small pulse) against
    the eigenvalue of the linearised system: within 2 % (about 0.9 % measured)."""
    built = smib_series("TEF", K_p=0.15, T_w=0.05)
    lam = em_mode(built)
    res = simulate(built, 6.0, pulse(0.05), dt=0.01)
    m = res.t > 0.5
    mode = dominant_mode(matrix_pencil(res.t[m], res["gen.G.p"][m], detrend="difference"))
    assert mode.damping_ratio == pytest.approx(lam["damping"], rel=0.02)
    assert mode.freq_hz == pytest.approx(lam["freq_hz"], rel=0.02)


def test_shunt_channel_energy_rate_on_the_ideal_device():
    """TEFSH on the injector whose shunt side holds |V_2| = v_set + v_aux exactly (the premise of
    eq. 3 of vscdyn.models.damping.tef_shunt), beside TEF: dW/dt from the energy function
    equals eq. (2) with all three terms, the shunt term ``dQ_i d(ln V_i)/dt`` taking a real
    part, and equals the channel's own prediction ``dw_pred``. The slow reference and the leak
    are made inert (T_q, T_r = 1e6 s), so that dQ_i is measured against the pre-disturbance
    injection as in eq. (1). Measured: the shunt term up to 52 % of the rate, the error 6e-4
    of the rate's scale (52 % if the shunt term is left out), dw_pred within 3e-4."""
    built = smib_series("TEF", mesh=True, K_p=0.15, K_q=0.0, T_w=0.05,
                        shunt={"K_v": 3.0, "T_r": 1e6, "T_q": 1e6, "dv_max": 1.0})
    res = simulate(built, 1.6, pulse(0.5), dt=0.005, tol=1e-10)
    e = system_energy(res)
    m = res.t > T1 + 1e-9
    t, w = res.t[m], e.w[m]
    th = np.unwrap(res["bus.2.angle"][m]) - np.unwrap(res["bus.3.angle"][m])
    dp = res["tef.D1.p_out"][m]
    q = res["sinj.S1.q_inj"]
    dqi = (q - q[0])[m]
    rate_sh = dqi * np.gradient(np.log(res["bus.2.v"][m]), t)
    pred = -dp * np.gradient(th, t) + rate_sh
    meas = np.gradient(w, t)
    scale = np.max(np.abs(pred))
    assert np.max(np.abs(rate_sh)) > 0.05 * scale  # the shunt channel does part of the work
    assert np.all(rate_sh[2:-2] <= 1e-9 * scale)  # and it only ever takes energy out (eq. 3)
    err = np.abs(meas - pred)[2:-2] / scale
    assert err.max() < 2e-3
    # the channel's prediction from its own signals is the same term
    assert np.max(np.abs(res["tefsh.D2.dw_pred"][m] - rate_sh)[2:-2]) < 2e-3 * scale
