"""Each finding of the bad-input review is a test (bad input gives one clear line and exit 2,
never a traceback, a hang, an executed command or a silently wrong number)."""

from __future__ import annotations

import math
import os
import stat
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest
from robustlib import child_env, one_line_error, run_cli

import vscdyn
from vscdyn.case.toml_io import write_toml
from vscdyn.errors import CaseError, InputWarning, OutputError, ValidationError


# ------------------------------------------------------------------ no code from data
def test_sweep_spec_cannot_run_a_command(tmp_path, cli):
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\nfunction = "subprocess:run"\n[parameters]\n'
                    '"touch" = { values = [1] }\n"PWNED" = { values = [1] }\n')
    os.chdir(tmp_path)
    rc, _, err = cli("sweep", spec, "--out", tmp_path / "o", "--workers", "1")
    assert rc == 2 and one_line_error(err) and "cannot import or run code" in err
    assert not (tmp_path / "PWNED").exists()


# ------------------------------------------------------------------ numbers and times
@pytest.mark.parametrize("args, words", [
    (["--tf", "nan"], "tf = nan must be a finite"),
    (["--tf", "inf"], "tf = inf must be a finite"),
    (["--tf", "1e300"], "steps, more than the limit"),
    (["--tf", "5", "--dt", "1e-7"], "steps, more than the limit"),
    (["--tf", "5", "--dt", "10"], "larger than tf"),
    (["--tf", "5", "--dt", "-0.01"], "dt = -0.01 must be > 0"),
    (["--tf", "5", "--fault", "8,nan,1.1"], "t_on = nan"),
    (["--tf", "5", "--fault", "8,1,nan"], "t_off = nan"),
    (["--tf", "5", "--fault", "8,1,1.1,-0.1,0.01"], "r = -0.1 must be >= 0"),
    (["--tf", "5", "--fault", "8,1,9"], "outside [0, 5]"),
])
def test_bad_times_are_clear_errors_before_any_work(tmp_path, cli, args, words, deadline):
    t0 = time.perf_counter()
    rc, _, err = cli("sim", "kundur", *args, "--out", tmp_path / "x.csv", "--quiet")
    assert rc == 2 and one_line_error(err) and words in err, err
    assert time.perf_counter() - t0 < 5  # refused, not run
    assert not (tmp_path / "x.csv").exists()


def test_step_limit_can_be_raised(tmp_path, cli, deadline):
    rc, _, err = cli("sim", "smib", "--tf", "0.05", "--dt", "1e-5", "--out", tmp_path / "a.csv",
                     "--quiet", "--max-steps", "1000")
    assert rc == 2 and "limit of 1000" in err
    rc, out, _ = cli("sim", "smib", "--tf", "0.02", "--dt", "1e-5", "--out", tmp_path / "b.csv",
                     "--quiet", "--max-steps", "5000")
    assert rc == 0 and (tmp_path / "b.csv").exists()


def test_api_validates_too(deadline):
    case = vscdyn.load_case("smib")
    for tf, dt in ((math.nan, 0.01), (math.inf, 0.01), (5.0, 10.0), (1.0, 0.0)):
        with pytest.raises(ValidationError):
            vscdyn.simulate(case, tf, dt=dt)
    with pytest.raises(ValidationError, match="t_off = nan"):
        vscdyn.simulate(case, 1.0, [vscdyn.Fault("2", 0.5, math.nan)])


