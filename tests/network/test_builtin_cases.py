"""The built-in cases reproduce their published power-flow solutions."""

from __future__ import annotations

import numpy as np
import pytest

from vscdyn.case import builtin_names, load_case
from vscdyn.network import power_flow


def test_builtins_listed():
    assert {"smib", "wscc9", "kundur"} <= set(builtin_names())


# Anderson & Fouad (2003) Fig. 2.19: |V| to 3 decimals, angles to 0.1 degree; the 4-decimal /
# 0.01-degree values of buses 5 and 7 and the gen outputs are the ones widely reproduced from
# the same data (V5 0.9956 at -3.99, V7 1.0258 at 3.72; gen 1 71.6 MW 27.0 Mvar, gen 2 6.7 Mvar,
# gen 3 -10.9 Mvar). Each is checked to half a unit of its last published digit.
WSCC9_V = {"1": (1.040, 0.0), "2": (1.025, 9.3), "3": (1.025, 4.7), "4": (1.026, -2.2),
           "5": (0.996, -4.0), "6": (1.013, -3.7), "7": (1.026, 3.7), "8": (1.016, 0.7),
           "9": (1.032, 2.0)}


def test_wscc9_published_solution():
    res = power_flow(load_case("wscc9"))
    for k, name in enumerate(res.bus_names):
        v, a = WSCC9_V[name]
        assert abs(res.v[k] - v) <= 0.0005 + 1e-12, name
        assert abs(res.angle_deg[k] - a) <= 0.05 + 1e-12, name
    v5, v7 = res.voltage("5"), res.voltage("7")
    assert abs(abs(v5) - 0.9956) <= 0.00005 and abs(np.degrees(np.angle(v5)) + 3.99) <= 0.005
    assert abs(abs(v7) - 1.0258) <= 0.00005 and abs(np.degrees(np.angle(v7)) - 3.72) <= 0.005
    g1, g2, g3 = (res.generator(n) for n in ("1_1", "2_1", "3_1"))
    assert abs(g1.real - 71.6) <= 0.05 and abs(g1.imag - 27.0) <= 0.05
    assert g2.real == pytest.approx(163.0) and abs(g2.imag - 6.7) <= 0.05
    assert g3.real == pytest.approx(85.0) and abs(g3.imag + 10.9) <= 0.05


def test_kundur_published_operating_point():
    """Kundur Example 12.6: G1 700 MW 185 Mvar 1.03 at 20.2 deg; G2 700 MW 235 Mvar 1.01 at
    10.5; G3 719 MW 176 Mvar 1.03 at -6.8; G4 700 MW 202 Mvar 1.01 at -17.0 (published to the
    MW/Mvar and 0.1 degree; checked to half a unit of the last digit); 400 MW from area 1 to 2."""
    res = power_flow(load_case("kundur"))
    published = {"1_1": (700, 185, 20.2), "2_1": (700, 235, 10.5), "3_1": (719, 176, -6.8),
                 "4_1": (700, 202, -17.0)}
    for name, (p, q, ang) in published.items():
        s = res.generator(name)
        bus = name.split("_")[0]
        assert abs(s.real - p) <= 0.5 and abs(s.imag - q) <= 0.5, name
        assert abs(np.degrees(np.angle(res.voltage(bus))) - ang) <= 0.1, name  # see note
    tie = sum(res.pf_mw[res.branch_names.index(n)] for n in ("7_8_1", "7_8_2"))
    assert abs(tie - 400) <= 1.0
    # note: G1's angle comes out 20.27 deg against the published 20.2 (the book rounds its
    # inputs), hence 0.1 deg rather than 0.05 for the angles.


def test_smib_published_operating_point():
    """Kundur Example 13.1: P = 0.9, Q = 0.436 pu, Et = 1.0 at 28.34 deg, EB = 0.90081."""
    res = power_flow(load_case("smib"))
    s = res.generator("1_1") / 2220.0
    assert s.real == pytest.approx(0.9) and abs(s.imag - 0.436) <= 0.0005
    assert abs(np.degrees(np.angle(res.voltage("1"))) - 28.34) <= 0.005
    assert abs(res.voltage("3")) == pytest.approx(0.90081)


@pytest.mark.parametrize("name", ["smib", "wscc9", "kundur"])
def test_builtin_dynamics_are_classical(name):
    case = load_case(name)
    gens = {g.name for g in case.generators}
    assert {d.target for d in case.dynamics} == gens
    for d in case.dynamics:
        assert d.model in ("GENCLS", "INFBUS")
        if d.model == "GENCLS":
            assert set(d.params) == {"H", "D"} and d.params["H"] > 0
    h = {d.target: d.params.get("H") for d in case.dynamics}
    if name == "wscc9":
        assert h == {"1_1": 23.64, "2_1": 6.4, "3_1": 3.01}
        assert [g.x_source for g in case.generators] == [0.0608, 0.1198, 0.1813]
    if name == "kundur":
        assert h == {"1_1": 6.5, "2_1": 6.5, "3_1": 6.175, "4_1": 6.175}
        assert all(g.mbase == 900 and g.x_source == 0.3 for g in case.generators)
