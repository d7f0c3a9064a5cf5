"""The compiled TR-BDF2 step (``compile/stepper.py``) against the Python step.

The reference is the same built case simulated with ``VSCDYN_STEPPER=python`` (``_step``,
``TRBDF2.step`` and ``Newton.solve`` in Python, the same compiled residual and Jacobian
kernels, LAPACK's dense LU). The two paths do the same operations in the same order (the
stepper factors with the same LAPACK ``getrf``; its triangular solves are its own, with fused
multiply-adds, equal to ``getrs``'s to the bit up to 64 variables on this machine, to
round-off above), so the trajectories agree to round-off and the work counters are the same;
the steps the stepper gives back (a state near its limit, a crossing, a Newton failure) are
done by the Python path from the same state.
"""

from __future__ import annotations

import numpy as np
import pytest

import vscdyn
from vscdyn.sim import integrator as integ_mod

pytest.importorskip("numba")

from vscdyn.compile import stepper  # noqa: E402

COUNTERS = ("steps", "nfev", "njev", "nlu", "newton_iters", "rejected")


def _both(monkeypatch, built, tf, events, **kw):
    """(Python run, compiled run, the stepper's status counts)."""
    monkeypatch.setenv("VSCDYN_STEPPER", "python")
    stepper.LAST_CODES = None
    rp = vscdyn.simulate(built, tf, events, **kw)
    assert stepper.LAST_CODES is None  # the switch keeps the Python path
    monkeypatch.delenv("VSCDYN_STEPPER")
    rc = vscdyn.simulate(built, tf, events, **kw)
    assert stepper.LAST_CODES is not None, "the compiled step did not apply"
    return rp, rc, list(stepper.LAST_CODES)


def _same(rp, rc, atol):
    assert rp.status == rc.status
    assert np.array_equal(rp.t, rc.t)
    assert rp.Z.shape == rc.Z.shape
    # round-off of the two LU factorisations, carried by the modified Newton iteration
    # (tolerance 1e-4 or 1e-5); measured largest differences 1e-12 - 4e-11
    assert np.max(np.abs(rp.Z - rc.Z)) <= atol
    for k in COUNTERS:
        assert rp.stats[k] == rc.stats[k], k


@pytest.mark.parametrize("scenario,machines", [("ef", "classical"), ("pi", "classical"),
                                               ("no_upfc", "classical"),
                                               ("ef_tef", "detailed")])
def test_paper_cases(monkeypatch, scenario, machines):
    from vscdyn.studies.paper3m.damping_scenarios import (
        DAMPING_SCENARIOS,
        build_damping_scenario,
    )
    from vscdyn.studies.paper3m.scenarios import build_scenario, fault
    from vscdyn.studies.paper3m.settings import DT, sim_options

    make = build_damping_scenario if scenario in DAMPING_SCENARIOS else build_scenario
    built = make(scenario, machines)
    rp, rc, codes = _both(monkeypatch, built, 8.0, [fault()], dt=DT, **sim_options())
    _same(rp, rc, 1e-9)
    assert codes[stepper.OK] > 0.9 * rc.stats["steps"]


def test_exciter_at_its_ceiling(monkeypatch):
    """wscc9_detailed (71 variables, dense LU), a 0.1-s fault at bus 7: an IEEEX1 regulator
    state reaches its upper limit; the steps near the limit are taken with the status of
    freeze_limits (its general case) given to the kernels, the crossing is given back to the
    Python path (pin_crossings' redo)."""
    built = vscdyn.prepare(vscdyn.load_case("wscc9_detailed"))
    rp, rc, codes = _both(monkeypatch, built, 6.0, [vscdyn.Fault("7", 1.0, 1.1)], dt=1 / 120)
    _same(rp, rc, 1e-9)
    _b, g, _lo, hi, _th = built.system._nw_all()
    assert np.any(np.abs(rp.Z[:, g] - hi) < 1e-9)  # a state held at its ceiling
    assert codes[stepper.FROZEN] > 0 and codes[stepper.CROSSED] > 0


def test_above_the_dense_lu_threshold(monkeypatch):
    """kundur_full (110 variables, above DENSE_LU_MAX: the Python step factors by KLU): the
    compiled step with its dense LU, and the steps it gives back factored dense too; against
    the Python step with KLU the same work and the trajectories within round-off (measured
    6e-12); SEXS exciters near their limits take the frozen path."""
    built = vscdyn.prepare(vscdyn.load_case("kundur_full"))
    assert integ_mod.DENSE_LU_MAX < built.system.nz <= stepper.STEP_DENSE_MAX
    rp, rc, codes = _both(monkeypatch, built, 5.0, [vscdyn.Fault("7", 1.0, 1.1)], dt=1 / 120)
    _same(rp, rc, 1e-9)
    assert codes[stepper.FROZEN] > 0