def test_fault_at_an_infinite_bus_warns():
    case = vscdyn.load_case("smib")  # bus 3 is held by the infinite bus
    with pytest.warns(InputWarning, match="no effect"):
        vscdyn.simulate(case, 0.3, [vscdyn.Fault("3", 0.1, 0.2)], dt=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error", InputWarning)
        vscdyn.simulate(case, 0.3, [vscdyn.Fault("2", 0.1, 0.2)], dt=0.01)


# ------------------------------------------------------------------ outputs
def test_out_onto_a_directory(tmp_path, cli):
    rc, _, err = cli("sim", "smib", "--tf", "0.1", "--out", tmp_path, "--quiet")
    assert rc == 2 and one_line_error(err) and "is a directory" in err
    assert tmp_path.is_dir()


@pytest.mark.skipif(not os.path.isdir("/sys"), reason="needs /sys (Linux)")
def test_out_into_an_unwritable_place(tmp_path, cli):
    # /sys refuses new files even to root (EACCES), like a read-only folder
    rc, _, err = cli("sim", "smib", "--tf", "0.1", "--out", "/sys/vscdyn_x.csv", "--quiet")
    assert rc == 2 and one_line_error(err) and "/sys" in err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_out_into_a_read_only_dir(tmp_path, cli):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    rc, _, err = cli("sim", "smib", "--tf", "0.1", "--out", ro / "x.csv", "--quiet")
    assert rc == 2 and one_line_error(err) and "read-only" in err


def test_out_onto_a_device_or_symlink_is_refused(tmp_path, cli):
    if os.path.exists("/dev/full"):
        rc, _, err = cli("sim", "smib", "--tf", "0.1", "--out", "/dev/full", "--quiet")
        assert rc == 2 and "not a regular file" in err
        assert stat.S_ISCHR(os.stat("/dev/full").st_mode)  # still the device
    target = tmp_path / "real.csv"
    target.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    rc, _, err = cli("sim", "smib", "--tf", "0.1", "--out", link, "--quiet")
    assert rc == 2 and "symbolic link" in err
    assert link.is_symlink() and target.read_text() == "old\n"


def test_sweep_out_that_is_a_file(tmp_path, cli):
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\ncase = "smib"\nmetric = "p0_mw"\n[parameters]\n'
                    '"fault.bus" = { values = [2] }\n')
    f = tmp_path / "afile"
    f.write_text("x")
    rc, _, err = cli("sweep", spec, "--out", f, "--workers", "1", "--quiet")
    assert rc == 2 and one_line_error(err) and "not a folder" in err


def test_output_files_follow_the_umask(tmp_path):
    from vscdyn._io import atomic_write

    old = os.umask(0o022)
    try:
        atomic_write(tmp_path / "a.txt", "x")
        os.umask(0o077)
        atomic_write(tmp_path / "b.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "a.txt").st_mode) == 0o644
    assert stat.S_IMODE(os.stat(tmp_path / "b.txt").st_mode) == 0o600


def test_stale_temporary_files_are_swept(tmp_path):
    from vscdyn._io import atomic_write

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()  # a process id that is no longer running
    stale = tmp_path / f".tmp-vscdyn.{dead.pid}.abcd1234.out.csv"
    stale.write_text("half")
    old_style = tmp_path / ".tmp-k2j3h4out.csv"  # the writer before this one
    old_style.write_text("half")
    os.utime(old_style, (time.time() - 7200, time.time() - 7200))
    live = tmp_path / f".tmp-vscdyn.{os.getpid()}.ffff0000.other.csv"  # a running writer
    live.write_text("busy")
    atomic_write(tmp_path / "out.csv", "t\n")
    assert not stale.exists() and not old_style.exists() and live.exists()


def test_failed_write_leaves_no_temporary_file(tmp_path):
    from vscdyn._io import atomic_write

    def boom(fh):
        fh.write("partial")
        raise KeyboardInterrupt

    (tmp_path / "out.csv").write_text("old")
    with pytest.raises(KeyboardInterrupt):
        atomic_write(tmp_path / "out.csv", boom)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]
    assert (tmp_path / "out.csv").read_text() == "old"


