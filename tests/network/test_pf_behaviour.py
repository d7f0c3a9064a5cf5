"""Power-flow behaviour: PSS/E's stored solutions, ZIP loads, injections, islands, errors."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from vscdyn.case import Bus, Generator, Load, Shunt, load_case
from vscdyn.errors import CaseError, PowerFlowError
from vscdyn.network import power_flow

DATA = Path(__file__).resolve().parents[1] / "data"


# The RAW files store the solved bus voltages of the program that wrote them (PSS/E rawd32/33,
# 5 decimals in |V|, 4 in degrees, solved to that program's tolerance of about 0.1 MW, which
# leaves angle differences of a few 1e-3 degrees): an independent reference.
@pytest.mark.parametrize("path, q_limits", [
    ("kundur/kundur.raw", False), ("wscc9/wscc9.raw", False), ("npcc/npcc.raw", False),
    ("wecc/wecc.raw", False), ("ieee14/ieee14.raw", True)])
def test_reproduces_stored_psse_solution(path, q_limits):
    case = load_case(DATA / path)
    res = power_flow(case, q_limits=q_limits)
    v0 = np.array([b.v for b in case.buses])
    a0 = np.array([b.angle for b in case.buses])
    assert np.max(np.abs(res.v - v0)) < 2e-5
    assert np.max(np.abs(res.angle_deg - a0)) < 5e-3


def test_ieee14_raw_needs_q_limits():
    """Without limits the stored solution is not reproduced: four generators sit at Qmax."""
    case = load_case(DATA / "ieee14" / "ieee14.raw")
    res = power_flow(case, q_limits=True)
    assert res.q_limited == {"2": "max", "3": "max", "6": "max", "8": "max"}
    v0 = np.array([b.v for b in case.buses])
    assert np.max(np.abs(power_flow(case).v - v0)) > 0.01


def test_results_are_consistent():
    case = load_case("kundur")
    res = power_flow(case)
    load = sum(ld.p_mw for ld in case.loads)
    assert res.p_mw.sum() - load == pytest.approx(res.losses_mw, abs=1e-5)
    # the capacitors inject b*|V|^2
    qsh = sum(s.b_mvar * abs(res.voltage(s.bus)) ** 2 for s in case.shunts)
    qload = sum(ld.q_mvar for ld in case.loads)
    assert res.q_mvar.sum() + qsh - qload == pytest.approx(res.losses_mvar, abs=1e-5)
    d = json.loads(json.dumps(res.to_dict()))
    assert d["converged"] is True and d["iterations"] == res.iterations
    assert d["buses"][2] == {"name": "3", "v": pytest.approx(1.03), "angle_deg":
                             pytest.approx(-6.8)}
    assert [g["name"] for g in d["generators"]] == ["1_1", "2_1", "3_1", "4_1"]
    assert d["generators"][0]["p_mw"] == pytest.approx(700.0)


def _wscc9_variant(**load5):
    case = load_case("wscc9")
    ld = next(x for x in case.loads if x.bus == "5")
    for k, v in load5.items():
        setattr(ld, k, v)
    return case


def test_admittance_load_equals_shunt():
    y_load = _wscc9_variant(p_mw=0.0, q_mvar=0.0, yp_mw=125.0, yq_mvar=50.0)
    shunt = _wscc9_variant(p_mw=0.0, q_mvar=0.0)
    shunt.shunts.append(Shunt("5_y", "5", g_mw=125.0, b_mvar=-50.0))  # inductive: b < 0
    a, b = power_flow(y_load), power_flow(shunt)
    assert np.max(np.abs(a.V - b.V)) < 1e-10
    assert abs(a.v[4] - power_flow(load_case("wscc9")).v[4]) > 3e-4  # the model matters


def test_current_load_is_proportional_to_voltage():
    """A constant-current load equals, at the solution, a constant-power load of IP*|V|."""
    zip_case = _wscc9_variant(p_mw=25.0, q_mvar=10.0, ip_mw=100.0, iq_mvar=40.0)
    a = power_flow(zip_case)
    vm = a.v[4]
    p_case = _wscc9_variant(p_mw=25.0 + 100.0 * vm, q_mvar=10.0 + 40.0 * vm)
    b = power_flow(p_case)
    assert np.max(np.abs(a.V - b.V)) < 1e-9
    assert a.iterations <= 5  # the Jacobian includes the load's voltage dependence


def test_extra_injection_equals_negative_load():
    base = load_case("wscc9")
    inj = power_flow(base, extra_injections={"8": 30 + 10j})
    ld = next(x for x in base.loads if x.bus == "8")
    ld.p_mw -= 30.0
    ld.q_mvar -= 10.0
    ref = power_flow(base)
    assert np.max(np.abs(inj.V - ref.V)) < 1e-10
    # a callable hook, evaluated with the bus voltages
    seen = []

    def hook(V):
        seen.append(V.copy())
        return {"8": 30 + 10j}

    again = power_flow(load_case("wscc9"), extra_injections=hook)
    assert seen and np.max(np.abs(again.V - ref.V)) < 1e-10
    with pytest.raises(CaseError, match="unknown bus '99'"):
        power_flow(load_case("wscc9"), extra_injections={"99": 1.0})


def test_generators_share_a_bus():
    case = load_case("wscc9")
    g = case.generator("2_1")
    g.p_mw = 100.0
    g.q_min, g.q_max = -10.0, 30.0
    case.generators.append(Generator("2_2", "2", p_mw=63.0, v_set=1.025, q_min=-30.0,
                                     q_max=90.0))
    res = power_flow(case)
    ref = power_flow(load_case("wscc9"))
    assert np.max(np.abs(res.V - ref.V)) < 1e-10
    q1, q2 = res.generator("2_1").imag, res.generator("2_2").imag
    assert q1 + q2 == pytest.approx(ref.generator("2_1").imag, abs=1e-6)
    # in proportion to the ranges 40 and 120 from the lower limits: q_i = qmin_i + share
    share = (q1 + q2 + 40.0) / 160.0
    assert q1 == pytest.approx(-10.0 + 40.0 * share) and q2 == pytest.approx(-30.0 + 120.0 * share)
    # unbounded (PSS/E default 9999) generators share equally
    case.generator("2_1").q_min, case.generator("2_1").q_max = -9999.0, 9999.0
    res = power_flow(case)
    assert res.generator("2_1").imag == pytest.approx(res.generator("2_2").imag)


def test_pv_bus_without_generator_is_pq_and_pq_generator_injects():
    case = load_case("wscc9")
    case.bus("5").kind = "PV"  # no generator there
    case.generator("3_1").q_mvar = -10.0
    case.bus("3").kind = "PQ"  # generator 3 becomes a fixed injection 85 - j10
    res = power_flow(case)
    assert res.bus_kind[4] == "PQ" and res.bus_kind[2] == "PQ"
    assert res.generator("3_1") == pytest.approx(85 - 10j)
    assert res.v[2] != pytest.approx(1.025, abs=1e-4)


def test_isolated_bus_is_left_out():
    case = load_case("wscc9")
    case.buses.append(Bus("10", "isolated", 230.0))
    case.loads.append(Load("10_1", "10", 50.0, 10.0))
    res = power_flow(case)
    assert res.V[-1] == 0 and res.bus_kind[-1] == "isolated"
    assert np.max(np.abs(res.V[:-1] - power_flow(load_case("wscc9")).V)) < 1e-12


def test_island_without_slack():
    case = load_case("wscc9")
    case.branch("2_7_1").status = False  # bus 2 and its generator are cut off
    with pytest.raises(PowerFlowError, match=r"island of 1 bus\(es\) \(2\) has no slack"):
        power_flow(case)


def test_non_convergence_names_bus_and_suggests():
    case = load_case("wscc9")
    for ld in case.loads:
        ld.p_mw *= 20
        ld.q_mvar *= 20
    with pytest.raises(PowerFlowError) as e:
        power_flow(case)
    msg = str(e.value)
    assert "did not converge after" in msg and "iteration" in msg
    assert "largest mismatch" in msg
    assert re.search(r"at bus '[4-9]'", msg)
    assert "flat_start=True" in msg and "q_limits=True" in msg
    assert "wscc9.toml" in msg


def test_tolerance_is_honoured():
    case = load_case("kundur")
    loose = power_flow(case, tol=1e-3, flat_start=True)
    tight = power_flow(case, tol=1e-12, flat_start=True)
    assert loose.max_mismatch < 1e-3 and tight.max_mismatch < 1e-12
    assert tight.iterations > loose.iterations
    with pytest.raises(PowerFlowError, match="after 1 iteration"):
        power_flow(case, max_iter=1, flat_start=True)


def test_phase_shifter_moves_angle():
    """A 10-degree phase shift on a transformer shifts the downstream angle by about 10 degrees
    when the network is radial (smib: only the machine sits behind the transformer)."""
    case = load_case("smib")
    base = power_flow(case)
    case.branch("1_2_1").shift = 10.0
    res = power_flow(case)
    # with the ideal shifter at the from side, V1 leads the internal node by the shift
    # (a 1e-8 pu mismatch tolerance leaves angle errors of order 1e-8 rad)
    assert res.angle_deg[0] - base.angle_deg[0] == pytest.approx(10.0, abs=1e-6)
    # 1e-8 pu on 2220 MVA is 2.2e-5 Mvar
    assert res.generator("1_1").imag == pytest.approx(base.generator("1_1").imag, abs=1e-4)



@pytest.mark.parametrize("path, q_limits", [
    ("kundur/kundur.raw", False), ("wscc9/wscc9.raw", False), ("ieee14/ieee14.raw", True)])
def test_dense_and_sparse_newton_agree(path, q_limits, monkeypatch):
    """Small networks are solved with dense Jacobians (``DENSE_MAX``): the same Newton
    iterates as the sparse path to round-off, from a flat start (several iterations) and with
    the reactive limits' outer loop."""
    from vscdyn.network import newton

    case = load_case(DATA / path)
    assert len(case.buses) <= newton.DENSE_MAX
    dense = power_flow(case, q_limits=q_limits, flat_start=True)
    monkeypatch.setattr(newton, "DENSE_MAX", 0)
    sparse = power_flow(case, q_limits=q_limits, flat_start=True)
    assert dense.iterations == sparse.iterations >= 3
    assert np.max(np.abs(dense.v - sparse.v)) < 1e-12
    assert np.max(np.abs(dense.angle_deg - sparse.angle_deg)) < 1e-10
