"""Interruptions with real processes and signals: Ctrl-C and SIGTERM end with 130 / 143, the
results so far are on disk, and no worker or helper process (fork server, resource tracker)
outlives the run; after SIGKILL of the parent none survives it by more than a few seconds."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from robustlib import child_env

pytestmark = pytest.mark.skipif(not os.path.isdir("/proc/self"),
                                reason="process trees are read from /proc")

SCRIPT = str(Path(__file__).with_name("jobs_script.py"))


def _children() -> dict[int, int]:
    out = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as fh:
                    data = fh.read()
            except OSError:
                continue
            fields = data[data.rfind(")") + 2:].split()
            if fields[0] != "Z":
                out[int(d)] = int(fields[1])
    return out


def descendants(pid: int) -> set[int]:
    parent = _children()
    found, frontier = set(), {pid}
    while frontier:
        frontier = {c for c, p in parent.items() if p in frontier} - found
        found |= frontier
    return found


def alive(pids: set[int]) -> set[int]:
    live = set(_children())
    return pids & live


def wait_gone(pids: set[int], seconds: float) -> set[int]:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if not alive(pids):
            return set()
        time.sleep(0.05)
    return alive(pids)


def start(tmp_path, n=8, secs=30.0, workers=2, **env):
    out = tmp_path / "results.txt"
    proc = subprocess.Popen([sys.executable, SCRIPT, str(out), str(n), str(secs), str(workers)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=child_env(**env))
    line = proc.stdout.readline()  # "ready" once the first job is done and flushed
    assert line.strip() == "ready", proc.stderr.read()
    time.sleep(0.3)  # the other workers are inside their long jobs
    helpers = descendants(proc.pid)
    assert len(helpers) >= 2  # the workers (and with a fork server, it and the resource tracker)
    return proc, out, helpers


@pytest.mark.parametrize("sig, code, method", [(signal.SIGINT, 130, ""),
                                               (signal.SIGTERM, 143, ""),
                                               (signal.SIGINT, 130, "forkserver")])
def test_signal_ends_run_cleanly(tmp_path, sig, code, method):
    """Workers forked from the run's process (the default on Linux) or from a fork server."""
    proc, out, helpers = start(tmp_path, VSCDYN_START_METHOD=method)
    t0 = time.monotonic()
    proc.send_signal(sig)
    proc.wait(timeout=10)
    assert proc.returncode == code, proc.stderr.read()
    assert time.monotonic() - t0 < 3  # the 30-s jobs were stopped, not waited for
    assert "Traceback" not in proc.stderr.read()
    assert out.read_text().splitlines()[0].startswith("0 ")  # the finished job is on disk
    left = wait_gone(helpers, 1.0)
    assert not left, f"processes survived the run: {left}"


def test_sigkill_leaves_no_orphan(tmp_path):
    proc, _, helpers = start(tmp_path)
    proc.kill()
    proc.wait(timeout=10)
    left = wait_gone(helpers, 3.0)
    assert not left, f"orphans survived the parent's SIGKILL: {left}"


def test_sweep_cli_ctrl_c_flushes_and_resumes(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\nfunction = "smib_cct_point"\n[parameters]\n'
                    '"smib.pm" = { start = 0.5, stop = 1.0, num = 40 }\n'
                    '"smib.H" = { values = [3.0] }\n')
    out = tmp_path / "o"
    proc = subprocess.Popen([sys.executable, "-m", "vscdyn.cli", "sweep", str(spec), "--out",
                             str(out), "--workers", "2"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=child_env())
    csv = out / "results.csv"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (csv.exists() and
                                               len(csv.read_text().splitlines()) > 2):
        time.sleep(0.05)
    helpers = descendants(proc.pid)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == 130 and "Traceback" not in err and "resume" in err
    rows = csv.read_text().splitlines()
    # 40 points: with compiled kernels a point takes about 0.1 s, so a handful finish before
    # the interrupt lands and most do not
    assert 2 <= len(rows) - 1 < 40
    assert all(r.count(",") == rows[0].count(",") for r in rows)
    assert not wait_gone(helpers, 1.0)
    r = subprocess.run([sys.executable, "-m", "vscdyn.cli", "sweep", str(spec), "--out",
                        str(out), "--workers", "1", "--quiet"], capture_output=True, text=True,
                       env=child_env(), timeout=300)
    assert r.returncode == 0 and f"{len(rows) - 1} resumed" in r.stdout


def _cmdline(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as fh:
            return fh.read().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def test_paper_first_run_interrupted_leaves_no_compiler_behind(tmp_path):
    """The first run after an install (an empty kernel cache) hands its kernels to background
    compilers; Ctrl-C ends the job, its workers and those compilers."""
    pytest.importorskip("numba")
    proc = subprocess.Popen([sys.executable, "-m", "vscdyn.cli", "paper", "--out",
                             str(tmp_path / "o"), "--workers", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=child_env(VSCDYN_CACHE_DIR=str(tmp_path / "kernels")))
    deadline = time.monotonic() + 90
    seen: set[int] = set()
    while time.monotonic() < deadline:
        seen |= descendants(proc.pid)
        comp = [p for p in seen if "vscdyn.compile.background" in _cmdline(p)]
        if len(comp) >= 1 and len(seen) - len(comp) >= 2:  # compilers and workers running
            break
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.05)
    else:
        pytest.fail("no background compiler and workers seen")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == 130 and "Traceback" not in err
    left = wait_gone(seen | descendants(proc.pid), 3.0)
    assert not left, f"processes survived the run: {[(p, _cmdline(p)) for p in left]}"
