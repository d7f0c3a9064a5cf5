"""Events as data: line trip and reclose, against the closed-form equilibria of a SMIB."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from vscdyn.case.data import PV, SLACK, Branch, Bus, Case, DynRecord, Generator
from vscdyn.errors import CaseError
from vscdyn.sim import Fault, LineTrip, simulate
from vscdyn.sim.build import build, make_models

P, X, XD1 = 0.8, 0.6, 0.3  # two parallel lines of reactance X


def two_line_smib():
    c = Case("smib2", buses=[Bus("1", PV), Bus("2", SLACK)],
             generators=[Generator("G", "1", p_mw=100 * P, mbase=100, x_source=XD1),
                         Generator("INF", "2")],
             branches=[Branch("La", "1", "2", x=X), Branch("Lb", "1", "2", x=X)],
             dynamics=[DynRecord("GENCLS", "G", {"H": 3.0, "D": 40.0}),
                       DynRecord("INFBUS", "INF")])
    th = np.arcsin(P * X / 2)
    V = np.array([np.exp(1j * th), 1.0 + 0j])
    i = (V[0] - V[1]) / (1j * X / 2)
    s1, s2 = V[0] * np.conj(i), -V[1] * np.conj(i)
    pf = SimpleNamespace(V=V, p_mw={"G": 100 * s1.real, "INF": 100 * s2.real},
                         q_mvar={"G": 100 * s1.imag, "INF": 100 * s2.imag})
    return c, pf


def test_line_trip_moves_to_the_post_trip_equilibrium_and_reclose_restores():
    c, pf = two_line_smib()
    b = build(c, pf, make_models(c))
    d0 = b.z0[b.system.index["gen.G.delta"]]
    vt = pf.V[0]
    E = abs(vt + 1j * XD1 * np.conj(complex(pf.p_mw["G"], pf.q_mvar["G"]) / 100 / vt))
    d_trip = np.arcsin(P * (XD1 + X) / E)  # one line left: P = E V sin(d) / (x'd + X)
    res = simulate(b, 20.0, [LineTrip("Lb", t=1.0, t_reclose=10.0)], dt=0.01)
    d = res["gen.G.delta"]
    before_reclose = (res.t > 9.0) & (res.t < 10.0 - 1e-9)
    assert d[before_reclose] == pytest.approx(d_trip, abs=1e-4)
    assert d[-1] == pytest.approx(d0, abs=1e-4)
    assert "tripped" in res.stats["events"][0] and "reclosed" in res.stats["events"][1]


def test_event_errors_name_the_element():
    c, pf = two_line_smib()
    b = build(c, pf, make_models(c))
    with pytest.raises(CaseError, match="unknown branch 'Lc'"):
        simulate(b, 1.0, [LineTrip("Lc", t=0.5)])
    with pytest.raises(CaseError, match="t_off 0.4 <= t_on 0.5"):
        simulate(b, 1.0, [Fault("1", 0.5, 0.4)])
    with pytest.raises(CaseError, match="outside"):
        simulate(b, 1.0, [Fault("1", 0.5, 2.0)])


def test_a_trip_leaves_the_callers_case_and_built_intact():
    """The run's network is its own: after a trip without reclose the caller's case still has
    the line in service, and the next run of the same Built starts on the intact network
    (it stays at the two-line equilibrium)."""
    c, pf = two_line_smib()
    b = build(c, pf, make_models(c))
    d0 = b.z0[b.system.index["gen.G.delta"]]
    simulate(b, 2.0, [LineTrip("Lb", t=0.5)], dt=0.01)
    assert c.branch("Lb").status and b.case.branch("Lb").status
    res = simulate(b, 2.0, [], dt=0.01)
    assert np.abs(res["gen.G.delta"] - d0).max() < 1e-9


def test_a_tripped_machine_is_not_reported_out_of_step():
    """Kundur with G4 (700 MW) tripped: the other three slow down together, the tripped rotor
    stays where it was; their angles part from it by more than the 180-degree criterion, while
    the machines in service swing against each other (area 2 lost its largest unit) but stay
    within it."""
    import vscdyn
    from vscdyn.sim import GeneratorTrip

    b = vscdyn.prepare(vscdyn.load_case("kundur_full"))
    res = vscdyn.simulate(b, 10.0, [GeneratorTrip("4_1", t=1.0)], dt=1 / 120)
    d = np.array([res[f"gen.{g}.delta"] for g in ("1_1", "2_1", "3_1", "4_1")])
    assert np.ptp(d[:, -1]) > np.deg2rad(180.0)  # the criterion over all four would trip
    assert res.status == "completed", res.message
    assert np.ptp(d[:3], axis=0).max() < np.deg2rad(180.0)  # in service: in step


def test_outputs_of_a_run_keep_its_parameters_after_a_later_run():
    """Output series are computed on first access from the run's parameter snapshots: a
    tripped machine's power is 0 after its trip in that run's results even when the same
    system has run since without the trip (and the series equal a fresh system's)."""
    import vscdyn
    from vscdyn.sim import GeneratorTrip

    b = vscdyn.prepare(vscdyn.load_case("kundur_full"))
    first = vscdyn.simulate(b, 2.0, [GeneratorTrip("4_1", t=1.0)], dt=1 / 120)
    later = vscdyn.simulate(b, 2.0, [], dt=1 / 120)
    fresh = vscdyn.simulate(vscdyn.prepare(vscdyn.load_case("kundur_full")), 2.0,
                            [GeneratorTrip("4_1", t=1.0)], dt=1 / 120)
    p = first["gen.4_1.p"]
    assert abs(p[first.t < 0.99]).min() > 100.0  # 700 MW before the trip
    assert np.all(p[first.t > 1.0 + 1e-9] == 0.0)
    assert abs(later["gen.4_1.p"]).min() > 100.0  # the later run kept the machine
    for name in ("gen.4_1.p", "gen.1_1.te", "bus.8.v"):
        np.testing.assert_array_equal(first[name], fresh[name])


@pytest.mark.parametrize("stepper", ["python", "compiled"])
def test_a_run_with_every_machine_tripped_goes_on(stepper, monkeypatch):
    """With its only machine tripped (at t = 0) and a synchronism criterion the frozen rotor
    angle exceeds (10 degrees against the infinite bus' 0), no machine is left to lose
    synchronism: the run completes with the infinite bus alone (it raised on an empty array)."""
    from vscdyn.sim import GeneratorTrip

    if stepper == "python":
        monkeypatch.setenv("VSCDYN_STEPPER", "python")
    case, pf = two_line_smib()
    b = build(case, pf, make_models(case))
    res = simulate(b, 1.0, [GeneratorTrip("G", t=0.0)], dt=0.01, sync_limit_deg=10.0)
    assert res.status == "completed", res.message
    assert res.t[-1] == pytest.approx(1.0)
    assert np.ptp(res["gen.G.delta"]) < 1e-9  # the tripped rotor stays where it was
