"""The reproduction writes its files; metrics and reductions are consistent with the CSVs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vscdyn.analysis.metrics import reduction_pct, swing_metrics
from vscdyn.studies.paper3m import run_paper


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    d = tmp_path_factory.mktemp("paper")
    m = run_paper(d, progress=False, machines="classical", tf=3.0,
                  scenarios=["no_upfc", "ef", "r0"], check_dt=False, workers=1, damping=False)
    return d, m


def test_files(out):
    d, _ = out
    for f in ("metrics.json", "report.md", "no_upfc.csv", "ef.csv", "r0.csv", "fig5.png",
              "fig6.png", "fig7.png", "fig8.png", "fig9.png", "fig_upfc_vdc.png",
              "fig_upfc_injection.png", "fig_upfc_currents.png", "fig_upfc_energy.png"):
        assert (d / f).stat().st_size > 0, f
    assert not list(d.glob(".tmp-*"))  # atomic writes leave no temporary files


def test_metrics_structure_and_values(out):
    d, m = out
    on_disk = json.loads((d / "metrics.json").read_text())
    assert on_disk["scenarios"].keys() == {"no_upfc", "ef", "r0"}
    for name in ("no_upfc", "ef"):
        for g in ("G1", "G2"):
            row = on_disk["scenarios"][name][g]
            for key in ("p0_mw", "fault_dip_mw", "first_negative_swing_mw", "settling_time_s",
                        "damping_ratio", "frequency_hz"):
                assert key in row
    assert on_disk["scenarios"]["ef"]["G1"]["p0_mw"] == pytest.approx(130.3, abs=1e-6)
    assert on_disk["paper"]["first_negative_swing_reduction_pct"] == {"G1": 58.0, "G2": 60.0}
    assert "w_clear" in on_disk["scenarios"]["ef"]["energy"]
    # recompute one metric and one reduction from the CSVs (independently of the runner)
    fns = {}
    for name in ("no_upfc", "ef"):
        data = np.genfromtxt(d / f"{name}.csv", delimiter=",", names=True)
        fns[name] = swing_metrics(data["t"], data["genG1p"], 1.0, 1.15)[
            "first_negative_swing_mw"]
        assert on_disk["scenarios"][name]["G1"]["first_negative_swing_mw"] == pytest.approx(
            fns[name], rel=1e-6)
    red = on_disk["reductions_pct"]["ef"]["G1"]["first_negative_swing"]
    assert red == pytest.approx(reduction_pct(fns["no_upfc"], fns["ef"]), rel=1e-6)


def test_csv_columns(out):
    d, _ = out
    header = (d / "ef.csv").read_text().splitlines()[0].split(",")
    for col in ("t", "gen.G1.p", "gen.G2.p", "line.L4.p"):
        assert col in header
    for q in ("i_dsh", "i_qsh", "i_ds", "i_qs", "vdc", "v_inj", "w", "dw", "w_err"):
        assert f"upfc.U1.{q}" in header
    for q in ("w_kin", "w_pot", "w"):  # the system's transient energy
        assert f"system.{q}" in header
    # line L4's power at its bus-9/node-10 end: with the UPFC it is the UPFC's p_line
    data = np.genfromtxt(d / "ef.csv", delimiter=",", names=True)
    assert np.allclose(data["lineL4p"], data["upfcU1p_line"], atol=1e-6)


def test_report(out):
    d, _ = out
    text = (d / "report.md").read_text()
    assert "| first negative swing of G1 reduced | 58 % |" in text
    assert "E4" in text and "reproduced?" in text


def test_damping_scenarios_in_the_main_job(tmp_path):
    """run_paper runs the damping scenarios by default, in its own pool: their CSVs, the
    damping metrics (reusing no_upfc and ef, not running them twice) and the report's rows."""
    m = run_paper(tmp_path, progress=False, machines="classical", tf=3.0,
                  scenarios=["no_upfc", "ef"], check_dt=False, workers=2)
    for f in ("ef_tef.csv", "ef_pod.csv", "pi_tef.csv", "ef_tef_series.csv",
              "damping_metrics.json", "fig_damping_p.png", "fig_tuning.png",
              "fig_tuning_shunt.png"):
        assert (tmp_path / f).stat().st_size > 0, f
    # r0 was not run: its figures are not drawn and its claims are "not run"
    assert not (tmp_path / "fig8.png").exists() and not (tmp_path / "fig9.png").exists()
    dm = json.loads((tmp_path / "damping_metrics.json").read_text())
    assert set(dm["scenarios"]) == {"no_upfc", "ef", "ef_tef", "ef_tef_series", "ef_pod",
                                    "pi_tef"}
    # the reused runs are the main job's: same first negative swing as metrics.json
    for n in ("no_upfc", "ef"):
        assert dm["scenarios"][n]["G1"]["first_negative_swing_mw"] == pytest.approx(
            m["scenarios"][n]["G1"]["first_negative_swing_mw"], rel=1e-12)
    text = (tmp_path / "report.md").read_text()
    assert "| G1: improvement smaller with r = 0 (figs. 8-9) | yes | not run | - | not run |" \
        in text
    assert "## Damping control of the UPFC" in text
    assert "| ef_tef | G1 |" in text and "| pi_tef | G2 |" in text
    assert "Why the G2 goal is out of reach" in text
    # the headline pointer sits before the "Why" section, once, also after a second append
    from vscdyn.studies.paper3m.damping_report import append_report

    append_report(str(tmp_path), dm)
    text = (tmp_path / "report.md").read_text()
    assert text.count("Beyond the paper: ") == 1
    assert text.index("Beyond the paper: ") < text.index("## Why (or why not)")


def test_scenario_csv_is_a_self_describing_results_file(out):
    """Each scenario's CSV has a sidecar (units, the run, the fault's log, the scenario) and
    reads back as any ``vscdyn sim`` output."""
    import vscdyn

    d, m = out
    back = vscdyn.read_results(d / "ef.csv")
    side = json.loads((d / "ef.json").read_text())
    assert side["scenario"] == "ef" and side["study"] == "paper3m"
    assert side["status"] == m["scenarios"]["ef"]["status"] == "completed"
    assert side["run"]["dt"] == 0.01 and side["run"]["tf"] == 3.0
    assert side["event_log"] == ["t=1.0000s: fault on at bus 5",
                                 "t=1.1500s: fault cleared at bus 5"]
    assert back.unit("gen.G1.p") == "MW" and back.unit("t") == "s"
    assert back.unit("line.L4.p") == "MW" and back.unit("upfc.U1.vdc") != ""
    # the series the metrics were computed from (written to 10 significant digits)
    lp = back["line.L4.p"]
    assert lp[0] == pytest.approx(m["scenarios"]["ef"]["line_L4"]["p0_mw"], rel=1e-9)
    later = lp[back.t > 1.15 + 1e-9]
    assert np.ptp(later) == pytest.approx(
        m["scenarios"]["ef"]["line_L4"]["p_range_mw_first_4s_after_clearing"], rel=1e-8)
