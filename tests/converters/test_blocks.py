"""Unit tests of the converter's building blocks against closed forms.

- the inner controllers' realizable reference inverts their law exactly (anti-windup must equal
  the reference whenever the limit is not active);
- the outer PI's back-calculation equilibrium;
- the SRF-PLL's linearisation (characteristic polynomial s^2 + w_b kp s + w_b ki);
- the PWM mapping: exact on-fractions, and the cycle average of the switching vector equals
  the d-q switching function (pwm module docstring).
"""

from __future__ import annotations

import numpy as np
import pytest

from vscdyn.control.inner import (
    EnergyFunctionController,
    PICurrentController,
    added_resistance,
    pll_gains,
    srf_pll,
)
from vscdyn.control.outer import pi_rate, pi_reference
from vscdyn.switched.pwm import (
    abc_from_vector,
    carrier,
    modulating,
    on_fraction,
    space_vector,
    switching_vector,
)

RNG = np.random.default_rng(7)
N = 50


def _random_operating_points():
    e = 1.0 + 0.1 * RNG.standard_normal(N) + 0.05j * RNG.standard_normal(N)
    i = RNG.standard_normal(N) + 1j * RNG.standard_normal(N)
    i_ref = RNG.standard_normal(N) + 1j * RNG.standard_normal(N)
    vdc = 1.0 + 0.2 * RNG.random(N)
    vdc_ref = 1.0 + 0.2 * RNG.random(N)
    R = 0.001 + 0.01 * RNG.random(N)
    X = 0.05 + 0.2 * RNG.random(N)
    w = 1.0 + 0.02 * RNG.standard_normal(N)
    return e, i, i_ref, vdc, vdc_ref, R, X, w


@pytest.mark.parametrize("dc_voltage", ["reference", "measured"])
@pytest.mark.parametrize("r", [(0.0, 0.0), (0.3, 0.3), (0.1, 0.7)])
def test_ef_realizable_inverts_the_law(dc_voltage, r):
    e, i, i_ref, vdc, vdc_ref, R, X, w = _random_operating_points()
    c = EnergyFunctionController(r[0], r[1], dc_voltage)
    u, _ = c.modulation(e, i, i_ref, vdc, vdc_ref, R, X, w, {})
    ia, _ = c.realizable(u, e, i, vdc, vdc_ref, R, X, w, {})
    np.testing.assert_allclose(ia, i_ref, rtol=0, atol=1e-12)


def test_pi_realizable_inverts_the_law():
    e, i, i_ref, vdc, vdc_ref, R, X, w = _random_operating_points()
    c = PICurrentController(0.2 * X, 200 * R)
    x = {"xi_d": RNG.standard_normal(N), "xi_q": RNG.standard_normal(N)}
    u, d = c.modulation(e, i, i_ref, vdc, vdc_ref, R, X, w, x)
    ia, da = c.realizable(u, e, i, vdc, vdc_ref, R, X, w, x)
    np.testing.assert_allclose(ia, i_ref, atol=1e-12)
    np.testing.assert_allclose(da["xi_d"], d["xi_d"], atol=1e-10)


def test_ef_law_is_eq15():
    """u_d = -(1/x3*)[R x1* - w L x2* + r1 (x1* - x1) - E], u_q likewise (paper eq. 15)."""
    E, R, X, w, r1, r2 = 1.02, 0.005, 0.15, 1.0, 0.3, 0.2
    x1, x2, x1s, x2s, x3s = 0.4, -0.2, 0.5, 0.1, 1.1
    c = EnergyFunctionController(r1, r2, "reference")
    u, _ = c.modulation(np.array([E + 0j]), np.array([x1 + 1j * x2]), np.array([x1s + 1j * x2s]),
                        np.array([0.9]), np.array([x3s]), R, X, w, {})
    ud = -1 / x3s * (R * x1s - w * X * x2s + r1 * (x1s - x1) - E)
    uq = -1 / x3s * (R * x2s + w * X * x1s + r2 * (x2s - x2))
    assert u[0].real == pytest.approx(ud, abs=1e-15)
    assert u[0].imag == pytest.approx(uq, abs=1e-15)


