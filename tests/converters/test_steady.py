"""``device_power_flow`` (the project's Newton power flow with the shunt converters' draws)
against the benches' own steady states, solved independently (scipy fsolve on the bench's
equations); and a STATCOM in a case built from scratch starts in equilibrium with it."""

from __future__ import annotations

import numpy as np
import pytest

from vscdyn.benches import statcom_smib, vsc_rectifier
from vscdyn.errors import CaseError
from vscdyn.models.converters import device_power_flow
from vscdyn.sim.build import build, make_models


@pytest.mark.parametrize("make", [statcom_smib, vsc_rectifier], ids=["statcom", "rectifier"])
def test_matches_the_bench_steady_state(make):
    bench = make()
    q_bench = bench.case.devices[0].get("q0", 0.0)
    case = bench.case.copy()
    case.devices[0].pop("q0", None)
    pf = device_power_flow(case)
    np.testing.assert_allclose(pf.V, bench.pf.V, atol=1e-9)
    assert case.devices[0].get("q0", 0.0) == pytest.approx(q_bench, abs=1e-9)
    for g in pf.p_mw:
        assert pf.p_mw[g] == pytest.approx(bench.pf.p_mw[g], abs=1e-6)
        assert pf.q_mvar[g] == pytest.approx(bench.pf.q_mvar[g], abs=1e-6)
    built = build(case, pf, make_models(case))  # raises unless every residual is ~0
    assert np.max(np.abs(built.system.residual(built.z0, 0.0))) < 1e-7


def test_statcom_voltage_target_and_errors():
    case = statcom_smib().case.copy()
    case.devices[0]["v_ref"] = 1.03
    pf = device_power_flow(case)
    assert abs(pf.V[1]) == pytest.approx(1.03, abs=1e-10)
    assert case.devices[0]["q0"] < 0  # it injects reactive power to raise the voltage
    case.devices[0]["bus"] = "1"  # the machine's bus: two voltage controllers
    with pytest.raises(CaseError, match="generator holding its voltage"):
        device_power_flow(case)
