"""MATPOWER reader: syntax, names and errors (values are compared with pypower's copies of the
cases in tests/network/test_pf_pypower.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from vscdyn.case.matpower import parse_matpower, read_matpower
from vscdyn.errors import CaseError

DATA = Path(__file__).resolve().parents[1] / "data" / "matpower"

SMALL = """function mpc = tiny
%% a tiny case
mpc.version = '2';
mpc.baseMVA = 100;
mpc.bus = [
	1	3	0	0	0	0	1	1.02	0	230	1	1.1	0.9;   % slack
	2	2	50	10	0	5	1	1	0	230	1	1.1	0.9
	3	1, 80, 30, 2, 0, 2, 1, -3.5, 230, 1, 1.1, ...
		0.9;
];
mpc.gen = [1 0 0 300 -300 1.02 100 1 250 10; 2 40 0 50 -50 1.01 0 1 100 0;
	2	10	0	20	-20	1.01	100	0	100	0;
];
mpc.branch = [
	1	2	0.01	0.1	0.02	250	0	0	0	0	1	-360	360;
	2	3	0.01	0.1	0.02	250	0	0	0.98	2	1	-360	360;
	2	3	0.02	0.2	0.0	250	0	0	0	0	0	-360	360;
];
mpc.gencost = [
	2	0	0	3	0.01	40	0;
];
mpc.bus_name = { 'A'; 'B, [x]'; 'C % not a comment' };
"""


def test_small_case():
    case = parse_matpower(SMALL, "tiny.m")
    assert case.name == "tiny" and case.base_mva == 100
    assert [(b.name, b.kind) for b in case.buses] == [("1", "slack"), ("2", "PV"), ("3", "PQ")]
    b3 = case.bus("3")
    assert (b3.v, b3.angle, b3.area, b3.vmin, b3.base_kv) == (1.0, -3.5, 2, 0.9, 230)
    assert [(ld.name, ld.p_mw, ld.q_mvar) for ld in case.loads] == [("2_1", 50, 10),
                                                                   ("3_1", 80, 30)]
    assert [(s.name, s.g_mw, s.b_mvar) for s in case.shunts] == [("2_1", 0, 5), ("3_1", 2, 0)]
    assert [g.name for g in case.generators] == ["1_1", "2_1", "2_2"]
    g = case.generator("2_1")
    assert (g.p_mw, g.q_max, g.q_min, g.v_set, g.mbase, g.p_max, g.p_min) == (
        40, 50, -50, 1.01, 100, 100, 0)  # mBase 0 -> system base
    assert case.generator("2_2").status is False
    assert [b.name for b in case.branches] == ["1_2_1", "2_3_1", "2_3_2"]
    t = case.branch("2_3_1")
    assert (t.tap, t.shift, t.transformer, t.rate_mva) == (0.98, 2, True, 250)
    ln = case.branch("1_2_1")
    assert (ln.tap, ln.transformer, ln.b) == (1.0, False, 0.02)
    assert case.branch("2_3_2").status is False
    case.validate()


def test_matpower_files():
    c = read_matpower(DATA / "case300.m")
    assert (len(c.buses), len(c.generators), len(c.branches)) == (300, 69, 411)
    assert c.options["series_capacitors"] == ["1201_120_1"]
    c.validate()
    c = read_matpower(DATA / "case14.m")
    assert c.bus("9").name == "9" and {s.bus: s.b_mvar for s in c.shunts} == {"9": 19.0}


def _err(text: str) -> str:
    with pytest.raises(CaseError) as e:
        parse_matpower(text, "bad.m")
    return str(e.value)


def test_ragged_matrix():
    text = SMALL.replace("0.02	0.2	0.0	250	0	0	0	0	0	-360	360;",
                         "0.02	0.2	0.0	250	0	0	0;")
    msg = _err(text)
    assert msg.startswith("bad.m:17:") and "9 entries, the other rows have 13" in msg


def test_non_numeric_entry():
    msg = _err(SMALL.replace("0.01	0.1	0.02	250", "0.01	x1	0.02	250", 1))
    assert msg.startswith("bad.m:15:") and "'x1' is not a number" in msg


def test_unclosed_matrix():
    msg = _err(SMALL.split("mpc.branch")[0] + "mpc.branch = [\n 1 2 0.01 0.1 0 0 0 0 0 0 1;\n")
    assert msg.startswith("bad.m:14:") and "not closed" in msg


def test_missing_parts_and_code():
    assert "mpc.baseMVA" in _err(SMALL.replace("mpc.baseMVA = 100;", ""))
    assert "mpc.gen" in _err(SMALL.replace("mpc.gen =", "mpc.generators ="))
    msg = _err(SMALL + "mpc.bus(2, 3) = 60;\n")
    assert "indexed assignment" in msg and "bad.m:23:" in msg
    msg = _err(SMALL.replace("mpc.gen = [1 0 0 300", "mpc.gen = [1 0 0 3e2*1"))
    assert "'3e2*1' is not a number" in msg


def test_unknown_bus_and_types():
    msg = _err(SMALL.replace("1	2	0.01	0.1", "1	7	0.01	0.1"))
    assert msg.startswith("bad.m:15:") and "to-bus 7 is not in mpc.bus" in msg
    msg = _err(SMALL.replace("	2	2	50	10", "	2	5	50	10"))
    assert msg.startswith("bad.m:7:") and "type 5" in msg
    msg = _err(SMALL.replace("mpc.branch = [\n", "mpc.branch = [\n1 2 3;\n"))
    assert msg.startswith("bad.m:15:") and "3 entries" in msg