def test_output_dir_is_swapped_in_whole(tmp_path):
    from vscdyn._io import output_dir, read_marker
    from vscdyn._io.atomic import MARKER

    out = tmp_path / "study"
    out.mkdir()
    (out / "a.csv").write_text("old a")
    (out / "b.csv").write_text("old b")
    with pytest.raises(RuntimeError), output_dir(out) as new:
        (new / "a.csv").write_text("new a")
        raise RuntimeError("interrupted half-way")
    assert {p.name: p.read_text() for p in out.iterdir()} == {"a.csv": "old a",
                                                              "b.csv": "old b"}
    # a folder not written this way (a user's): the new files are moved in, nothing removed
    with output_dir(out) as new:
        (new / "a.csv").write_text("new a")
    assert {p.name: p.read_text() for p in out.iterdir() if p.name != MARKER} == {
        "a.csv": "new a", "b.csv": "old b"}
    assert read_marker(out)["files"] == ["a.csv"]  # the files of this run
    # now it is an output folder: the next run replaces it whole
    with output_dir(out) as new:
        (new / "c.csv").write_text("new c")
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "c.csv"]
    assert [p.name for p in tmp_path.iterdir()] == ["study"]  # nothing left beside it
    with pytest.raises(OutputError):
        with output_dir(out / "c.csv"):
            pass


# ------------------------------------------------------------------ encodings and pipes
@pytest.mark.parametrize("encoding, words", [("utf-16", "UTF-16"), ("latin-1", "not UTF-8")])
def test_toml_case_and_spec_in_other_encodings(tmp_path, cli, encoding, words):
    text = open(vscdyn.case.loader.BUILTIN_DIR / "smib.toml", encoding="utf-8").read()
    text = "# café\n" + text  # a non-ASCII character, so that latin-1 differs from UTF-8
    case = tmp_path / "c.toml"
    case.write_bytes(text.encode(encoding))
    rc, _, err = cli("pf", case)
    assert rc == 2 and one_line_error(err) and words in err and str(case) in err
    spec = tmp_path / "s.toml"
    spec.write_bytes('# é\n[sweep]\ncase = "smib"\nmetric = "p0_mw"\n[parameters]\n'
                     '"fault.bus" = { values = [2] }\n'.encode(encoding))
    rc, _, err = cli("sweep", spec, "--out", tmp_path / "o", "--workers", "1")
    assert rc == 2 and one_line_error(err) and words in err


