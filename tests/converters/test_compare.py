"""``run_compare`` writes its table and figures, and its numbers agree with closed forms:
the PI current loop's IMC design gives ``i/i* = a/(s + a)``, so the q-current step's 10-90%
rise time is ``ln(9)/a`` (a = 200 /s: 10.99 ms) without overshoot; the energy-function law with
``r = 0.35`` pu has the current-error rate ``(R + r) w_b/X = 892`` /s, a far faster loop."""

from __future__ import annotations

import csv
import math

import pytest

from vscdyn.benches.compare import COLUMNS, run_compare


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp")
    rows = run_compare(out, benches=["vsc_rectifier"], scenarios=["iq_step"],
                       controllers=["pi", "ef_base_0.35"], dt=2.5e-4, switched=False,
                       stability=False, figures=True, progress=None)
    return out, rows


def test_files_are_written(table):
    out, rows = table
    assert len(rows) == 2
    with open(out / "vsc_compare.csv") as fh:
        got = list(csv.DictReader(fh))
    assert tuple(got[0]) == COLUMNS and len(got) == 2
    md = (out / "vsc_compare.md").read_text()
    assert "| vsc_rectifier | iq_step | pi | completed |" in md
    for scen in ("iq_step",):
        assert (out / f"fig_vsc_rectifier_{scen}.png").stat().st_size > 10_000


def test_numbers_match_closed_forms(table):
    _out, rows = table
    r = {(x["scenario"], x["controller"]): x for x in rows}
    pi = r[("iq_step", "pi")]
    assert pi["rise_time_ms"] == pytest.approx(1e3 * math.log(9) / 200.0, rel=0.02)
    assert pi["overshoot_pct"] < 0.5
    ef = r[("iq_step", "ef_base_0.35")]
    assert ef["rise_time_ms"] < 0.3 * pi["rise_time_ms"]
    assert all(x["status"] == "completed" for x in rows)
