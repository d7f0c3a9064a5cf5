"""ANDES xlsx/json case reader.

References: the PSS/E raw + dyr files from which ANDES's kundur cases were made (read by the
independent RAW/DYR readers), the xlsx and json copies of the same case (two file formats,
one case), the parameter-base rules of ANDES (Tn base) worked by hand, and malformed inputs
whose error must name the file, the sheet and the row.
"""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest

import vscdyn
from vscdyn.case import load_case
from vscdyn.case.andes_case import UnsupportedModelWarning, read_andes
from vscdyn.case.andes_params import map_params
from vscdyn.errors import CaseError, UnsupportedModelError
from vscdyn.sim import Fault, GeneratorTrip, LineTrip, SetpointStep, simulate

DATA = Path(__file__).resolve().parents[1] / "data"
AN = DATA / "andes"
KJSON = AN / "kundur" / "kundur_full.json"
KXLSX = AN / "kundur" / "kundur_full.xlsx"


def test_kundur_json_equals_the_psse_files_it_was_made_from():
    a = load_case(KJSON)
    b = load_case(DATA / "kundur" / "kundur.raw",
                  dyr=DATA / "kundur" / "kundur_full_notoggle.dyr")
    # network: the same power flow (names: buses by idx in both; generators by PV/Slack idx)
    va, vb = vscdyn.power_flow(a).V, vscdyn.power_flow(b).V
    np.testing.assert_allclose(va, vb, atol=1e-6)
    # dynamic records: the same parameters (ANDES M = 2H, KF1 = KF)
    da = {(d.model, d.target): d.params for d in a.dynamics}
    for d in b.dynamics:
        p = da[(d.model, d.target.split("_")[0])]
        for k, v in d.params.items():
            if k == "S12" and p["S10"] == 0 == d.params["S10"]:
                continue  # S10 = 0: no saturation in either (ANDES fills S12 = 1)
            if k in p:
                assert p[k] == pytest.approx(v, abs=1e-9), (d.model, k)
    assert {k[0] for k in da} == {"GENROU", "EXDC2", "TGOV1"}
    assert da[("GENROU", "1")]["H"] == 6.5 and da[("EXDC2", "1")]["KF"] == 0.0754
    # the same trajectories: names gen.<PV/Slack idx>
    ev = [Fault("8", 1.0, 1.1)]
    ra, rb = simulate(a, 3.0, ev, dt=1 / 120), simulate(b, 3.0, ev, dt=1 / 120)
    for g in ("1", "2", "3", "4"):
        assert np.max(np.abs(ra[f"gen.{g}.delta"] - rb[f"gen.{g}_1.delta"])) < 1e-6
    assert np.max(np.abs(ra["bus.8.v"] - rb["bus.8.v"])) < 1e-8


def test_xlsx_and_json_give_the_same_case():
    a, b = read_andes(KJSON), read_andes(KXLSX)
    assert [vars(x) for x in a.buses] == [vars(x) for x in b.buses]
    assert [vars(x) for x in a.branches] == [vars(x) for x in b.branches]
    assert [(d.model, d.target, d.params) for d in a.dynamics] == [
        (d.model, d.target, d.params) for d in b.dynamics]
    assert a.options["events"] == b.options["events"] == [LineTrip("Line_8", 2.0)]


def test_events_of_the_shipped_files():
    assert load_case(AN / "smib" / "SMIB.json").options["events"] == [
        Fault("3", 0.1, 0.2, r=0.0, x=1e-4)]
    # two toggles of one line: open and reclose
    assert load_case(AN / "npcc" / "npcc.xlsx").options["events"] == [
        LineTrip("Line_2", 1.0, 1.1)]
    with warnings.catch_warnings():  # ESST3A, EXST1 skipped while vscdyn lacks them
        warnings.simplefilter("ignore")
        c = load_case(AN / "ieee14" / "ieee14_gentrip.xlsx", ignore_unsupported=True)
    gen = next(d.target for d in c.dynamics if d.model == "GENROU" and d.line == 3)
    assert c.options["events"] == [GeneratorTrip(gen, 1.0)]
    assert "BusFreq" in c.options["andes_skipped"]
    # a random Alter has no fixed counterpart
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(CaseError, match=r"ieee14_alter\.xlsx: sheet 'Alter', row 2: Alter "
                                            "with a random"):
            load_case(AN / "ieee14" / "ieee14_alter.xlsx", ignore_unsupported=True)
    # an Alter of a load's Ppf changes nothing in ANDES (its PQ is the impedance computed at
    # t = 0 under ANDES's default PQ configuration): warned and left out, as ANDES does
    with pytest.warns(UserWarning, match=r"sheet 'Alter', row 2: Alter of PQ 'PQ_7' Ppf "
                                         "changes nothing"):
        c = load_case(AN / "ieee14" / "ieee14_hygov4.xlsx")
    assert c.options["events"] == [] and c.options["andes_inert_alters"] == ["LoadRamp_1"]


def _kjson(tmp_path: Path, edit) -> Path:
    d = json.loads(KJSON.read_text())
    edit(d)
    p = tmp_path / "k.json"
    p.write_text(json.dumps(d))
    return p


