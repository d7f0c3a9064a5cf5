"""The inverter study: its bisection against a known threshold, and a one-control run through
the CLI with its report, metrics and the current rating held."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from vscdyn.studies.ibr.controls import CONTROLS
from vscdyn.studies.ibr.run import SCR_GRID, weakest_grid


@pytest.mark.parametrize("threshold", [1.1, 1.7, 4.2, 13.0])
def test_weakest_grid_finds_a_known_threshold(threshold):
    r = weakest_grid(CONTROLS["gfl_ef"], lambda c, scr: scr >= threshold)
    assert r["scr_fail_below"] < threshold <= r["scr_min"]
    assert r["scr_min"] / r["scr_fail_below"] < 1.05  # six halvings of a grid interval
    assert r["note"] == ""


def test_weakest_grid_reports_a_window_and_the_edges():
    r = weakest_grid(CONTROLS["gfl_ef"], lambda c, scr: 1.6 <= scr <= 6.0)
    assert "fails again at 10, 20" in r["note"]
    assert weakest_grid(CONTROLS["gfl_ef"], lambda c, s: True)["scr_min"] == SCR_GRID[0]
    assert weakest_grid(CONTROLS["gfl_ef"], lambda c, s: False)["scr_min"] is None


def test_ibr_study_cli_one_control(tmp_path):
    out = tmp_path / "ibr"
    proc = subprocess.run([sys.executable, "-m", "vscdyn.cli", "ibr-study", "--out", str(out),
                           "--controls", "vsm_ef", "--workers", "1", "--quiet"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    m = json.loads((out / "metrics.json").read_text())["controls"]["vsm_ef"]
    assert m["frt"]["status"] == "completed"
    assert m["frt"]["within_rating"]
    assert m["scr_small_signal"]["scr_min"] is not None
    assert m["scr_fault"]["scr_min"] is not None
    report = (out / "report.md").read_text()
    assert "| vsm_ef |" in report and "SCR" in report
    assert (out / "fig_frt.png").stat().st_size > 0 and (out / "fig_scr.png").exists()
    import vscdyn

    back = vscdyn.read_results(out / "frt_vsm_ef.csv")  # with its sidecar: units, control
    assert back.unit("ibr.4_1.p") == "MW" and back.unit("bus.4.v") == "pu"
    side = json.loads((out / "frt_vsm_ef.json").read_text())
    assert side["control"] == "vsm_ef" and side["study"] == "ibr"
    assert back.t[0] == 0.0 and back.t[-1] > side["fault"]["t_off"]