def test_closed_pipe_ends_quietly():
    proc = subprocess.Popen([sys.executable, "-m", "vscdyn.cli", "pf", "kundur"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=child_env())
    proc.stdout.close()  # the reader is gone before the first line (as `| head -0`)
    err = proc.stderr.read().decode()
    proc.wait(timeout=60)
    assert "Traceback" not in err and "BrokenPipe" not in err and err.strip() == ""
    assert proc.returncode in (0, 141)


# ------------------------------------------------------------------ invalid data
def _toml(tmp_path, case, name="c.toml"):
    p = tmp_path / name
    write_toml(case, p)
    return p


def test_two_slack_buses(tmp_path, cli):
    case = vscdyn.load_case("kundur")
    pv = next(b for b in case.buses if b.kind == "PV")
    pv.kind = "slack"
    rc, _, err = cli("pf", _toml(tmp_path, case))
    assert rc == 2 and one_line_error(err) and "slack" in err and pv.name in err


def test_slack_generator_out_of_service(tmp_path, cli):
    case = vscdyn.load_case("kundur")
    slack = next(b for b in case.buses if b.kind == "slack")
    for g in case.generators:
        if g.bus == slack.name:
            g.status = False
    rc, _, err = cli("pf", _toml(tmp_path, case))
    assert rc == 2 and one_line_error(err) and f"slack bus {slack.name}" in err
    assert "out of service" in err


def test_infinite_reactance_in_toml_and_matpower(tmp_path, cli):
    case = vscdyn.load_case("kundur")
    case.branches[0].x = math.inf
    rc, _, err = cli("pf", _toml(tmp_path, case))
    assert rc == 2 and one_line_error(err) and "x = inf" in err
    src = open(os.path.join(os.path.dirname(__file__), "..", "data", "matpower",
                            "case14.m")).read()
    lines = src.splitlines()
    i = next(k for k, ln in enumerate(lines) if "mpc.branch = [" in ln) + 1
    cols = lines[i].split()
    cols[3] = "Inf"  # x of the first branch
    lines[i] = "\t".join(cols)
    m = tmp_path / "case14.m"
    m.write_text("\n".join(lines) + "\n")
    rc, _, err = cli("pf", m)
    assert rc == 2 and one_line_error(err) and "x = inf" in err


def test_raw_ending_inside_its_tail_without_q(tmp_path, cli):
    src = os.path.join(os.path.dirname(__file__), "..", "data", "kundur", "kundur.raw")
    lines = open(src).read().splitlines()
    k = next(i for i, ln in enumerate(lines) if "END OF TRANSFORMER" in ln.upper())
    cut = tmp_path / "cut.raw"
    cut.write_text("\n".join(lines[:k + 1]) + "\n")  # ends where the area data begins
    rc, _, err = cli("pf", cut)
    assert rc == 2 and one_line_error(err) and "'Q'" in err and str(cut) in err


@pytest.mark.parametrize("param, value, words", [
    ("xd1", 2.5, "xd >= xd1"), ("H", 1e300, "inertia H"), ("D", math.nan, "finite")])
def test_impossible_machine_data(tmp_path, cli, param, value, words):
    case = vscdyn.load_case("kundur_full")
    rec = next(r for r in case.dynamics if r.model == "GENROU")
    rec.params[param] = value
    rc, _, err = cli("sim", _toml(tmp_path, case), "--tf", "0.1", "--out", tmp_path / "x.csv",
                     "--quiet")
    assert rc == 2 and one_line_error(err) and words in err and rec.target in err


def test_boolean_for_a_number_in_a_sweep(tmp_path, cli, deadline):
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\ncase = "smib"\nmetric = "p0_mw"\n[parameters]\n'
                    '"gen.1_1.H" = { values = [true, false] }\n"fault.bus" = { values = [2] }\n')
    rc, _, err = cli("sweep", spec, "--out", tmp_path / "o", "--workers", "1", "--quiet")
    assert rc == 2 and one_line_error(err) and "must be a number" in err
    spec.write_text('[sweep]\ncase = "smib"\nmetric = "p0_mw"\n[parameters]\n'
                    '"sim.tf" = { values = [1e9] }\n"fault.bus" = { values = [2] }\n')
    rc, _, err = cli("sweep", spec, "--out", tmp_path / "o2", "--workers", "1", "--quiet")
    assert rc == 2 and "more than the limit" in err


@pytest.mark.parametrize("args, words", [
    (["--scenarios", ""], "names no scenario"), (["--scenarios", " , "], "names no scenario"),
    (["--workers", "0"], "not a positive integer"), (["--dt", "0.5"], "must be <= 0.02"),
    (["--dt", "nan"], "finite")])
def test_paper_options(tmp_path, cli, args, words, deadline):
    rc, _, err = cli("paper", "--out", tmp_path / "p", *args)
    assert rc == 2 and words in err
    assert not (tmp_path / "p").exists()


def test_case_error_api():
    case = vscdyn.load_case("kundur")
    case.branches[1].r = math.nan
    with pytest.raises(CaseError, match="r = nan"):
        vscdyn.power_flow(case)


def test_unexpected_error_is_one_line(tmp_path):
    # a programming error inside a command must not reach the user as a traceback
    r = run_cli("sim", "smib", "--tf", "0.1", "--out", tmp_path / "x.csv", "--fault",
                "nosuchbus,0.01,0.02")
    assert r.returncode == 2 and one_line_error(r.stderr) and "nosuchbus" in r.stderr


