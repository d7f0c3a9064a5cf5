"""The WECC type-3 wind turbine models (WTDTA1, WTDS, WTARA1, WTPTA1, WTTQA1) against
ANDES and analytic results.

Cases: ANDES 2.0.0's shipped ``ieee14_wt3.xlsx`` (the full type-3 chain REGCA1, REECA1,
REPCA1, WTDTA1, WTARA1, WTPTA1, WTTQA1 at bus 8), ``kundur_wtdta1.xlsx`` and
``kundur_wtds.xlsx`` (the same chain at bus 4 with the two-mass and the one-mass drive
train). References: ANDES's trajectories of those cases (the ANDES-cases bounds), the
two-mass drive train's torsional mode from its linearised equations (WECC WTGT_A), the
pitch controller's rate and position limits (WECC WTGP_A), the torque controller's
speed-power curve at its points (WECC WTGQ_A), and the PSS/E dyr parameter orders.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import vscdyn
from vscdyn.errors import CaseError, InitializationError
from vscdyn.sim.events import SetpointStep

from .paths import check_paths, quiet_run

ROOT = Path(__file__).resolve().parents[3]
ANDES = ROOT / "tests" / "data" / "andes"
sys.path.insert(0, str(ROOT / "tests" / "system"))

import andes_compare as ac  # noqa: E402

WIND = ("WTDTA1", "WTDS", "WTARA1", "WTPTA1", "WTTQA1")


def _case(path: str, andes: float | None = None, **params):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = vscdyn.load_case(ANDES / path)
    c.options["events"] = []
    for d in c.dynamics:
        if andes is not None and "andes" in d.params:
            d.params["andes"] = andes
        if d.model in params:
            d.params.update(params[d.model])
    return c


_sim = quiet_run


def _drift(res, before=None):
    """The largest change of any variable or output, in pu (powers in MW, Mvar divided by
    the 100-MVA base)."""
    x = res.to_dict(include_states=True)
    keep = slice(None) if before is None else res.t < before - 1e-9
    scale = {k: 100.0 if k.rsplit(".", 1)[-1] in ("p", "q") else 1.0 for k in x}
    return max(float(np.max(np.abs(v[keep] - v[0]))) / scale[k] for k, v in x.items()
               if k != "t")


@pytest.mark.parametrize("case", ["ieee14_wt3_xlsx", "kundur_wtdta1_xlsx", "kundur_wtds_xlsx"])
def test_against_andes(case):
    r = ac.compare(case)
    assert r["status"] == "completed", r["message"]
    assert r["angle_deg"] < ac.ANGLE_TOL_DEG, r
    assert r["omega_pu"] < ac.SPEED_TOL, r
    assert r["v_pu"] < ac.VOLTAGE_TOL, r


def test_wtdta1_andes_switch(monkeypatch):
    """kundur_wtdta1 with the PSS/E reading of Freq1 (Hz: a 1-Hz torsional mode) instead of
    ANDES's (rad/s) departs from ANDES's trajectory by far more than the angle bound: the
    switch is what makes the comparison pass."""
    load = ac.load

    def load_pss(meta):
        c = load(meta)
        for d in c.dynamics:
            if d.model == "WTDTA1":
                d.params["andes"] = 0.0
        return c

    monkeypatch.setattr(ac, "load", load_pss)
    r = ac.compare("kundur_wtdta1_xlsx")
    assert r["status"] == "completed", r["message"]
    assert r["angle_deg"] > 2 * ac.ANGLE_TOL_DEG


@pytest.mark.parametrize("path,andes", [("ieee14/ieee14_wt3.xlsx", 1.0),
                                        ("ieee14/ieee14_wt3.xlsx", 0.0),
                                        ("kundur/kundur_wtdta1.xlsx", 1.0),
                                        ("kundur/kundur_wtds.xlsx", 1.0)])
def test_flat_start(path, andes):
    """Every wind model starts in equilibrium (with either convention) and stays there."""
    c = _case(path, andes)
    assert {d.model for d in c.dynamics} >= {"WTARA1", "WTPTA1", "WTTQA1"}
    assert _drift(_sim(c, 2.0)) < 1e-8


def _two_mass_mode(h, htfrac, freq_hz, dshaft, pm, w):
    """The torsional mode of the two-mass drive train from its linearised equations
    (WTGT_A), the generator's torque Pe/wg held (the converter follows the torque order):
    states (dwt, dwg, dtsh)."""
    m_t, m_g = 2 * htfrac * h, 2 * (1 - htfrac) * h
    k = m_t * m_g / 2 * (2 * np.pi * freq_hz) ** 2 / h
    a = np.array([[(-pm / w**2 - dshaft) / m_t, dshaft / m_t, -1 / m_t],
                  [dshaft / m_g, -dshaft / m_g, 1 / m_g],
                  [k, -k, 0.0]])
    lam = np.linalg.eigvals(a)
    return lam[np.argmax(lam.imag)]


@pytest.mark.parametrize("freq_hz,dshaft", [(1.0, 1.0), (2.0, 0.5)])
def test_two_mass_torsional_mode(freq_hz, dshaft):
    """The linearised ieee14_wt3 (PSS/E convention: Freq1 in Hz) has the drive train's
    torsional mode where the two-mass equations put it: natural frequency
    ``sqrt(Kshaft (1/2Ht + 1/2Hg)) = 2 pi Freq1`` and damping from ``Dshaft``. The rest of
    the system (the converter's power follows the slow torque order) shifts it by less than
    1 %."""
    from vscdyn.analysis.eig import eigenanalysis

    c = _case("ieee14/ieee14_wt3.xlsx", 0.0, WTDTA1={"Freq1": freq_hz, "Dshaft": dshaft})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        built = vscdyn.prepare(c)
    z0 = built.z0
    pm = float(z0[built.system.addresses.index("wtd.5.Pm")])
    w = float(z0[built.system.addresses.index("wtd.5.wt")])
    d = {d.model: d.params for d in c.dynamics}["WTDTA1"]
    want = _two_mass_mode(d["H"], d["Htfrac"], freq_hz, dshaft, pm, w)
    lam = eigenanalysis(built.system, z0).eigenvalues
    got = lam[np.argmin(np.abs(lam - want))]
    assert abs(want.imag - 2 * np.pi * freq_hz) < 0.05 * 2 * np.pi * freq_hz  # the design
    assert abs(got - want) < 0.01 * abs(want), (got, want)


def test_pitch_limits():
    """A speed error far above the controller's range (the reference stepped down by 1 pu
    with Kiw = 100 deg/s per pu) drives the speed PI to its upper limit thmax at once; the
    pitch then rises at its rate limit dthmax = 5 deg/s and settles at thmax = 30 deg
    through its lag Tp.
    The opposite error holds the pitch at thmin = 0 (both integrators non-windup). The
    aerodynamic gain is made small so that the turbine barely feels the pitch."""
    c = _case("ieee14/ieee14_wt3.xlsx", 1.0, WTPTA1={"Kiw": 100.0}, WTARA1={"Ka": 1e-7})
    res = _sim(c, 8.0, [SetpointStep("wtp.5.wref", 0.5, delta=-1.0)])
    x = res.to_dict(include_states=True)
    t, th = res.t, x["wtp.5.th"]
    # the lag Tp th' = yw - th follows yw = 100 (t - 0.5) until th' = 5 at t1 - 0.5 =
    # Tp ln(1/0.95), then rises at 5 deg/s
    tp = 0.3
    t1 = tp * np.log(1 / 0.95)
    th1 = 100 * (t1 - tp * 0.05)
    ramp = (t > 1.0) & (t < 6.0)
    np.testing.assert_allclose(th[ramp], th1 + 5.0 * (t[ramp] - 0.5 - t1), atol=0.003)
    # from th = 30 - 5 Tp on, the lag approaches yw = thmax below its rate limit
    t2 = 0.5 + t1 + (30.0 - 5 * tp - th1) / 5.0
    tail = t > t2 + 0.2
    np.testing.assert_allclose(th[tail], 30.0 - 5 * tp * np.exp(-(t[tail] - t2) / tp),
                               atol=0.003)
    assert abs(x["wtp.5.xw"][-1] - 30.0) < 1e-9
    assert np.max(th) <= 30.0 + 1e-9
    np.testing.assert_allclose(x["wta.5.theta"], th, atol=1e-9)
    res = _sim(c, 2.0, [SetpointStep("wtp.5.wref", 0.5, delta=1.0)])
    x = res.to_dict(include_states=True)
    assert np.max(np.abs(x["wtp.5.th"])) < 1e-9 and np.max(np.abs(x["wtp.5.xw"])) < 1e-9


@pytest.mark.parametrize("p_mw,speed", [(10, 0.58), (20, 0.58), (30, 0.65), (40, 0.72),
                                        (50, 0.79), (60, 0.86), (70, 0.93), (80, 1.0),
                                        (90, 1.0)])
def test_torque_speed_power_curve(p_mw, speed):
    """The turbine starts at the speed of the torque controller's curve through (0.2,
    0.58), (0.4, 0.72), (0.6, 0.86), (0.8, 1.0) (pu on the 100-MVA converter), flat beyond:
    both masses, the speed reference and the torque order Pe / w; and stays there."""
    # (the slack's governor takes the rest: its valve limits widened)
    c = _case("ieee14/ieee14_wt3.xlsx", 1.0, TGOV1={"VMAX": 2.0, "VMIN": 0.0})
    c.generator("5").p_mw = float(p_mw)
    res = _sim(c, 1.0)
    x = res.to_dict(include_states=True)
    for k in ("wtd.5.wt", "wtd.5.wg", "wtt.5.wref", "wtt.5.wr0"):
        assert x[k][0] == pytest.approx(speed, abs=1e-9), k
    assert x["wtt.5.te"][0] == pytest.approx(p_mw / 100 / speed, rel=1e-6)
    wind = [v for k, v in x.items() if k.split(".")[0] in ("wtd", "wtt", "wta", "wtp")]
    assert max(float(np.max(np.abs(v - v[0]))) for v in wind) < 1e-8


def test_temax_below_the_initial_torque():
    """kundur_wtds puts 700 MW on a 100-MVA converter: the torque order 7 pu exceeds
    Temax = 1.2. With ANDES's convention (as read) the limit is raised to the initial value
    (ANDES's allow_adjust); with PSS/E's the initialisation stops with a one-line error."""
    c = _case("kundur/kundur_wtds.xlsx", 0.0)
    with pytest.raises(InitializationError, match="WTTQA1 4: the initial torque order"):
        _sim(c, 0.1)


def test_bad_parameters():
    with pytest.raises(CaseError, match="Htfrac must lie strictly between 0 and 1"):
        _sim(_case("ieee14/ieee14_wt3.xlsx", WTDTA1={"Htfrac": 0.0}), 0.1)
    with pytest.raises(CaseError, match="p1 < p2 < p3 < p4"):
        _sim(_case("ieee14/ieee14_wt3.xlsx", WTTQA1={"p3": 0.3}), 0.1)
    with pytest.raises(CaseError, match="thmin, thmax"):
        _sim(_case("ieee14/ieee14_wt3.xlsx", WTPTA1={"thmin": 40.0}), 0.1)


def test_psse_dyr_records(tmp_path):
    """PSS/E dyr records of the type-3 chain on ieee14's bus-8 generator, in the library's
    CON orders (WTDTA1: H DAMP Htfrac Freq1 Dshaft; WTARA1: Ka Theta0; WTPTA1: Kiw Kpw
    Kic Kpc Kcc Tp TetaMax TetaMin RTetaMax RTetaMin; WTTQA1: Tflag, then Kpp Kip Tp Twref
    Temax Temin p1 spd1 ... p4 spd4 TRATE; REPCA1: BUSR BUS1 BUS2 CKTID VCFlag RefFlag
    Fflag, then 27 CONs): the values land on the named parameters and the case stays in
    equilibrium."""
    regca = "8 'REGCA1' 1  1  0.1 999 0.8 0.5 1.0 1.2 1.0 0.4 0.0 0.1 0.7 999 -999 0 /"
    curve = "0.2 2 0.4 4 0.8 8 1 10 " * 2
    reeca = ("8 'REECA1' 1  0 0 0 0 0 0  0.8 1.2 0.02 -0.02 0.02 20 999 -999 0 0 -2 1 "
             "0.02 999 -999 999 -999 1 0.1 1 0.1 1.09 0.02 999 -999 999 -999 10 0.02 "
             + curve + "/")
    repca = ("8 'REPCA1' 1  0 0 0 '1' 0 1 1  0.02 1 0.1 1 1 0.8 0 0 0.05 999 -999 -0.02 "
             "0.02 999 -999  1 0.1 0.02 -0.01 0.01 0.05 -0.05 999 -999 0.02 10 10 /")
    wt = ("8 'WTDTA1' 1  6 0 0.5 1.5 1 /\n"
          "8 'WTARA1' 1  0.8 0 /\n"
          "8 'WTPTA1' 1  0.1 0 0.1 0 0 0.3 30 0 5 -5 /\n"
          "8 'WTTQA1' 1  0  0 0.1 0.05 30 1.2 0 0.2 0.58 0.4 0.72 0.6 0.86 0.8 1 0 /\n")
    gens = "".join(f"{b} 'GENCLS' 1 6.0 0.0 /\n" for b in (1, 2, 3, 6))
    dyr = tmp_path / "wind.dyr"
    dyr.write_text(gens + regca + "\n" + reeca + "\n" + repca + "\n" + wt)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = vscdyn.load_case(ANDES / "ieee14/ieee14.raw", dyr)
    rec = {d.model: d.params for d in c.dynamics if d.target == "8_1"}
    assert rec["WTDTA1"]["Freq1"] == 1.5 and rec["WTDTA1"]["H"] == 6
    assert rec["WTARA1"]["Ka"] == 0.8
    assert rec["WTPTA1"]["thmax"] == 30 and rec["WTPTA1"]["dthmin"] == -5
    assert rec["WTTQA1"]["Twref"] == 30 and rec["WTTQA1"]["sp3"] == 0.86
    assert rec["WTTQA1"]["TRATE"] == 0
    assert rec["REPCA1"]["Fflag"] == 1 and rec["REPCA1"]["Kc"] == 0.05
    assert rec["REPCA1"]["Ddn"] == 10 and rec["REPCA1"]["fdbd2"] == 0.01
    assert not {"bus1", "bus2", "cktid"} & set(rec["REPCA1"])
    assert _drift(_sim(c, 1.0)) < 1e-8
    bad = tmp_path / "bad.dyr"
    bad.write_text(gens + regca + "\n" + reeca + "\n" + repca.replace("0 0 0 '1'", "0 8 7 '1'")
                   + "\n")
    with pytest.raises(CaseError, match="bus1 = '8' is not supported"):
        vscdyn.load_case(ANDES / "ieee14/ieee14.raw", bad)


@pytest.mark.parametrize("andes", [0.0, 1.0])
def test_compiled_and_scalar_paths_agree(andes):
    """The wind models' equations (and REPCA1's with its frequency path), written once,
    give the same residual on the numpy, scalar and compiled paths, and the compiled
    analytic Jacobian equals central differences of the numpy residual, at a perturbed
    point of ieee14_wt3."""
    pytest.importorskip("numba")
    c = _case("ieee14/ieee14_wt3.xlsx", andes, REPCA1={"Fflag": 1.0, "PLflag": 1.0})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        built = vscdyn.prepare(c)
    assert len(check_paths(built, WIND + ("REPCA1",), seed=7)) == 5