def test_alter_maps_onto_setpoint_steps(tmp_path):
    def edit(d):
        d["Alter"] = [
            dict(idx=1, u=1, t=1.0, model="TGOV1", dev=1, src="paux0", attr="v", method="+",
                 amount=0.09, rand=0),
            dict(idx=2, u=1, t=2.0, model="TGOV1", dev=1, src="paux0", attr="v", method="=",
                 amount=0.0, rand=0),
            dict(idx=3, u=1, t=1.5, model="EXDC2", dev=2, src="vref0", attr="v", method="+",
                 amount=0.01, rand=0)]
    ev = [e for e in read_andes(_kjson(tmp_path, edit)).options["events"]
          if isinstance(e, SetpointStep)]
    # ANDES's TGOV1 adds paux0 before its droop gain, pd = (pref + paux - dw) / R: a step of
    # 0.09 is a power step of 0.09 / R = 0.09 / 0.05 pu on the machine base (R is kundur's
    # TGOV1 droop, on the machine base when Tn is empty)
    assert ev[1] == SetpointStep("exc.2.vref", 1.5, delta=0.01)
    assert [(e.target, e.t) for e in ev] == [("gov.1.pref", 1.0), ("exc.2.vref", 1.5),
                                              ("gov.1.pref", 2.0)]
    assert ev[0].delta == pytest.approx(0.09 / 0.05) and ev[2].delta == pytest.approx(-1.8)


def test_governor_on_its_own_base():
    """ANDES rates a governor on Tn: power parameters x Tn/Sn, droops x Sn/Tn on the machine."""
    p, _ = map_params("TGOV1", "governor", {"R", "VMAX", "VMIN", "T1", "T2", "T3", "Dt"},
                      dict(syn=1, Tn=450.0, R=0.05, VMAX=1.0, VMIN=0.2, T1=0.5, Dt=0.1), 900.0)
    assert p == pytest.approx(dict(R=0.1, VMAX=0.5, VMIN=0.1, T1=0.5, Dt=0.05))


@pytest.mark.parametrize("edit, pattern", [
    (lambda d: d.pop("Bus"), r"k\.json: no 'Bus' sheet"),
    (lambda d: d["PQ"][1].update(bus=99),
     r"k\.json: sheet 'PQ', row 2: bus = '99' names no bus in the file"),
    (lambda d: d["GENROU"][2].update(gen=77),
     r"sheet 'GENROU', row 3: gen = '77' names no PV or Slack generator"),
    (lambda d: d["EXDC2"][0].update(syn="nope"),
     r"sheet 'EXDC2', row 1: syn = 'nope' names no machine"),
    (lambda d: d["GENROU"][0].update(M="heavy"),
     r"sheet 'GENROU', row 1: parameter M = 'heavy' is not a number"),
    (lambda d: d["Line"][3].update(x="0.1x"),
     r"sheet 'Line', row 4: parameter x = '0.1x' is not a number"),
    (lambda d: d["GENROU"][0].update(xq2=0.3),
     r"sheet 'GENROU', row 1: xq2 = 0.3 differs from xd2 = 0.25"),
    (lambda d: d["Toggler"][0].update(dev="Line_99"),
     r"sheet 'Toggler', row 1: dev = 'Line_99' names no Line"),
    (lambda d: d.update(Bus={"idx": 1}), r"key 'Bus': expected a list of records"),
    # a line opened and reclosed more than once
    (lambda d: d["Toggler"].extend(
        [dict(d["Toggler"][0], idx=k, name=f"Toggler_{k}", t=1.0 + k) for k in (2, 3)]),
     r"line 'Line_8' is toggled 3 times; vscdyn supports an opening and one reclosing"),
    # a boolean is not read as 1 or 0 (only the status u and the ...flag switches may be)
    (lambda d: d["GENROU"][0].update(M=True),
     r"sheet 'GENROU', row 1: parameter M = True is a boolean, not a number"),
    (lambda d: d["Line"][0].update(x=False),
     r"sheet 'Line', row 1: parameter x = False is a boolean"),
    # an empty (NaN) inertia is named as the file names it, not as vscdyn's H
    (lambda d: d["GENROU"][1].update(M=float("nan")),
     r"sheet 'GENROU', row 2: parameter M \(the inertia 2H, in s on Sn\) is empty or NaN"),
])
def test_malformed_json(tmp_path, edit, pattern):
    with pytest.raises(CaseError, match=pattern):
        load_case(_kjson(tmp_path, edit))


