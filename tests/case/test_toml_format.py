"""The native TOML format: round trips and clear errors."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from vscdyn.case import Case, DynRecord, Load, load_case
from vscdyn.case.toml_io import dumps_toml, parse_toml, read_toml, write_toml
from vscdyn.errors import CaseError

DATA = Path(__file__).resolve().parents[1] / "data"


def _same(a: Case, b: Case) -> None:
    """Equal up to where the dynamic records were read from."""
    strip = [dataclasses.replace(d, source=None, line=None) for d in b.dynamics]
    assert dataclasses.replace(b, dynamics=strip, source=a.source) == dataclasses.replace(
        a, dynamics=[dataclasses.replace(d, source=None, line=None) for d in a.dynamics])


@pytest.mark.parametrize("src", ["smib", "wscc9", "kundur", DATA / "kundur" / "kundur.raw",
                                 DATA / "matpower" / "case300.m", DATA / "wecc" / "wecc.raw"])
def test_round_trip(src, tmp_path):
    case = load_case(src)
    back = parse_toml(dumps_toml(case), "x.toml")
    _same(case, back)
    path = tmp_path / "c.toml"
    write_toml(case, path)
    _same(case, load_case(path))


def test_round_trip_of_everything():
    case = load_case("wscc9")
    case.description = 'two\nlines, "quotes", back\\slash and tab\t'
    case.options = {"variants": ["a", "b"], "nested": {"k": 1, "odd key": [1.5, True]}}
    case.loads.append(Load("5_2", "5", 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, False))
    case.dynamics.append(DynRecord("GENROU", "2_1", {"H": 6.4, "xd": 1e-5, "T": float("inf"),
                                                   "sat": {"s10": 0.1, "s12": 0.3}}))
    case.devices.append({"type": "UPFC", "name": "U1", "from_bus": "7", "p_ref": -0.5,
                         "gains": {"kp": 1.0, "ki": [1, 2]}, "on": True})
    case.buses[3].number = None
    back = parse_toml(dumps_toml(case), "x.toml")
    _same(case, back)
    assert back.devices[0]["gains"] == {"kp": 1.0, "ki": [1, 2]}


def test_written_file_is_readable_by_a_person():
    text = dumps_toml(load_case("wscc9"))
    assert '[[bus]]\nname = "1"\nkind = "slack"\nbase_kv = 16.5\nv = 1.04' in text
    assert "params = { H = 23.64, D = 0.0 }" in text
    assert "ip_mw" not in text  # defaults are not written


TEXT = """[case]
name = "t"
base_mva = 100.0

[[bus]]
name = "1"
kind = "slack"

[[bus]]
name = 2

