"""A reference step settles with zero steady-state error.

For each device and controller: simulate the step; then solve the post-step equilibrium
``F(z) = 0`` by Newton from the final state (with the stepped setpoint) and check (1) the
regulated quantity equals its new reference there (the outer loops' integral action, and for
the energy-function law ``x = x*`` at ``V_dc = V_dc*``), (2) the equilibrium is stable (all
eigenvalues of the linearised system in the left half plane) and (3) the trajectory is
converging to it (its distance to the equilibrium has shrunk by a large factor since the step).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from vscdyn.analysis.eig import state_matrix
from vscdyn.benches import sssc_smib, statcom_smib, vsc_rectifier
from vscdyn.sim import SetpointStep, simulate
from vscdyn.sim.results import Results

# bench, scenario, device options, regulated series, new reference, tf
CASES = {
    "rect_iq_ef_r0": (vsc_rectifier, "iq_step", dict(r1=0.0, r2=0.0), "vsc.R1.i_q", 0.3, 0.3),
    "rect_iq_pi": (vsc_rectifier, "iq_step", dict(controller="pi"), "vsc.R1.i_q", 0.3, 0.3),
    "rect_vdc_ef": (vsc_rectifier, "vdc_step", dict(r1=0.35, r2=0.35), "vsc.R1.vdc", 1.30,
                    0.6),
    "statcom_v_ef": (statcom_smib, "v_ref_step", dict(r1=0.35, r2=0.35, r_basis="base"),
                     "bus.2.v", 1.02, 0.4),
    "statcom_v_pi": (statcom_smib, "v_ref_step", dict(controller="pi"), "bus.2.v", 1.02, 0.4),
    "sssc_p_ef": (sssc_smib, "p_ref_step", dict(r1=0.35, r2=0.35, r_basis="base"),
                  "sssc.C1.p_line", 50.0, 0.4),
    # the P and Q loops of a shunt VSC (its DC side a resistive load, so V_dc settles by
    # itself): targets relative to the initial value, "+10" MW and "+20" Mvar
    "rect_p_ef": ("pq", "p_step", dict(r1=0.35, r2=0.35, r_basis="base"), "vsc.R1.p", "+10",
                  0.4),
    "rect_q_pi": ("pq", "q_step", dict(controller="pi"), "vsc.R1.q", "+20", 0.3),
}
PQ_EVENTS = {"p_step": [SetpointStep("vsc.R1.p_ref", 0.05, delta=0.1)],
             "q_step": [SetpointStep("vsc.R1.q_ref", 0.05, delta=0.2)]}


def _pq_bench(**opts):
    b = vsc_rectifier(d_loop="p", q_loop="q", i_ext=0.0, g_load=0.4, **opts)
    b.events.update(PQ_EVENTS)
    return b


def _apply_steps(sysm, events):
    for ev in events:
        kind, rest = ev.target.split(".", 1)
        name, par = rest.rsplit(".", 1)
        for b in sysm.blocks:
            if b.model.kind == kind and name in b.model.names:
                arr = getattr(b.model.p, par)
                i = b.model.names.index(name)
                arr[i] = ev.value if ev.value is not None else arr[i] + ev.delta


def _equilibrium(sysm, z, tol=1e-11):
    z = z.copy()
    for _ in range(30):
        F = sysm.residual(z, 0.0)
        if np.max(np.abs(F)) < tol:
            return z
        z -= spla.spsolve(sysm.jacobian(z, 0.0).tocsc(), F)
    raise AssertionError(f"no equilibrium near the final state: |F| = {np.max(np.abs(F))}")


@pytest.mark.parametrize("name", list(CASES))
def test_reference_step_settles_with_zero_error(name):
    make, scen, opts, series, target, tf = CASES[name]
    bench = (_pq_bench if make == "pq" else make)(**opts)
    built = bench.build()
    events = bench.events[scen]
    res = simulate(built, tf, events, dt=2e-3)  # accuracy is not at stake: z_eq is solved
    assert res.status == "completed"
    sysm = res.system
    _apply_steps(sysm, events)  # simulate() restored the parameters; the post-step system
    if isinstance(target, str):
        target = res[series][0] + float(target)
    z_eq = _equilibrium(sysm, res.Z[-1])
    eig = np.linalg.eigvals(state_matrix(sysm, z_eq)[0])
    at_eq = Results(np.array([0.0]), z_eq[None, :], sysm)[series][0]
    assert at_eq == pytest.approx(target, abs=1e-8 * max(1.0, abs(target)))
    sigma = eig.real.max()
    assert sigma < 0.0
    # converging: the distance to the equilibrium just after the step and at the end (the
    # machine's 1.3 Hz swing, damped at 0.4-0.6 /s, keeps the distance from falling
    # monotonically on the STATCOM and SSSC benches)
    k_ev = np.flatnonzero(res.t >= events[0].t)[1]
    d = [np.max(np.abs(res.Z[k] - z_eq)) for k in (k_ev, -1)]
    assert d[1] < 0.5 * d[0]
    y = res[series]
    assert abs(y[-1] - target) < 0.2 * abs(target - y[0])
    print(f"{name}: slowest mode {sigma:.2f}/s, distances {d}, "
          f"final error {abs(y[-1] - target) / abs(target - y[0]):.2e} of the step")