def test_truncated_and_wrong_files(tmp_path):
    text = KJSON.read_text()
    p = tmp_path / "cut.json"
    p.write_text(text[: len(text) // 2])
    with pytest.raises(CaseError, match=r"cut\.json:\d+: not valid JSON: .*truncated"):
        read_andes(p)
    x = tmp_path / "cut.xlsx"
    x.write_bytes(KXLSX.read_bytes()[:5000])
    with pytest.raises(CaseError, match=r"cut\.xlsx: not a readable xlsx workbook"):
        load_case(x)
    j = tmp_path / "other.json"
    j.write_text('{"a": 1}')
    with pytest.raises(CaseError, match="must be an ANDES case file"):
        load_case(j)


def test_malformed_xlsx_names_the_row(tmp_path):
    openpyxl = pytest.importorskip("openpyxl")
    src = openpyxl.load_workbook(KXLSX)
    ws = src["PQ"]
    col = [c.value for c in ws[1]].index("bus") + 1
    ws.cell(row=3, column=col, value=42)
    p = tmp_path / "bad.xlsx"
    src.save(p)
    with pytest.raises(CaseError, match=r"bad\.xlsx: sheet 'PQ', row 3: bus = '42' names no "
                                        "bus"):
        load_case(p)
    assert zipfile.is_zipfile(p)


def test_xlsx_without_openpyxl(monkeypatch):
    monkeypatch.setitem(sys.modules, "openpyxl", None)
    with pytest.raises(CaseError, match=r"needs openpyxl: pip install 'vscdyn\[xlsx\]'"):
        load_case(KXLSX)


def test_unsupported_models_listed_and_skipped(tmp_path):
    def edit(d):  # a stabiliser model that does not exist anywhere
        d["PSSXX9"] = [dict(idx=1, u=1, avr=1, K=1.0), dict(idx=2, u=1, avr=2, K=1.0)]
    f = _kjson(tmp_path, edit)
    with pytest.raises(UnsupportedModelError) as e:
        load_case(f)
    msg = str(e.value)
    assert "2 record(s) of models vscdyn does not have (PSSXX9)" in msg
    assert "k.json: sheet 'PSSXX9', row 2: PSSXX9 2" in msg
    assert "ignore_unsupported=True" in msg
    with pytest.warns(UnsupportedModelWarning, match="PSSXX9") as w:
        c = load_case(f, ignore_unsupported=True)
    assert len(w) == 1  # nothing links to a stabiliser
    assert [d.model for d in c.dynamics].count("EXDC2") == 4
    assert c.options["andes_unsupported"] == ["PSSXX9"]


def test_records_linked_to_a_skipped_model_are_skipped(tmp_path):
    def edit(d):
        d["ESXX9"] = [dict(idx="E1", u=1, syn=1, KA=10.0)]
        d["IEEEST"] = [dict(idx=1, u=1, avr="E1", MODE=1, KS=1.0, LSMAX=0.1, LSMIN=-0.1)]
        d["EXDC2"] = [r for r in d["EXDC2"] if r["syn"] != 1]
    with pytest.warns(UnsupportedModelWarning, match="IEEEST|ESXX9"):
        c = read_andes(_kjson(tmp_path, edit), ignore_unsupported=True)
    assert not [d for d in c.dynamics if d.model == "IEEEST"]


def test_cli_runs_the_file_with_its_events(tmp_path):
    out = tmp_path / "o.csv"
    r = subprocess.run([sys.executable, "-m", "vscdyn.cli", "sim", str(KJSON), "--tf", "2.5",
                        "--dt", "0.02", "--out", str(out), "--quiet"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    head = out.read_text().splitlines()[0]
    assert "gen.1.delta" in head and "bus.8.v" in head
    bad = _kjson(tmp_path, lambda d: d["PQ"][0].update(bus=99))
    r = subprocess.run([sys.executable, "-m", "vscdyn.cli", "pf", str(bad)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "sheet 'PQ', row 1" in r.stderr


def test_format_found_by_content(tmp_path):
    """Files without a known extension are recognised by their first bytes."""
    for src, name in ((KJSON, "k.andes"), (KXLSX, "k.book"),
                      (DATA / "kundur" / "kundur.raw", "k.txt")):
        p = tmp_path / name
        p.write_bytes(src.read_bytes())
        assert len(load_case(p).buses) == 10
    p = tmp_path / "notes.dat"
    p.write_text("hello\n")
    with pytest.raises(CaseError, match="content is not recognised"):
        load_case(p)


def test_coi_groups_become_devices(monkeypatch):
    """A COI sheet, once vscdyn has the model, groups the machines that name it."""
    from vscdyn.models import MODEL_REGISTRY

    class FakeCOI:
        name, family, params = "COI", "measurement", ()

    if "COI" not in MODEL_REGISTRY:
        monkeypatch.setitem(MODEL_REGISTRY, "COI", FakeCOI)
    c = read_andes(AN / "kundur" / "kundur_coi.json")
    coi = json.loads((AN / "kundur" / "kundur_coi.json").read_text())
    want = {}
    for m in coi["GENROU"]:
        if m.get("coi") is not None:
            want.setdefault(str(m["coi"]), []).append(str(m["gen"]))
    got = {d["name"]: d["gens"] for d in c.devices if d["model"] == "COI"}
    assert got == want and len(got) == 2


def test_boolean_status_is_accepted(tmp_path):
    """``u = true`` (a JSON boolean) is the status 1, as ANDES reads it: the case is the same."""
    def edit(d):
        for rec in d["Line"]:
            rec["u"] = bool(rec.get("u", 1))

    a = read_andes(_kjson(tmp_path, edit))
    b = read_andes(KJSON)
    assert [vars(x) for x in a.branches] == [vars(x) for x in b.branches]