[[branch]]
name = "1_2_1"
from_bus = "1"
to_bus = "2"
x = 0.1
"""


def _err(text: str) -> str:
    with pytest.raises(CaseError) as e:
        parse_toml(text, "bad.toml")
    return str(e.value)


def test_integer_names_are_accepted():
    case = parse_toml(TEXT, "t.toml").validate()
    assert case.bus("2").kind == "PQ" and case.branches[0].to_bus == "2"


def test_unknown_key_names_table_line_and_known_keys():
    msg = _err(TEXT.replace("x = 0.1", "x = 0.1\nreactance = 0.1"))
    assert msg.startswith("bad.toml:17: [[branch]] #1: unknown key 'reactance'")
    assert "known keys: name, from_bus, to_bus, r, x, b, tap" in msg
    msg = _err(TEXT.replace("base_mva = 100.0", "base_mva = 100.0\nsbase = 100"))
    assert msg.startswith("bad.toml:4: [case]: unknown key 'sbase'") and "freq_hz" in msg
    assert "unknown top-level table 'buses'" in _err(TEXT.replace("[[bus]]", "[[buses]]", 1))


def test_wrong_types():
    msg = _err(TEXT.replace("x = 0.1", 'x = "0.1"'))
    assert msg.startswith("bad.toml:16: [[branch]] #1: key 'x' must be a number, got '0.1'")
    assert "must be true or false" in _err(TEXT.replace("x = 0.1", 'x = 0.1\nstatus = "on"'))
    assert "must be a string" in _err(TEXT.replace('name = "1"', "name = 1.5"))
    msg = _err(TEXT.replace('kind = "slack"', 'kind = "swing"'))
    assert msg.startswith("bad.toml:7: [[bus]] #1: kind 'swing' is not one of PQ, PV, slack")
    assert "'from_bus' is required" in _err(TEXT.replace('from_bus = "1"\n', ""))
    assert "must be a table" in _err(TEXT + '\n[[dynamic]]\nmodel = "GENCLS"\ntarget = "1"\n'
                                     'params = 3\n')


def test_toml_syntax_error_has_line():
    msg = _err(TEXT.replace("x = 0.1", "x = = 0.1"))
    assert msg.startswith("bad.toml: invalid TOML") and "line 16" in msg


def test_negative_reactance_is_rejected_on_load(tmp_path):
    path = tmp_path / "neg.toml"
    path.write_text(TEXT.replace("x = 0.1", "x = -0.1"))
    read_toml(path)  # reading is fine; validation names the branch
    with pytest.raises(CaseError, match=r"neg.toml: branch '1_2_1': negative reactance"):
        load_case(path)


def test_unwritable_value():
    case = load_case("wscc9")
    case.dynamics[0].params["bad"] = None
    with pytest.raises(CaseError, match="cannot write dynamic GENCLS 1_1"):
        dumps_toml(case)


VARIANT_TEXT = """[case]
name = "v"
[options]
variants = ["plain", "fancy"]
[[bus]]
name = "1"
kind = "slack"
[[generator]]
name = "G"
bus = "1"
[[dynamic]]
model = "GENCLS"
target = "G"
params = { H = 3.0 }
variants = ["plain"]
[[dynamic]]
model = "GENROU"
target = "G"
params = { H = 4.0 }
variants = "fancy"
[[dynamic]]
model = "SEXS"
target = "G"
params = { K = 100.0 }
"""


def test_variant_records():
    """A record tagged with variants belongs to those only, an untagged one to all; the first
    declared variant is the default."""
    models = {v: [d.model for d in parse_toml(VARIANT_TEXT, "v.toml", v).dynamics]
              for v in (None, "plain", "fancy")}
    assert models == {None: ["GENCLS", "SEXS"], "plain": ["GENCLS", "SEXS"],
                      "fancy": ["GENROU", "SEXS"]}
    fancy = parse_toml(VARIANT_TEXT, "v.toml", "fancy")
    assert fancy.dynamics[0].line == 16  # lines count every record, selected or not
    # the written case is the selected one, without tags, and reads back equal
    _same(fancy, parse_toml(dumps_toml(fancy), "x.toml", "fancy"))
    with pytest.raises(CaseError, match=r"v.toml: no variant 'odd'; the variants: plain, fancy"):
        parse_toml(VARIANT_TEXT, "v.toml", "odd")
    bad = VARIANT_TEXT.replace('variants = "fancy"', 'variants = ["fancy", "shiny"]')
    with pytest.raises(CaseError, match=r"v.toml:20: \[\[dynamic\]\] #2: variant 'shiny' is not "
                                        r"declared in \[options\] variants \(plain, fancy\)"):
        parse_toml(bad, "v.toml")
    bad = VARIANT_TEXT.replace('variants = "fancy"', "variants = []")
    with pytest.raises(CaseError, match=r"key 'variants' must be a variant name or a non-empty"):
        parse_toml(bad, "v.toml")


# ------------------------------------------------------------------- [[event]] tables
def test_events_round_trip_and_simulate_the_same(tmp_path):
    """An ANDES case's events (a line trip) written as [[event]] tables read back equal, and
    the converted case simulates as the original to round-off (the same events applied)."""
    import numpy as np

    from vscdyn.sim import simulate
    from vscdyn.sim.events import Fault

    src = load_case(DATA / "andes" / "kundur" / "kundur_full.json")
    assert src.options["events"]  # the file's Toggle: a line trip at 2 s
    path = tmp_path / "k.toml"
    write_toml(src, path)
    assert "[[event]]" in path.read_text()
    back = load_case(path)
    assert back.options["events"] == src.options["events"]
    ev = [Fault("8", 1.0, 1.1)]
    ra = simulate(src, 2.5, ev + src.options["events"], dt=1 / 120)
    rb = simulate(back, 2.5, ev + back.options["events"], dt=1 / 120)
    assert ra.stats["events"] == rb.stats["events"]
    assert any("tripped" in line for line in rb.stats["events"])
    for name in ("gen.1.delta", "bus.8.v"):
        assert np.max(np.abs(ra[name] - rb[name])) < 1e-12


def test_every_event_type_round_trips():
    from vscdyn.sim.events import (
        Fault,
        GeneratorTrip,
        LineTrip,
        LoadStep,
        LoadTrip,
        SetpointStep,
    )

    case = load_case("wscc9")
    events = [Fault("7", 1.0, 1.05, r=0.01, x=0.02), Fault("5", 2.0), LineTrip("7-8", 1.5, 2.5),
              GeneratorTrip("3", 3.0), SetpointStep("exc.1.vref", 1.0, delta=0.05),
              SetpointStep("gov.2.pref", 2.0, value=0.9), LoadTrip("5", 4.0),
              LoadStep("6", 4.5, dp_mw=10.0, dq_mvar=-2.5)]
    case.options = {"events": events}
    text = dumps_toml(case)
    back = parse_toml(text, "e.toml")
    assert back.options["events"] == events
    assert "x = 0.02" in text and "t_off" not in text.split("bus = \"5\"")[1].split("[[")[0]


@pytest.mark.parametrize("table, message", [
    ('type = "Explosion"\nbus = "7"', "'type' must be one of Fault, LineTrip"),
    ('bus = "7"\nt_on = 1.0', "'type' must be one of"),
    ('type = "Fault"\nbus = "7"\nt_on = 1.0\nduration = 0.1', "unknown key 'duration'"),
    ('type = "Fault"\nbus = "7"', "the key 't_on' is required"),
    ('type = "Fault"\nbus = "7"\nt_on = "one"', "key 't_on' must be a finite number"),
    ('type = "Fault"\nbus = "7"\nt_on = nan', "key 't_on' must be a finite number"),
    ('type = "LineTrip"\nbranch = [1]\nt = 1.0', "key 'branch' must be a name"),
])
def test_bad_event_tables_name_the_table_and_line(table, message):
    text = '[case]\nname = "x"\n\n[[bus]]\nname = "1"\n\n[[event]]\n' + table + "\n"
    with pytest.raises(CaseError, match=message) as err:
        parse_toml(text, "bad.toml")
    assert "[[event]] #1" in str(err.value) and "bad.toml" in str(err.value)
    assert ":7" in str(err.value) or "line 7" in str(err.value) or err.value.line >= 7


def test_events_as_an_options_key_are_refused():
    with pytest.raises(CaseError, match=r"\[\[event\]\] tables"):
        parse_toml('[case]\nname = "x"\n[options]\nevents = [1]\n', "o.toml")


def test_cli_convert_keeps_the_events(tmp_path, capsys):
    from vscdyn.cli import main

    out = tmp_path / "k.toml"
    assert main(["convert", str(DATA / "andes" / "kundur" / "kundur_full.json"),
                 "-o", str(out)]) == 0
    assert load_case(out).options["events"] == load_case(
        DATA / "andes" / "kundur" / "kundur_full.json").options["events"]


def test_an_event_that_cannot_be_read_back_is_not_written():
    from vscdyn.sim.events import Fault

    case = load_case("wscc9")
    case.options = {"events": [Fault("7", float("inf"))]}
    with pytest.raises(CaseError, match="t_on = inf is not finite"):
        dumps_toml(case)