def test_added_resistance_bases():
    assert added_resistance(0.35, 0.005, "branch") == pytest.approx(0.00175)
    assert added_resistance(0.35, 0.005, "base") == pytest.approx(0.35)
    with pytest.raises(ValueError):
        added_resistance(0.35, 0.005, "nominal")


def test_outer_pi_back_calculation_equilibrium():
    """Saturated, x' = 0 where x settles with y_un - y = Ki err / K_aw (back-calculation)."""
    err, kp, ki, kaw, imax = 0.1, 0.5, 20.0, 100.0, 1.0
    x = np.array([1.5])
    for _ in range(20000):  # forward Euler to the integrator's own equilibrium
        y_un, y = pi_reference(err, x, 1.0, kp, imax)
        x = x + 1e-4 * pi_rate(err, 1.0, ki, kaw, y_un, y)
    y_un, y = pi_reference(err, x, 1.0, kp, imax)
    assert y[0] == imax
    assert y_un[0] - y[0] == pytest.approx(ki * err / kaw, rel=1e-6)


def test_srf_pll_linearisation():
    """d(theta_err)/dt from the block, linearised: A = [[-w_b kp, w_b], [-ki, 0]] acting on
    (angle error, dw); its characteristic polynomial is s^2 + w_b kp s + w_b ki."""
    w_b = 2 * np.pi * 60
    kp, ki = pll_gains(w_b, 20.0, 0.7)
    h = 1e-7
    J = np.zeros((2, 2))
    for k in range(2):
        x = np.zeros(2)
        x[k] = h
        _w, dth, ddw = srf_pll(np.array([1.0 + 0j]), np.array([x[0]]), np.array([x[1]]), kp, ki,
                               w_b)
        J[:, k] = [dth[0] / h, ddw[0] / h]
    lam = np.sort_complex(np.linalg.eigvals(J))
    wn = 2 * np.pi * 20
    expect = np.sort_complex(np.roots([1, 2 * 0.7 * wn, wn**2]))
    np.testing.assert_allclose(lam, expect, rtol=1e-5)


def test_on_fraction_matches_fine_sampling():
    m = RNG.uniform(-1.2, 1.2, 200)
    c0 = RNG.uniform(-1, 1, 200)
    c1 = c0 + RNG.choice([-1, 1], 200) * RNG.uniform(0.01, 0.3, 200)
    tau = (np.arange(20000) + 0.5) / 20000
    brute = np.mean(m[:, None] > c0[:, None] + (c1 - c0)[:, None] * tau[None, :], axis=1)
    np.testing.assert_allclose(on_fraction(m, c0, c1), brute, atol=1e-4)


def test_switching_vector_cycle_average_is_u_dq():
    """With leg duty d_k = (1 + m_k)/2 the mean switching vector is u_net exp(j w_b t); over
    a carrier period the natural-sampling pulses give the same to O((w_b/w_sw)^2)."""
    w_b, f_sw = 2 * np.pi * 60, 5000.0
    u_net = 0.8 * np.exp(0.3j)
    t0 = 0.0123
    d = 0.5 * (1 + modulating(u_net, np.array([t0]), w_b))
    assert switching_vector(d)[0] == pytest.approx(u_net * np.exp(1j * w_b * t0), abs=1e-14)
    n = 4000
    t = t0 + (np.arange(n) + 0.5) / (n * f_sw)
    legs = (modulating(u_net, t, w_b) > carrier(t, f_sw)[None, :]).astype(float)
    mean = switching_vector(legs).mean()
    tm = t0 + 0.5 / f_sw
    assert abs(mean - u_net * np.exp(1j * w_b * tm)) < 2e-3
    x = 0.3 - 0.7j
    np.testing.assert_allclose(space_vector(abc_from_vector(np.array([x]))), [x], atol=1e-15)
