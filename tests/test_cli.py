"""The command line, as a user runs it: outputs, formats and error messages."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from vscdyn.cli import main

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "vscdyn.cli", *args], capture_output=True,
                          text=True, cwd=ROOT)


def test_pf_json_contract(capsys):
    assert main(["pf", "wscc9", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["converged"] is True and d["iterations"] >= 1
    buses = {b["name"]: b for b in d["buses"]}
    assert set(buses) == {str(i) for i in range(1, 10)}
    # published WSCC 9-bus solution (Anderson & Fouad; Sauer & Pai table 7.1)
    assert abs(buses["5"]["v"] - 0.9956) < 1e-4
    assert abs(buses["5"]["angle_deg"] - (-3.9888)) < 1e-2
    gens = {g["name"]: g for g in d["generators"]}
    g1 = [g for n, g in gens.items() if n.startswith("1")][0]
    assert abs(g1["p_mw"] - 71.6) < 0.1


def test_sim_writes_contract_csv(tmp_path, capsys):
    out = tmp_path / "out.csv"
    rc = main(["sim", "kundur", "--tf", "2", "--dt", "0.01", "--fault", "8,1.0,1.1",
               "--out", str(out), "--quiet"])
    assert rc == 0
    df = pd.read_csv(out)
    assert df.columns[0] == "t"
    for g in ("1_1", "2_1", "3_1", "4_1"):
        for q in ("delta", "omega", "p", "q"):
            assert f"gen.{g}.{q}" in df.columns
    assert "bus.8.v" in df.columns and "bus.8.angle" in df.columns
    assert df["t"].iloc[-1] == 2.0
    # the fault depresses bus 8 while it is on, and the initial point is flat
    on = (df["t"] > 1.0) & (df["t"] < 1.1)
    assert df.loc[on, "bus.8.v"].max() < 0.05
    assert np.ptp(df.loc[df["t"] < 1.0, "gen.1_1.omega"]) < 1e-9


def test_unknown_fault_bus_is_a_clear_error():
    p = run("sim", "kundur", "--tf", "1", "--fault", "99,0.1,0.2", "--out", "x.csv")
    assert p.returncode == 2
    assert "unknown bus '99'" in p.stderr and "Traceback" not in p.stderr


def test_malformed_fault_argument():
    p = run("sim", "kundur", "--tf", "1", "--fault", "8,abc,0.2", "--out", "x.csv")
    assert p.returncode == 2 and "--fault" in p.stderr and "Traceback" not in p.stderr


def test_unknown_case_name():
    p = run("pf", "no_such_case")
    assert p.returncode == 2 and "no_such_case" in p.stderr and "Traceback" not in p.stderr


def test_truncated_raw_names_file_and_line(tmp_path):
    raw = (ROOT / "tests" / "data" / "kundur" / "kundur.raw").read_text().splitlines()
    bad = tmp_path / "bad.raw"
    bad.write_text("\n".join(raw[:12]) + "\n")
    p = run("pf", str(bad))
    assert p.returncode == 2 and "bad.raw" in p.stderr and "Traceback" not in p.stderr


def test_eig_json(capsys):
    assert main(["eig", "kundur", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    modes = d["modes"]
    assert all({"real", "imag", "freq_hz", "damping", "participation"} <= set(m) for m in modes)
    em = [m for m in modes if m["imag"] > 0 and 0.1 < m["freq_hz"] < 3]
    assert len(em) == 3  # one inter-area and two local modes in the two-area system


def test_paper_options_reach_the_run(tmp_path):
    """--machines, --dt, --scenarios and --no-dt-check are what metrics.json records."""
    out = tmp_path / "p"
    rc = main(["paper", "--scenarios", "no_upfc", "--machines", "classical", "--dt", "0.02",
               "--no-damping",
               "--no-dt-check", "--workers", "1", "--quiet", "--out", str(out)])
    assert rc == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["machines"] == "classical"
    assert m["settings"]["dt_s"] == 0.02
    assert list(m["scenarios"]) == ["no_upfc"]
    assert "dt_check" not in m
    assert (out / "no_upfc.csv").exists() and not (out / "ef.csv").exists()


def test_paper_unknown_scenario_is_a_clear_error(tmp_path, capsys):
    rc = main(["paper", "--scenarios", "no_upfc,bogus", "--out", str(tmp_path / "p")])
    assert rc == 2
    err = capsys.readouterr().err
    assert "unknown scenario 'bogus'" in err and "no_upfc, ef" in err


def test_program_exit_runs_atexit_and_flushes_every_line(tmp_path):
    """The program (`vscdyn.cli.run`) ends without the interpreter's teardown: the exit
    handlers must still run, the whole of stdout arrive (a pipe, block-buffered), and the exit
    code be main's."""
    script = tmp_path / "prog.py"
    script.write_text(
        "import atexit, sys\n"
        "atexit.register(lambda: print('exit handler ran', file=sys.stderr))\n"
        "sys.argv = ['vscdyn', 'pf', 'wscc9', '--json']\n"
        "from vscdyn.cli import run\n"
        "run()\n"
        "print('not reached')\n")
    p = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)  # complete JSON: nothing lost in the buffer
    assert d["converged"] is True and "not reached" not in p.stdout
    assert "exit handler ran" in p.stderr
    bad = run("pf", "no_such_case_anywhere")
    assert bad.returncode == 2 and "error" in bad.stderr
