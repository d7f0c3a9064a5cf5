"""Power flow against pypower (an independent Newton-Raphson implementation).

The MATPOWER files in tests/data/matpower are read with vscdyn's reader; pypower runs on its own
copies of the same cases (pypower.api.case14/118/300, whose bus, generator and branch data equal
the files except for ratings, which the power flow does not use; checked below).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pypower_ref import QG, case_to_ppc, run, runpf_q_limits

from vscdyn.case import load_case
from vscdyn.network import power_flow

pytest.importorskip("pypower")
from pypower import api  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "data"
CASES = ["case14", "case118", "case300"]


def _compare(res, ref, case):
    dv = np.max(np.abs(res.v - ref["bus"][:, 7]))
    da = np.max(np.abs(np.radians(res.angle_deg - ref["bus"][:, 8])))
    return dv, da


@pytest.mark.parametrize("name", CASES)
def test_reader_matches_pypower_case_data(name):
    case = load_case(DATA / "matpower" / f"{name}.m")
    ppc = getattr(api, name)()
    bus, gen, br = ppc["bus"], ppc["gen"], ppc["branch"]
    assert [b.number for b in case.buses] == [int(x) for x in bus[:, 0]]
    assert [b.v for b in case.buses] == list(bus[:, 7])
    pd = {ld.bus: ld.p_mw for ld in case.loads}
    assert [pd.get(b.name, 0.0) for b in case.buses] == list(bus[:, 2])
    bs = {s.bus: s.b_mvar for s in case.shunts}
    assert [bs.get(b.name, 0.0) for b in case.buses] == list(bus[:, 5])
    assert [g.q_max for g in case.generators] == list(gen[:, 3])
    assert [g.v_set for g in case.generators] == list(gen[:, 5])
    assert [b.x for b in case.branches] == list(br[:, 3])
    assert [b.tap for b in case.branches] == [t or 1.0 for t in br[:, 8]]


@pytest.mark.parametrize("name", CASES)
def test_power_flow_matches_pypower(name):
    case = load_case(DATA / "matpower" / f"{name}.m")
    ref = run(getattr(api, name)())
    for flat in (False, True):
        res = power_flow(case, flat_start=flat)
        dv, da = _compare(res, ref, case)
        assert dv < 1e-6 and da < 1e-6, (name, flat, dv, da)
        assert res.max_mismatch < 1e-8
    # generator outputs and branch flows too (MW/Mvar; 1e-6 pu = 1e-4 MW on 100 MVA)
    assert np.max(np.abs(res.q_mvar - ref["gen"][:, QG])) < 1e-4
    assert np.max(np.abs(res.p_mw - ref["gen"][:, 1])) < 1e-4
    assert np.max(np.abs(res.pf_mw - ref["branch"][:, 13])) < 1e-4
    assert np.max(np.abs(res.qt_mvar - ref["branch"][:, 16])) < 1e-4


@pytest.mark.parametrize("name, effect", [("case118", 1e-3), ("case300", 5e-5)])
def test_q_limits_match_pypower_algorithm(name, effect):
    case = load_case(DATA / "matpower" / f"{name}.m")
    ref, limited = runpf_q_limits(getattr(api, name)())
    assert len(limited) >= 5  # limits do bind in these cases
    res = power_flow(case, q_limits=True)
    dv, da = _compare(res, ref, case)
    assert dv < 1e-6 and da < 1e-6, (dv, da)
    assert sorted(res.q_limited) == sorted(case.generators[i].bus for i in limited)
    unlimited = power_flow(case)
    assert np.max(np.abs(unlimited.v - res.v)) > effect  # the limits change the answer


def test_q_limit_on_modified_case14():
    """Generator 3 (Qmax 40 Mvar, 25 Mvar needed) limited to 10 Mvar; generator 2 then has to
    supply more than its 50 Mvar and reaches its limit in the second round."""
    case = load_case(DATA / "matpower" / "case14.m")
    case.generator("3_1").q_max = 10.0
    ppc = api.case14()
    ppc["gen"][2, 3] = 10.0
    ref, limited = runpf_q_limits(ppc)
    assert limited == {1, 2}
    res = power_flow(case, q_limits=True)
    assert res.q_limited == {"2": "max", "3": "max"}
    assert res.generator("2_1").imag == pytest.approx(50.0, abs=1e-9)
    assert res.generator("3_1").imag == pytest.approx(10.0, abs=1e-9)
    assert res.v[2] < 1.01  # below its set point
    dv, da = _compare(res, ref, case)
    assert dv < 1e-6 and da < 1e-6


@pytest.mark.parametrize("name", ["case118", "case300"])
def test_q_limit_solution_is_complementary(name):
    """Every PV bus either holds its set point within its limits or sits at a limit on the
    correct side of the set point."""
    case = load_case(DATA / "matpower" / f"{name}.m")
    res = power_flow(case, q_limits=True)
    for k, b in enumerate(case.buses):
        gens = [g for g in case.generators if g.bus == b.name and g.status]
        if b.kind != "PV" or not gens:
            continue
        q = sum(res.generator(g.name).imag for g in gens)
        qmin, qmax = sum(g.q_min for g in gens), sum(g.q_max for g in gens)
        vset = gens[0].v_set
        if b.name in res.q_limited:
            side = res.q_limited[b.name]
            assert q == pytest.approx(qmax if side == "max" else qmin, abs=1e-6)
            assert (res.v[k] <= vset + 1e-9) if side == "max" else (res.v[k] >= vset - 1e-9)
        else:
            assert res.v[k] == pytest.approx(vset, abs=1e-12)
            assert qmin - 1e-4 <= q <= qmax + 1e-4


def test_kundur_raw_matches_pypower():
    case = load_case(DATA / "kundur" / "kundur.raw")
    res = power_flow(case)
    ref = run(case_to_ppc(case))
    dv, da = _compare(res, ref, case)
    assert dv < 1e-6 and da < 1e-6
    assert np.max(np.abs(res.q_mvar - ref["gen"][:, QG])) < 1e-4


@pytest.mark.parametrize("name", CASES)
def test_admittance_matrix_matches_pypower(name):
    """The power flow's admittance matrix equals pypower's makeYbus and vscdyn's build_ybus
    (the one the dynamic simulation uses), so a simulation starts from the same network."""
    from pypower.ext2int import ext2int
    from pypower.makeYbus import makeYbus

    from vscdyn.network.powerflow import _network
    from vscdyn.network.ybus import build_ybus

    case = load_case(DATA / "matpower" / f"{name}.m")
    ppc = ext2int(getattr(api, name)())
    ref, _, _ = makeYbus(ppc["baseMVA"], ppc["bus"], ppc["branch"])
    ours = _network(case).ybus
    assert abs(ours - ref).max() < 1e-12
    assert abs(build_ybus(case) - ours).max() < 1e-12
