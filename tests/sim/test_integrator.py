"""Integrator tier: exact solutions, order of accuracy by step halving, L-stability, cost."""

from __future__ import annotations

import numpy as np
import pytest

from vscdyn.models.base import Model, Param
from vscdyn.sim.integrator import INTEGRATORS
from vscdyn.sim.system import System


class Oscillator(Model):
    """x1' = x2, x2' = -w^2 y - 2 z w x2, 0 = y - x1 (an index-1 DAE with exact solution)."""

    name = "TESTOSC"
    kind = "osc"
    states = ("x1", "x2")
    algebs = ("y",)
    params = (Param("w", 2.0), Param("z", 0.1))

    def residual(self, v, t):
        p = self.p
        return {"x1": v.x2, "x2": -p.w**2 * v.y - 2 * p.z * p.w * v.x2, "y": v.y - v.x1}


class Stiff(Model):
    """x' = -k (x - cos t) with k = 1e4: a fast mode on a slow forced solution."""

    name = "TESTSTIFF"
    kind = "stiff"
    states = ("x",)
    params = (Param("k", 1e4),)

    def residual(self, v, t):
        return {"x": -self.p.k * (v.x - np.cos(t))}


def exact(t, w=2.0, z=0.1):
    wd = w * np.sqrt(1 - z**2)
    return np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t))


def run(model, z0, h, tf, method):
    sysm = System([], [model], 100.0, 60.0)
    integ = INTEGRATORS[method]()
    z = np.array(z0, dtype=float)
    t = 0.0
    n = int(round(tf / h))
    for _ in range(n):
        z = integ.step(sysm, t, z, h)
        t += h
    return z, integ


@pytest.mark.parametrize("method,order", [("trbdf2", 2), ("be", 1)])
def test_order_by_step_halving(method, order):
    errs = []
    for h in (0.04, 0.02, 0.01, 0.005):
        z, _ = run(Oscillator(["a"], [{}]), [1.0, 0.0, 1.0], h, 2.0, method)
        errs.append(abs(z[0] - exact(2.0)))
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    observed = np.log2(ratios)
    assert np.all(np.abs(observed - order) < 0.15), observed


def test_algebraic_variable_is_consistent_at_every_step():
    z, _ = run(Oscillator(["a"], [{}]), [1.0, 0.0, 1.0], 0.01, 1.0, "trbdf2")
    assert z[2] == pytest.approx(z[0], abs=1e-9)


def trbdf2_amplification(zh: float) -> float:
    """R(z) of TR-BDF2 for x' = lambda x, z = h lambda, from its two stage formulas."""
    g = 2 - np.sqrt(2)
    rg = (1 + g * zh / 2) / (1 - g * zh / 2)
    c1 = 1 / (g * (2 - g))
    c0 = (1 - g) ** 2 * c1
    return (c1 * rg - c0) / (1 - g / 2 * zh)


def test_l_stability_damps_fast_mode():
    """h*k = 100: one step multiplies the fast mode by R(-100) (|R| -> 0 as hk -> inf, L-stable);
    the trapezoidal rule would multiply it by (1 - 50)/(1 + 50) ~ -0.96 and leave it ringing."""
    h, k = 0.01, 1e4
    sysm_model = Stiff(["s"], [{}])
    sysm_model.residual = lambda v, t: {"x": -k * v.x}  # homogeneous: x(t) = x0 exp(-k t)
    z, _ = run(sysm_model, [1.0], h, h, "trbdf2")
    assert z[0] == pytest.approx(trbdf2_amplification(-h * k), rel=1e-6)
    assert abs(z[0]) < 0.05
    assert abs(trbdf2_amplification(-1e6)) < 1e-3
    # forced: after 5 steps the transient is gone and x follows cos(t) with the O(1/k) lag
    z5, _ = run(Stiff(["s"], [{}]), [2.0], h, 5 * h, "trbdf2")
    assert abs(z5[0] - np.cos(5 * h)) < 1e-4


def test_cost_budget_and_jacobian_reuse():
    _, integ = run(Oscillator(["a"], [{}]), [1.0, 0.0, 1.0], 0.01, 2.0, "trbdf2")
    c = integ.counters
    assert c.steps == 200
    # a linear problem: the LU is reused (refreshed only by age), Newton converges in 1-2
    assert c.nlu <= 2 * 200 / 50 + 1  # max_age counts Newton solves, two per step
    assert c.newton_iters <= 2 * 2 * 200


def test_damped_start_keeps_second_order_with_restarts():
    """``trbdf2-be`` takes one backward-Euler step after each reset (an event): with a reset
    every 0.5 s its global error still halves twice per halving of the step (one
    first-order step per discontinuity adds O(h^2))."""
    errs = []
    for h in (0.04, 0.02, 0.01, 0.005):
        sysm = System([], [Oscillator(["a"], [{}])], 100.0, 60.0)
        integ = INTEGRATORS["trbdf2-be"]()
        z = np.array([1.0, 0.0, 1.0])
        n = int(round(2.0 / h))
        for k in range(n):
            if k % int(round(0.5 / h)) == 0:
                integ.reset()
            z = integ.step(sysm, k * h, z, h)
        errs.append(abs(z[0] - exact(2.0)))
    observed = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    # the coarsest pair is not yet asymptotic (2.3); the finer ones are
    assert np.all(observed > 1.8) and np.all(np.abs(observed[1:] - 2) < 0.1), observed


def test_algebraic_resolve_dense_and_sparse_agree(monkeypatch):
    """``solve_algebraic`` on a small system (dense LAPACK) and with the sparse path forced
    (``DENSE_LU_MAX = 0``) reach the same consistent point after a fault changes the network:
    the algebraic residual below its tolerance, the states untouched, the same point to
    round-off."""
    import vscdyn
    from vscdyn.sim import integrator
    from vscdyn.sim.events import EventContext, Fault

    built = vscdyn.prepare(vscdyn.load_case("kundur"))
    sysm = built.system
    net = EventContext(sysm, built.case, built.y_load, v0=built.pf.V)
    assert sysm.nz <= integrator.DENSE_LU_MAX
    Fault("8", 0.0, 0.1).apply(0.0, net)
    sysm.set_ybus(net.ybus())
    z0 = built.z0.copy()
    dense = integrator.solve_algebraic(sysm, z0, 0.0)
    monkeypatch.setattr(integrator, "DENSE_LU_MAX", 0)
    sparse = integrator.solve_algebraic(sysm, z0, 0.0)
    alg = sysm.is_alg
    assert np.max(np.abs(sysm.residual(dense, 0.0)[alg])) <= 1e-10
    assert np.array_equal(dense[~alg], z0[~alg])
    assert np.max(np.abs(dense[alg] - z0[alg])) > 1e-3  # the fault moved the network
    assert np.max(np.abs(dense - sparse)) < 1e-11
