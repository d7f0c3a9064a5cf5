"""WECC generic renewable models (REGCA1, REECA1) against analytic results and ANDES.

The cases are ANDES's ``ieee14_solar.xlsx`` reduced to the converter interface
(``ieee14_solar_regca1.xlsx``) and to the converter with its electrical control
(``ieee14_solar_reeca1.xlsx``), see ``tests/data/andes_derived/README.md``. References:
the first-order lag's step and ramp responses, the WECC specification's LVACM/LVPL
characteristics, the REEC_A voltage-dip injection ``Iqinj = Kqv (Vref0 - V)`` outside the
deadband, its current-priority limits, and ANDES 2.0.0's trajectories of the same cases
(same bounds as the ANDES-cases tests).
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import vscdyn
from vscdyn.case.andes_case import read_andes
from vscdyn.errors import CaseError
from vscdyn.models import MODEL_REGISTRY
from vscdyn.sim.events import Fault, SetpointStep

from .paths import check_paths, quiet_run

ROOT = Path(__file__).resolve().parents[3]
DERIVED = ROOT / "tests" / "data" / "andes_derived"
sys.path.insert(0, str(ROOT / "tests" / "system"))

import andes_compare as ac  # noqa: E402


def _case(name: str, **params):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = read_andes(DERIVED / f"ieee14_solar_{name}.xlsx")
    c.options["events"] = []
    for d in c.dynamics:
        if d.model in ("REECA1", "REECB1", "REPCA1"):
            d.params["andes"] = 0.0  # the specification's variant (the reader sets ANDES's)
        if d.model in params:
            d.params.update(params[d.model])
    return c


_sim = quiet_run


@pytest.mark.parametrize("name", ["regca1", "reeca1", "reecb1", "repca1"])
def test_flat_start(name):
    res = _sim(_case(name), 3.0)
    x = res.to_dict(include_states=True)
    drift = max(float(np.max(np.abs(v - v[0]))) for k, v in x.items() if k != "t")
    assert drift < 1e-8


@pytest.mark.parametrize("flags", [(pf, vf, qf, pq) for pf in (0, 1) for vf in (0, 1)
                                   for qf in (0, 1) for pq in (0, 1)])
def test_reeca1_flat_start_every_switch(flags):
    """Every PFFLAG/VFLAG/QFLAG/PQFLAG combination starts in equilibrium and stays there
    (then a step of the plant's reference moves it: the loops are connected)."""
    pf, vf, qf, pq = flags
    c = _case("reeca1", REECA1={"PFFLAG": pf, "VFLAG": vf, "QFLAG": qf, "PQFLAG": pq,
                                "Kqp": 0.5, "Kvp": 0.5})
    res = _sim(c, 1.0, [SetpointStep("ree.5.qref", 0.5, delta=0.05),
                        SetpointStep("ree.5.pref", 0.5, delta=-0.05)])
    x = res.to_dict(include_states=True)
    before = res.t < 0.5 - 1e-9
    drift = max(float(np.max(np.abs(v[before] - v[0]))) for k, v in x.items() if k != "t")
    assert drift < 1e-8
    assert abs(x["ibr.5.Pe"][-1] - x["ibr.5.Pe"][0]) > 0.01  # the P order follows pref


def test_ip_lag_step_response():
    """Tg dIp/dt = Ipcmd - Ip: a step of the command gives ip0 + d (1 - exp(-t/Tg))."""
    res = _sim(_case("regca1"), 1.0, [SetpointStep("ibr.5.ipcmd0", 0.2, delta=0.05)],
               dt=0.001)
    t, ip = res.t, res["ibr.5.ip"]
    tg = 0.1  # the case's Tg
    after = t > 0.2 + 1e-9
    want = ip[0] + 0.05 * (1 - np.exp(-(t[after] - 0.2) / tg))
    assert np.max(np.abs(ip[after] - want)) < 2e-5  # trbdf2 at dt = Tg/100
    assert np.max(np.abs(ip[~after] - ip[0])) < 1e-9


def test_ip_ramp_rate_limit():
    """With Rrpwr = 0.1 pu/s the same step ramps at 0.1 pu/s until the lag takes over
    (where (Ipcmd - Ip)/Tg falls below Rrpwr, 0.01 pu below the command)."""
    res = _sim(_case("regca1", REGCA1={"Rrpwr": 0.1}), 1.0,
               [SetpointStep("ibr.5.ipcmd0", 0.2, delta=0.05)], dt=0.001)
    t, ip = res.t, res["ibr.5.ip"]
    ramp = (t > 0.2) & (t < 0.55)
    assert np.max(np.abs(ip[ramp] - (ip[0] + 0.1 * (t[ramp] - 0.2)))) < 1e-9


def test_lvacm_lvpl_characteristics():
    """LVACM: 0 below Lvpnt0, linear, 1 above Lvpnt1; LVPL: 0 below Zerox, Lvpl1 at Brkpt,
    no limit above (WECC REGC_A specification), at the ieee14_solar parameters."""
    from vscdyn.models.base import NP_OPS

    cls = MODEL_REGISTRY["REGCA1"]
    m = cls(["x"], [{"Lvpnt0": 0.4, "Lvpnt1": 1.0, "Zerox": 0.5, "Brkpt": 0.8,
                     "Lvpl1": 1.0}])
    v = np.array([0.2, 0.4, 0.55, 0.7, 0.79, 0.85, 1.0, 1.1])
    lvg = cls.lvacm(v, m.p, NP_OPS)
    np.testing.assert_allclose(lvg, [0, 0, 0.25, 0.5, 0.65, 0.75, 1, 1], atol=1e-12)
    lim = cls.lvpl(v, m.p, NP_OPS)
    np.testing.assert_allclose(lim[:5], [0, 0, 1 / 6, 2 / 3, 0.29 / 0.3], atol=1e-12)
    assert np.all(lim[5:] >= 9999)


def test_regca1_injection_and_lvacm_in_a_fault():
    """During a fault the injected power is Ipout V with Ipout = Ip LVACM(V), and Ip stays
    within LVPL(Vf); the bus power balance gives the converter's P and Q."""
    res = _sim(_case("regca1"), 1.3, [Fault(bus="9", t_on=1.0, t_off=1.1)], dt=1 / 240)
    v, ip, lvg = res["bus.8.v"], res["ibr.5.ip"], res["ibr.5.lvg"]
    want = np.clip((v - 0.4) / (1.0 - 0.4), 0, 1)
    np.testing.assert_allclose(lvg, want, atol=1e-9)
    np.testing.assert_allclose(res["ibr.5.ipout"], ip * want, atol=1e-9)
    # the LVPL limit (Vf falling through Brkpt = 0.8 to Zerox = 0.5) takes Ip from 0.34 to
    # almost 0; Ip follows the falling limit with the lag Tlim = 2 ms: at the limit's fall
    # rate (about 13 pu/s here) that is 0.03 pu above it
    excess = ip - res["ibr.5.lvpl"]
    assert excess.max() < 0.035
    t = res.t
    assert ip[(t > 1.095) & (t < 1.1)].max() < 0.05
    assert lvg.min() == 0.0  # the fault takes the terminal below Lvpnt0
    np.testing.assert_allclose(res["ibr.5.p"], res["ibr.5.ipout"] * v * 100, atol=1e-9)


def test_regca1_hvrcm():
    """High-voltage reactive current management: with Volim = 1.0 below the initial 1.03 pu
    the converter starts with Iqout = Q/V (the power flow) while its lag holds
    Iq = Q/V + Khv (V - Volim), and
    Iqout = max(Iq - Khv max(V - Volim, 0), Iolim) with Khv = 0.7, Iolim = 0, along a
    fault.
    (Checks the REGC_A specification's formula on the simulated trajectory.)"""
    c = _case("regca1", REGCA1={"Volim": 1.0})
    res = _sim(c, 1.3, [Fault(bus="9", t_on=1.0, t_off=1.1, x=0.1)], dt=1 / 240)
    x = res.to_dict(include_states=True)
    v = x["bus.8.v"]
    pf = vscdyn.power_flow(c)
    q0 = pf.q_mvar[list(pf.gen_names).index("5")] / 100.0  # the power flow's Q (pu)
    assert x["ibr.5.iqout"][0] == pytest.approx(q0 / 1.03, abs=1e-6)
    assert x["ibr.5.iq"][0] == pytest.approx(q0 / 1.03 + 0.7 * 0.03, abs=1e-6)
    want = np.maximum(x["ibr.5.iq"] - 0.7 * np.maximum(v - 1.0, 0.0), 0.0)
    np.testing.assert_allclose(x["ibr.5.iqout"], want, atol=1e-9)
    # the cut is 0.7 * 0.03 at the start and vanishes while the fault holds V below Volim
    cut = x["ibr.5.iq"] - x["ibr.5.iqout"]
    assert cut[0] == pytest.approx(0.021, abs=1e-9) and cut.min() < 1e-12


def _deadband(x, lo, hi):
    return np.minimum(x - lo, 0) + np.maximum(x - hi, 0)


def test_reeca1_voltage_dip_injection():
    """In a dip Iqinj = Kqv db(Vref0 - Vtf) (Kqv = 20, deadband +-0.02, Vref0 = 1.03), and
    IqHL = clip(Iqf + Iqinj, -Iqmax, Iqmax)."""
    res = _sim(_case("reeca1"), 1.5, [Fault(bus="9", t_on=1.0, t_off=1.1, x=0.1)],
               dt=1 / 120)
    x = res.to_dict(include_states=True)
    dip = x["ree.5.dip"] > 0.5
    assert dip.sum() >= 4
    want = 20 * _deadband(1.03 - x["ree.5.vtf"][dip], -0.02, 0.02)
    np.testing.assert_allclose(x["ree.5.iqinj"][dip], want, atol=1e-9)
    assert np.max(np.abs(want)) > 1.0  # the injection is large
    iq = np.clip(x["ree.5.iqf"] + x["ree.5.iqinj"], -x["ree.5.iqmax"], x["ree.5.iqmax"])
    np.testing.assert_allclose(x["ree.5.iq"], iq, atol=1e-9)


def test_reeca1_current_priority():
    """With Imax = 1.2 and Q priority (PQFLAG = 0) the reactive current takes the rating
    in the dip and the active current gets sqrt(Imax^2 - Iq^2); with P priority (PQFLAG =
    1) the reverse."""
    ev = [Fault(bus="9", t_on=1.0, t_off=1.1, x=0.1)]
    for pq in (0, 1):
        res = _sim(_case("reeca1", REECA1={"Imax": 1.2, "PQFLAG": pq}), 1.3, ev,
                   dt=1 / 120)
        ip, iq = res["ree.5.ip"], res["ree.5.iq"]
        assert np.all(ip ** 2 + iq ** 2 <= 1.2 ** 2 + 1e-9)
        if pq == 0:
            assert np.max(np.abs(iq)) == pytest.approx(1.2, abs=1e-9)
            k = np.argmax(np.abs(iq))
            assert ip[k] == pytest.approx(0.0, abs=1e-6)
        else:
            room = np.sqrt(1.44 - np.minimum(ip, 1.2) ** 2)
            assert np.all(np.abs(iq) <= room + 1e-9)
            assert np.any(np.isclose(np.abs(iq), room, atol=1e-9) & (np.abs(iq) > 0.5))


@pytest.mark.parametrize("case", ["derived_ieee14_solar_regca1_xlsx",
                                  "derived_ieee14_solar_reeca1_xlsx"])
def test_against_andes(case):
    r = ac.compare(case)
    assert r["status"] == "completed", r["message"]
    assert r["angle_deg"] < ac.ANGLE_TOL_DEG, r
    assert r["omega_pu"] < ac.SPEED_TOL, r
    assert r["v_pu"] < ac.VOLTAGE_TOL, r


def test_reecb1_against_andes_with_its_switch(monkeypatch):
    """ieee14_solar with a REECB1 (the record of ANDES's ieee14_reecb1.json: VFLAG = QFLAG =
    1, the Q and V loops in cascade) matches ANDES with ``andes = 1`` (ANDES's loop
    structure, what the ANDES reader sets); with the WECC structure (``andes = 0``) the
    voltage loop differs, and the bus voltage departs from ANDES's by far more than the
    bound."""
    load = ac.load
    results = {}
    for sw in (0.0, 1.0):
        def load_sw(meta, sw=sw):
            c = load(meta)
            for d in c.dynamics:
                if d.model == "REECB1":
                    d.params["andes"] = sw
            return c
        monkeypatch.setattr(ac, "load", load_sw)
        results[sw] = ac.compare("derived_ieee14_solar_reecb1_xlsx")
    r = results[1.0]
    assert r["status"] == "completed", r["message"]
    assert r["angle_deg"] < ac.ANGLE_TOL_DEG, r
    assert r["omega_pu"] < ac.SPEED_TOL, r
    assert r["v_pu"] < ac.VOLTAGE_TOL, r
    assert results[0.0]["v_pu"] > 10 * ac.VOLTAGE_TOL


def test_repca1_against_andes():
    """The full solar plant of ieee14_solar (REGCA1 + REECA1 + REPCA1 with line-drop
    compensation on Line_20, the branch's impedance standing in for the empty Rc, Xc as in
    ANDES). Angles and speeds within the ANDES-cases bounds. The voltage bound is twice
    theirs: right after the REECA1's over-voltage dip ends (its end sampled at a step
    boundary in both tools) Iqinj drops by Kqv times the deadband-limited error, and bus 8's
    voltage there moves with the step size in both tools by about the bound itself
    (docs/andes_conventions.md section 16)."""
    r = ac.compare("derived_ieee14_solar_repca1_xlsx")
    assert r["status"] == "completed", r["message"]
    assert r["angle_deg"] < ac.ANGLE_TOL_DEG, r
    assert r["omega_pu"] < ac.SPEED_TOL, r
    assert r["v_pu"] < 2 * ac.VOLTAGE_TOL, r


@pytest.mark.parametrize("flags", [(1, 1), (0, 1), (1, 0), (0, 0)])
def test_repca1_flat_start_every_switch(flags):
    """VCFlag (line-drop compensation or droop) x RefFlag (voltage or branch Q control):
    equilibrium at the start; a step of the plant's voltage (or branch Q) reference then
    moves the converter's reactive power."""
    vc, ref = flags
    c = _case("repca1", REPCA1={"VCFlag": vc, "RefFlag": ref, "Kc": 0.1})
    target = "rep.5.Vref" if ref else "rep.5.qbr0"
    res = _sim(c, 2.0, [SetpointStep(target, 1.0, delta=0.1)])
    x = res.to_dict(include_states=True)
    before = res.t < 1.0 - 1e-9
    drift = max(float(np.max(np.abs(v[before] - v[0]))) for k, v in x.items() if k != "t")
    assert drift < 1e-8
    assert abs(x["ibr.5.Qe"][-1] - x["ibr.5.Qe"][0]) > 0.02


def test_repca1_line_drop_compensation():
    """At the initial point Vreg = |V8 - (r + jx) I_20| with I_20 = (V8 - V7)/(r + jx), the
    current of Line_20 out of bus 8: Vreg = |V7| (the compensation reaches through the
    whole branch), and the plant's reference is that voltage."""
    res = _sim(_case("repca1"), 0.05)
    x = res.to_dict(include_states=True)
    np.testing.assert_allclose(x["rep.5.vf"][0], x["bus.7.v"][0], atol=1e-9)


def test_reecb1_rejects_reeca1_parameters():
    with pytest.raises(CaseError, match="belong to REECA1"):
        MODEL_REGISTRY["REECB1"](["g1"], [{"Thld": 1.0}])


def test_psse_dyr_records(tmp_path):
    """PSS/E dyr records (REGCA1: ICON Lvplsw then 14 CONs; REECA1: 6 ICONs, 45 CONs) in
    the library's order, on ieee14's bus-8 generator: the values land on the named
    parameters and the undisturbed case stays in equilibrium."""
    regca = "8 'REGCA1' 1  1  0.1 999 0.8 0.5 1.0 1.2 1.0 0.4 0.0 0.1 0.7 999 -999 0 /"
    curve = "0.2 2 0.4 4 0.8 8 1 10 " * 2
    reeca = ("8 'REECA1' 1  0 0 0 0 0 0  0.8 1.2 0.02 -0.02 0.02 20 999 -999 0 0 -2 1 "
             "0.02 999 -999 999 -999 1 0.1 1 0.1 1.09 0.02 999 -999 999 -999 10 0.02 "
             + curve + "/")
    gens = "".join(f"{b} 'GENCLS' 1 6.0 0.0 /\n" for b in (1, 2, 3, 6))
    dyr = tmp_path / "solar.dyr"
    dyr.write_text(gens + regca + "\n" + reeca + "\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = vscdyn.load_case(ROOT / "tests/data/andes/ieee14/ieee14.raw", dyr)
    rec = {d.model: d.params for d in c.dynamics if d.target == "8_1"}
    assert rec["REGCA1"]["Lvpnt0"] == 0.4 and rec["REGCA1"]["Khv"] == 0.7
    assert rec["REECA1"]["Kqv"] == 20 and rec["REECA1"]["Thld"] == -2
    assert rec["REECA1"]["Ip4"] == 10 and rec["REECA1"]["Tpord"] == 0.02
    res = _sim(c, 1.0)
    x = res.to_dict(include_states=True)
    drift = max(float(np.max(np.abs(v - v[0]))) for k, v in x.items() if k != "t")
    assert drift < 1e-8


@pytest.mark.parametrize("andes", [0.0, 1.0])
def test_compiled_and_scalar_paths_agree(andes):
    """The WECC models' equations, written once, give the same residual on the numpy,
    scalar (rule 9) and compiled paths, and the compiled analytic Jacobian equals central
    differences of the numpy residual, at a perturbed point of the full solar plant."""
    pytest.importorskip("numba")
    c = _case("repca1")
    for d in c.dynamics:
        if d.model in ("REECA1", "REPCA1"):
            d.params["andes"] = andes
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        built = vscdyn.prepare(c)
    assert check_paths(built, ("REGCA1", "REECA1", "REPCA1"), seed=5) == {
        "REGCA1", "REECA1", "REPCA1"}


def test_bad_parameters():
    with pytest.raises(CaseError, match="REGCA1 g1: Lvpnt1 must exceed Lvpnt0"):
        MODEL_REGISTRY["REGCA1"](["g1"], [{"Lvpnt0": 0.8, "Lvpnt1": 0.5}])
    with pytest.raises(CaseError, match="REECA1 g1: PQFLAG must be 0 or 1"):
        MODEL_REGISTRY["REECA1"](["g1"], [{"PQFLAG": 2}])
    with pytest.raises(CaseError, match="busr"):
        MODEL_REGISTRY["REECA1"](["g1"], [{"busr": 7}])