def test_interrupted_paper_run_leaves_the_earlier_output(tmp_path, cli, monkeypatch):
    import vscdyn.studies.paper3m as paper

    out = tmp_path / "paper_out"

    def first(out_dir, **kw):
        for name in ("report.md", "no_upfc.csv", "ef.csv"):
            (Path(out_dir) / name).write_text(f"run 1 {name}")

    def second(out_dir, **kw):
        (Path(out_dir) / "no_upfc.csv").write_text("run 2 no_upfc.csv")
        raise KeyboardInterrupt  # Ctrl-C after the first file of the new run

    monkeypatch.setattr(paper, "run_paper", first)
    assert cli("paper", "--out", out, "--quiet")[0] == 0
    monkeypatch.setattr(paper, "run_paper", second)
    rc, _, err = cli("paper", "--out", out, "--quiet")
    assert rc == 130 and "interrupted" in err
    files = {p.name: p.read_text() for p in out.iterdir() if not p.name.startswith(".")}
    assert files == {n: f"run 1 {n}" for n in ("report.md", "no_upfc.csv", "ef.csv")}
    assert [p.name for p in tmp_path.iterdir()] == ["paper_out"]  # no temporary folder left


def test_no_reader_imports_or_evaluates_code():
    """No code from data: the package imports modules only by fixed names."""
    import re

    src = Path(vscdyn.__file__).parent
    pattern = re.compile(r"\b(import_module|__import__|eval|exec)\(")
    allowed = {("models/converters/__init__.py", 'importlib.import_module(f"{__name__}.upfc")'),
               ("analysis/errors.py", "return importlib.import_module(module)"),
               # the job pool's preload: modules of this package named by the calling code
               ("jobs/_local.py", "importlib.import_module(mod)"),
               # the study's lazy names: a fixed table of its own modules
               ("studies/paper3m/__init__.py",
                "return getattr(importlib.import_module(_WHERE[name], __name__), name)")}
    found = set()
    for p in src.rglob("*.py"):
        for line in p.read_text(encoding="utf-8").splitlines():
            if pattern.search(line) and not line.lstrip().startswith("#"):
                found.add((p.relative_to(src).as_posix(), line.strip()))
    assert {f for f in found if f not in allowed} == set()


@pytest.mark.parametrize("sweep, params, words", [
    ('function = ""', '"x" = { values = [1] }', "is empty"),
    ('function = "damped_oscillator_metrics"',
     '"osc.sigma" = { start = 0.1, stop = 1.0, num = 99999999999999999999 }', "more than"),
    ('function = "damped_oscillator_metrics"',
     '"osc.sigma" = { start = 0.1, stop = 1.0, num = 2000 }\n'
     '"osc.freq_hz" = { start = 0.1, stop = 1.0, num = 2000 }', "4000000 points")])
def test_sweep_specs_found_by_fuzzing(tmp_path, sweep, params, words, deadline):
    from vscdyn.analysis.errors import SweepSpecError
    from vscdyn.analysis.sweep import load_spec

    spec = tmp_path / "s.toml"
    spec.write_text(f"[sweep]\n{sweep}\n[parameters]\n{params}\n")
    with pytest.raises(SweepSpecError, match=words) as exc:
        load_spec(spec)
    assert str(spec) in str(exc.value)


def test_two_machine_records_for_one_generator(tmp_path, cli):
    case = vscdyn.load_case("kundur_full")
    rec = next(r for r in case.dynamics if r.model == "GENROU")
    case.dynamics.append(type(rec)(rec.model, rec.target, dict(rec.params)))
    path = _toml(tmp_path, case)
    rc, _, err = cli("sim", path, "--tf", "0.1", "--out", tmp_path / "x.csv", "--quiet")
    assert rc == 2 and one_line_error(err) and str(path) in err and rec.target in err


def test_andes_line_tap_out_of_range(tmp_path, cli):
    """Found by the fuzz bench (xlsx): a tap of 1e300 overflowed when squared."""
    import json

    src = Path(__file__).resolve().parents[1] / "data" / "andes" / "kundur" / "kundur_full.json"
    data = json.loads(src.read_text())
    data["Line"][0]["tap"] = 1e300
    path = tmp_path / "k.json"
    path.write_text(json.dumps(data))
    rc, _, err = cli("pf", path)
    assert rc == 2 and one_line_error(err) and "tap" in err and str(path) in err