def test_newton_failure_goes_to_the_halving_path(monkeypatch):
    """With at most two chord iterations per stage the modified Newton fails often; the
    Python path then refactors, tries full Newton and halves the step (``_attempt``); the
    stepper gives such steps back unchanged, so both runs take the same path."""
    def short(tol=1e-5):
        it = integ_mod.TRBDF2(tol=tol)
        it.newton.max_iter = 2
        return it

    monkeypatch.setitem(integ_mod.INTEGRATORS, "trbdf2", short)
    from vscdyn.studies.paper3m.scenarios import build_scenario, fault

    built = build_scenario("ef", "classical")
    rp, rc, codes = _both(monkeypatch, built, 3.0, [fault()], dt=0.01, tol=1e-6)
    _same(rp, rc, 1e-9)
    assert codes[stepper.NEWTON_FAILED] > 0
    assert rp.stats["rejected"] > 0  # the halving path was taken


def test_not_applicable_keeps_the_python_path(monkeypatch):
    """Adaptive steps and the other integrators keep the Python step (a fixed-step TR-BDF2
    run of the same case takes the compiled one: the positive control)."""
    built = vscdyn.prepare(vscdyn.load_case("smib"))
    stepper.LAST_CODES = None
    vscdyn.simulate(built, 0.5, dt=0.01)
    assert stepper.LAST_CODES is not None and stepper.LAST_CODES[0] > 0
    for kw in ({"adaptive": True}, {"integrator": "be"}):
        stepper.LAST_CODES = None
        vscdyn.simulate(built, 0.5, dt=0.01, **kw)
        assert stepper.LAST_CODES is None, kw


def test_parameter_changed_in_place_by_discrete_logic(monkeypatch):
    """A model's discrete logic that changes a parameter its equations read, in place and
    without an action line (as a timer would): the compiled step sees the new value at the
    next step, as the Python step does (here the UPFC's DC-voltage reference, 1 % up at 2 s;
    the trajectories then differ from a run without the change)."""
    from vscdyn.models.converters.upfc import UPFC
    from vscdyn.studies.paper3m.scenarios import build_scenario, fault

    built = build_scenario("ef", "classical")
    kw = {"dt": 0.01, "tol": 1e-4}
    ref = vscdyn.simulate(built, 4.0, [fault()], **kw)
    orig = UPFC.discrete

    def discrete(self, v, t):
        out = orig(self, v, t)
        if 1.995 < t <= 2.005:
            self.p.vdc_ref[:] *= 1.01
        return out

    monkeypatch.setattr(UPFC, "discrete", discrete)
    rp, rc, codes = _both(monkeypatch, built, 4.0, [fault()], **kw)
    _same(rp, rc, 1e-9)
    assert np.max(np.abs(rp.Z - ref.Z)) > 1e-4  # the change acted


def test_the_driver_is_cached_with_the_other_kernels():
    """The driver's module is loaded from the kernel cache directory, so numba caches its
    machine code there (``VSCDYN_CACHE_DIR``), not beside the package's sources."""
    from pathlib import Path

    pytest.importorskip("numba")
    from vscdyn.compile import kernels, stepper

    mod = stepper.kernel_module()
    assert Path(mod.__file__).parent == kernels.cache_dir()
    assert Path(mod.__file__).read_text().count("from vscdyn.compile.stepstatus import") == 1


def test_a_driver_that_cannot_be_built_leaves_the_python_step(monkeypatch, capsys):
    """If the driver cannot be built (it uses numba internals a later numba may change), the
    run takes the Python step, says so once, and gives the Python step's results."""
    built = vscdyn.prepare(vscdyn.load_case("smib"))
    ev = [vscdyn.Fault("1", 0.1, 0.15)]
    monkeypatch.setenv("VSCDYN_STEPPER", "python")
    ref = vscdyn.simulate(built, 0.5, ev, dt=0.01)
    monkeypatch.delenv("VSCDYN_STEPPER")

    def broken(*a, **k):
        raise AttributeError("module 'numba.np.arrayobj' has no attribute 'make_array'")

    from vscdyn.compile import kernels

    monkeypatch.setattr(kernels, "_NOTES", set())  # (the note, and its flag, for this test)
    monkeypatch.setenv("VSCDYN_NOTED_STEPPER", "")
    monkeypatch.setattr(stepper, "_BROKEN", False)
    monkeypatch.setattr(stepper, "_entry", broken)
    stepper.LAST_CODES = None
    res = vscdyn.simulate(built, 0.5, ev, dt=0.01)
    assert stepper.LAST_CODES is None and stepper._BROKEN
    assert "compiled integrator step is not available (AttributeError" in capsys.readouterr().err
    assert np.array_equal(res.Z, ref.Z)
    assert res.stats["steps"] == ref.stats["steps"]
