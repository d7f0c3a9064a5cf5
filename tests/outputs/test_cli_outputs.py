"""The command line's outputs: every option of sim, pf, eig, plot, convert and --version."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import vscdyn
from vscdyn._cli_options import events_of
from vscdyn.cli import INTEGRATOR_NAMES, build_parser, main
from vscdyn.sim.integrator import INTEGRATORS
from vscdyn.sim.results import read_results

ROOT = Path(__file__).resolve().parents[2]
KUNDUR = ROOT / "tests" / "data" / "kundur"


def run(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "vscdyn.cli", *args], capture_output=True,
                          text=True, cwd=ROOT, **kw)


def test_version_matches_the_package_metadata():
    p = run("--version")
    text = (ROOT / "pyproject.toml").read_text()
    version = re.search(r'^version = "([^"]+)"', text, re.M).group(1)
    assert p.returncode == 0 and p.stdout.strip() == f"vscdyn {version}"
    assert vscdyn.__version__ == version


def test_help_shows_units_and_defaults():
    parser = build_parser()
    sub = parser._subparsers._group_actions[0].choices
    for name in ("pf", "sim", "eig", "plot", "convert"):
        for act in sub[name]._actions:
            if act.dest != "help":
                assert act.help, f"{name} {act.option_strings or act.dest} has no help text"
    text = sub["sim"].format_help()
    assert "time step (s) (default: 0.01)" in text and "(default: trbdf2)" in text
    assert "end time (s)" in text
    assert set(INTEGRATOR_NAMES) == set(INTEGRATORS)


def test_sim_bar_command_writes_png_and_sidecar(tmp_path):
    out = tmp_path / "x.csv"
    assert main(["sim", "kundur", "--tf", "5", "--fault", "8,1,1.1", "--plot", "gen.*.omega",
                 "--out", str(out), "--quiet"]) == 0
    png = (tmp_path / "x.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    side = json.loads((tmp_path / "x.json").read_text())
    assert side["units"]["gen.1_1.omega"] == "pu" and side["units"]["gen.1_1.p"] == "MW"
    assert side["run"]["events"][0]["type"] == "Fault"


def test_event_options_make_the_api_events():
    args = build_parser().parse_args(
        ["sim", "kundur", "--tf", "5", "--out", "x.csv", "--trip-line", "7_8_1,1.0,3.0",
         "--trip-line", "8_9_2,2", "--trip-gen", "4_1,4", "--step", "exc.1_1.vref,1,0.05",
         "--step", "gov.1_1.pref,2,=0.8", "--fault", "8,1,1.1,0,0.01"])
    assert events_of(args) == [
        vscdyn.Fault(bus="8", t_on=1.0, t_off=1.1, r=0.0, x=0.01),
        vscdyn.LineTrip("7_8_1", t=1.0, t_reclose=3.0), vscdyn.LineTrip("8_9_2", t=2.0),
        vscdyn.GeneratorTrip("4_1", t=4.0),
        vscdyn.SetpointStep("exc.1_1.vref", t=1.0, delta=0.05),
        vscdyn.SetpointStep("gov.1_1.pref", t=2.0, value=0.8)]


@pytest.mark.parametrize("opt,text,msg", [
    ("--trip-line", "7_8_1", "expected NAME,T or NAME,T,T_RECLOSE"),
    ("--trip-line", "7_8_1,x", "with numbers after the name"),
    ("--trip-gen", "4_1,1,2", "expected NAME,T"),
    ("--step", "exc.1_1.vref,1", "expected PATH,T,DELTA"),
    ("--trip-line", "nope,1", "unknown branch 'nope'"),
    ("--trip-gen", "9_9,1", "unknown generator '9_9'"),
])
def test_bad_event_options_are_one_line_errors(opt, text, msg):
    p = run("sim", "kundur", "--tf", "2", opt, text, "--out", "/tmp/never.csv", "--quiet")
    assert p.returncode == 2 and msg in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_trip_line_and_generator_same_as_api(tmp_path):
    out = tmp_path / "t.npz"
    assert main(["sim", "kundur", "--tf", "3", "--trip-line", "7_8_1,1.0,2.0", "--trip-gen",
                 "4_1,2.5", "--out", str(out), "--quiet", "--vars", "gen.*.p"]) == 0
    back = read_results(out)
    api = vscdyn.simulate(vscdyn.load_case("kundur"), 3.0,
                          [vscdyn.LineTrip("7_8_1", t=1.0, t_reclose=2.0),
                           vscdyn.GeneratorTrip("4_1", t=2.5)])
    assert back.names == [f"gen.{g}.p" for g in ("1_1", "2_1", "3_1", "4_1")]
    for n in back.names:
        assert np.array_equal(back[n], api[n])
    assert back.event_times == [1.0, 2.0, 2.5]
    after = back.t > 2.5
    assert np.all(back["gen.4_1.p"][after] == 0)  # a tripped machine delivers nothing
    assert back.meta["event_log"][0] == "t=1.0000s: branch 7_8_1 tripped"


def test_setpoint_step(tmp_path):
    out = tmp_path / "s.csv"
    assert main(["sim", "kundur_full", "--tf", "2", "--step", "exc.1_1.vref,0.5,0.05",
                 "--vars", "gen.1_1.q", "--out", str(out), "--quiet"]) == 0
    back = read_results(out)
    q = back["gen.1_1.q"]
    # a higher voltage reference raises the machine's reactive output
    assert q[-1] > q[0] + 5.0 and np.ptp(q[back.t < 0.5]) < 1e-6
    assert "exc.1_1.vref set to" in back.meta["event_log"][0]


@pytest.mark.parametrize("fmt", ["parquet", "npz", "csv"])
def test_format_vars_degrees(tmp_path, fmt):
    out = tmp_path / "f.dat"
    assert main(["sim", "kundur", "--tf", "1.5", "--fault", "8,1,1.1", "--format", fmt,
                 "--vars", "gen.*.delta", "--vars", "bus.8.*", "--degrees", "--out", str(out),
                 "--quiet"]) == 0
    back = read_results_as(out, fmt)
    assert back.names == ["bus.8.v", "bus.8.angle"] + [f"gen.{g}.delta"
                                                      for g in ("1_1", "2_1", "3_1", "4_1")]
    assert back.unit("bus.8.angle") == "deg" and back.unit("gen.1_1.delta") == "deg"
    api = vscdyn.simulate(vscdyn.load_case("kundur"), 1.5,
                          [vscdyn.Fault(bus="8", t_on=1.0, t_off=1.1)])
    np.testing.assert_allclose(back["gen.2_1.delta"], np.rad2deg(api["gen.2_1.delta"]),
                               rtol=1e-9)


def read_results_as(path: Path, fmt: str):
    """A file named .dat read by its format (copied to the suffix read_results expects)."""
    target = path.with_suffix("." + fmt)
    target.write_bytes(path.read_bytes())  # the sidecar f.json serves both names
    return read_results(target)


def test_format_and_suffix_must_agree(tmp_path):
    p = run("sim", "kundur", "--tf", "1", "--format", "npz", "--out", str(tmp_path / "a.csv"),
            "--quiet")
    assert p.returncode == 2 and "disagree" in p.stderr


def test_pf_branch_flows_balance(capsys):
    assert main(["pf", "kundur", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    case = vscdyn.load_case("kundur")
    assert [b["name"] for b in d["branches"]] == [b.name for b in case.branches]
    for b in d["branches"]:
        assert b["loss_mw"] == pytest.approx(b["pf_mw"] + b["pt_mw"], abs=1e-9)
    assert sum(b["loss_mw"] for b in d["branches"]) == pytest.approx(d["losses_mw"])
    # energy balance: generation = load + shunt conductance + branch losses
    pf = vscdyn.power_flow(case)
    v = {n: abs(x) for n, x in zip(pf.bus_names, pf.V, strict=True)}
    load = sum(ld.p_mw for ld in case.loads if ld.status)
    shunt = sum(sh.g_mw * v[sh.bus] ** 2 for sh in case.shunts if sh.status)
    gen = sum(g["p_mw"] for g in d["generators"])
    assert gen == pytest.approx(load + shunt + d["losses_mw"], abs=1e-5)
    assert main(["pf", "kundur"]) == 0
    text = capsys.readouterr().out
    assert "P from (MW)" in text and "total losses:" in text
    assert all(b.name in text for b in case.branches)


def test_eig_zero_mode_and_electromechanical(capsys):
    assert main(["eig", "kundur"]) == 0
    lines = capsys.readouterr().out.splitlines()
    zero = [ln for ln in lines if "zero mode" in ln]
    assert len(zero) == 2 and all(" -   " not in ln.split("zero")[0][:12] for ln in zero)
    assert not any("-1.0000" in ln for ln in lines)  # a zero mode is not shown as unstable
    assert main(["eig", "kundur_full", "--electromechanical", "--json"]) == 0
    modes = json.loads(capsys.readouterr().out)["modes"]
    assert modes and all(0.1 <= m["freq_hz"] <= 3.0 and m["imag"] > 0 for m in modes)
    eig = vscdyn.eigenanalysis(vscdyn.load_case("kundur_full"))
    every = [m for m in eig.modes if m["imag"] > 0 and 0.1 <= abs(m["imag"]) / 2 / np.pi <= 3]
    assert len(modes) == len(every)


def test_eig_closed_pipe_ends_quietly():
    p = subprocess.run(f"{sys.executable} -m vscdyn.cli eig kundur_full | head -2", shell=True,
                       capture_output=True, text=True, cwd=ROOT)
    assert len(p.stdout.splitlines()) == 2
    assert "Traceback" not in p.stderr and "BrokenPipe" not in p.stderr


def test_eig_plot(tmp_path):
    assert main(["eig", "kundur", "--plot", str(tmp_path / "e.png")]) == 0
    assert (tmp_path / "e.png").read_bytes()[:4] == b"\x89PNG"


def test_plot_command(tmp_path):
    out = tmp_path / "r.csv"
    assert main(["sim", "kundur", "--tf", "1.5", "--fault", "8,1,1.1", "--out", str(out),
                 "--quiet"]) == 0
    assert main(["plot", str(out), "gen.*.omega", "bus.8.v", "--save",
                 str(tmp_path / "f.png"), "--degrees"]) == 0
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"
    assert main(["plot", str(out), "gen.*.delta"]) == 0
    assert (tmp_path / "r.png").exists()  # default: beside the data
    p = run("plot", str(out), "gen.*.nothing")
    assert p.returncode == 2 and "no series matches 'gen.*.nothing'" in p.stderr


def test_convert_psse_reads_back_to_the_same_runs(tmp_path):
    out = tmp_path / "k.toml"
    raw, dyr = str(KUNDUR / "kundur.raw"), str(KUNDUR / "kundur_full_notoggle.dyr")
    assert main(["convert", raw, "--dyr", dyr, "-o", str(out)]) == 0
    assert out.read_text().startswith("# converted by vscdyn")
    a, b = vscdyn.load_case(raw, dyr=dyr), vscdyn.load_case(str(out))
    assert np.array_equal(vscdyn.power_flow(a).V, vscdyn.power_flow(b).V)
    ev = [vscdyn.Fault(bus="8", t_on=0.5, t_off=0.6)]
    ra, rb = vscdyn.simulate(a, 1.5, ev), vscdyn.simulate(b, 1.5, ev)
    assert ra.names == rb.names
    for n in ra.names:
        assert np.array_equal(ra[n], rb[n]), n
    p = run("convert", raw, "-o", str(tmp_path / "k.json"))
    assert p.returncode == 2 and ".toml" in p.stderr


def test_convert_matpower(tmp_path):
    src = str(ROOT / "tests" / "data" / "matpower" / "case14.m")
    out = tmp_path / "c14.toml"
    assert main(["convert", src, "-o", str(out)]) == 0
    a, b = vscdyn.power_flow(vscdyn.load_case(src)), vscdyn.power_flow(vscdyn.load_case(str(out)))
    assert np.array_equal(a.V, b.V)
