"""Closed-loop behaviour of the controls on small cases, against simple physical facts.

- An exciter's voltage-reference step raises the terminal voltage and the run settles; with
  the loop gains of the samples, the steady-state change is a large fraction of the step.
- A governor's steady-state response to a load step follows its droop: the change of
  mechanical power over the change of speed is ``-1/R`` (TGOV1), ``-K`` (IEEEG1, fractions
  summing to 1) or ``-At/R`` (HYGOV, gate droop ``1/R`` and unit head at rest).
- Limits: an exciter whose initial regulator output is outside its limits is refused with
  an error naming it; a step that drives the regulator to its ceiling is held there.
"""

from __future__ import annotations

import numpy as np
import pytest

from models.smib import SAMPLES, island, smib
from vscdyn.errors import InitializationError
from vscdyn.sim import Fault, SetpointStep, simulate


@pytest.mark.parametrize("exciter", ["EXDC2", "IEEEX1", "SEXS"])
@pytest.mark.parametrize("machine", ["GENROU", "GENSAL"])
def test_vref_step_raises_terminal_voltage(machine, exciter):
    b = smib(machine=machine, exciter=exciter)
    res = simulate(b, 20.0, [SetpointStep("exc.G.vref", t=1.0, delta=0.02)], dt=0.01)
    v = res["bus.1.v"]
    t = res.t
    v0 = v[0]
    dv = v[-1] - v0
    late = t > 17.0
    # direction and size: a regulator with loop gain >= 20 recovers most of the 0.02 step
    assert 0.5 * 0.02 < dv < 0.02
    # settled: the last three seconds vary by less than 1e-4 pu
    assert np.ptp(v[late]) < 1e-4
    # the field voltage went up too (more excitation for more voltage)
    assert res["gen.G.vf"][-1] > res["gen.G.vf"][0]


DROOP = {
    "TGOV1": 1.0 / SAMPLES["TGOV1"]["R"],
    "IEEEG1": SAMPLES["IEEEG1"]["K"],
    "HYGOV": SAMPLES["HYGOV"]["At"] / SAMPLES["HYGOV"]["R"],
}


@pytest.mark.parametrize("governor", sorted(DROOP))
def test_governor_droop_after_load_step(governor):
    b = island(machine="GENROU", exciter="SEXS", governor=governor)
    # a 20 MW resistive load added at bus 2 (a shunt to ground of 1/r pu on the 100 MVA base)
    res = simulate(b, 60.0, [Fault("2", t_on=1.0, r=5.0, x=0.0)], dt=0.05)
    w = res["gen.G.omega"]
    tm = res["gen.G.tm"]
    dw = w[-1] - 1.0
    dp = tm[-1] - tm[0]
    assert dw < -1e-4  # the frequency fell
    assert dp > 0.05  # the turbine picked up load (pu on the 200 MVA machine base)
    # settled (last 5 s): what remains is below 0.5 % of the speed change (the integrator's
    # Newton tolerance, 1e-6 on increments, leaves a 1e-7 ripple)
    late = res.t > 55.0
    assert np.ptp(w[late]) < 5e-3 * abs(dw)
    # steady-state droop: dp / dw = -1/R (0.5 % for what remains of the transient)
    assert dp / dw == pytest.approx(-DROOP[governor], rel=5e-3)


def test_exciter_limit_violated_at_init_is_refused():
    with pytest.raises(InitializationError, match="EXDC2 G.*outside its limits"):
        smib(exciter="EXDC2", overrides={"EXDC2": {"VRMAX": 1.0}})


def test_governor_limit_violated_at_init_is_refused():
    # 120 MW on a 200 MVA machine is 0.6 pu; a valve limit of 0.5 cannot hold it
    with pytest.raises(InitializationError, match="TGOV1 G.*valve position"):
        smib(governor="TGOV1", overrides={"TGOV1": {"VMAX": 0.5}})


def test_regulator_held_at_its_ceiling():
    b = smib(exciter="EXDC2", overrides={"EXDC2": {"VRMAX": 3.0}})
    res = simulate(b, 3.0, [SetpointStep("exc.G.vref", t=0.5, delta=0.5)], dt=0.01)
    vr = res["exc.G.vreg"]
    assert vr.max() <= 3.0 + 1e-9  # clipped after every step
    # pinned at the ceiling (non-windup); inside a step the held state moves by no more than
    # the Newton tolerance (1e-6 on increments)
    assert np.all(np.abs(vr[res.t > 1.0] - 3.0) < 1e-5)


@pytest.mark.parametrize("exciter", ["EXDC2", "SEXS"])
def test_zero_time_constants_give_the_static_relation(exciter):
    """With TR = TA = TB = 0 (EXDC2) or TB = TE = 0 (SEXS) the states are algebraic and the
    model still initialises, and the regulator output equals KA * error at every instant."""
    zero = {"EXDC2": {"TR": 0.0, "TA": 0.0, "TB": 0.0, "TC": 0.0},
            "SEXS": {"TB": 0.0, "TE": 0.0}}[exciter]
    b = smib(exciter=exciter, overrides={exciter: zero})
    res = simulate(b, 2.0, [SetpointStep("exc.G.vref", t=0.5, delta=0.01)], dt=0.01)
    p = {**SAMPLES[exciter], **zero}
    vt = res["bus.1.v"]
    exc = next(blk.model for blk in b.system.blocks if blk.model.name == exciter)
    vref = exc.p.vref[0] + 0.01  # the reference after the step
    after = res.t > 0.5 + 1e-6
    # algebraic rows are solved to the integrator's Newton tolerance (1e-6 on increments) and
    # the gains (KA = 20, K = 100) amplify it: agreement to 1e-5
    if exciter == "EXDC2":
        vfb = p["KF"] / p["TF1"] * (res["exc.G.vp"] - res["exc.G.xf"])
        err = vref - vt - vfb
        expect = np.clip(p["KA"] * err, p["VRMIN"], p["VRMAX"])
        np.testing.assert_allclose(res["exc.G.vreg"][after], expect[after], atol=1e-5)
    else:
        expect = np.clip(p["K"] * (vref - vt), p["EMIN"], p["EMAX"])
        np.testing.assert_allclose(res["exc.G.efd"][after], expect[after], atol=1e-5)
