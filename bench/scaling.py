#!/usr/bin/env python
"""How the cost grows with the grid: vscdyn and ANDES on synthetic cases of 1k-10k buses.

    python bench/scaling.py [--sizes 1000,2000,5000,10000] [--tf 5] [--andes-tf 2]
                            [--andes-timeout 900] [--no-andes] [--json out.json]

For each size, :mod:`synthetic_grid` (this directory) writes the raw + dyr files into a
temporary directory; each tool runs them in a fresh process (so that the peak memory is that
run's): parse, power flow, initialisation, then a simulation at the fixed step 1/120 s with a
three-phase fault (each tool's default fault impedance) at a load
bus near the lattice centre from 1.0 to 1.1 s. Reported per size and tool: the seconds of
the time-domain run per simulated second (wall and CPU; for vscdyn the integration loop,
timed from its first to its last step through the ``progress`` callback, as ANDES'
``TDS.run``; ``simulate_*_s`` in the JSON add the per-call set-up such as copying the case),
the setup time (parse + power flow + initialisation), the peak resident memory of the
process (``ru_maxrss``), and at the end the growth exponent ``b`` of ``time per simulated
second ~ buses^b`` fitted by least squares over the sizes that ran.

ANDES (``ANDES_PYTHON``, default /work/venvs/andes/bin/python; GPL, an external program)
runs ``--andes-tf`` simulated seconds (shorter than vscdyn's ``--tf`` to bound its time; the
figures are per simulated second) and is stopped after ``--andes-timeout`` seconds: a
stopped run is reported as such. The machine's load average is printed with each row.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def worker(raw: str, dyr: str, bus: int, tf: float) -> dict:
    """One vscdyn run in this process (called with ``--worker``)."""
    import resource

    import vscdyn

    t0 = time.perf_counter()
    case = vscdyn.load_case(raw, dyr=dyr)
    built = vscdyn.prepare(case)
    setup = time.perf_counter() - t0
    ev = [vscdyn.Fault(bus=str(bus), t_on=1.0, t_off=1.1)]
    marks = []

    def progress(t: float) -> None:  # the integration loop's own time, without set-up/copies
        marks.append((time.perf_counter(), time.process_time(), t))

    w0, c0 = time.perf_counter(), time.process_time()
    res = vscdyn.simulate(built, tf, ev, dt=1 / 120, progress=progress)
    total_wall, total_cpu = time.perf_counter() - w0, time.process_time() - c0
    span = marks[-1][2] - marks[0][2]  # simulated seconds between the first and last step
    wall = (marks[-1][0] - marks[0][0]) * tf / span
    cpu = (marks[-1][1] - marks[0][1]) * tf / span
    ev_ = built.system.evaluator
    return {"ok": res.status == "completed", "status": res.status, "setup_s": setup,
            "wall_s": wall, "cpu_s": cpu, "simulate_wall_s": total_wall,
            "simulate_cpu_s": total_cpu, "tf": tf, "n_vars": built.system.nz,
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "steps": res.stats["steps"], "newton_iters": res.stats["newton_iters"],
            "nlu": res.stats["nlu"],
            "compiled": [] if ev_ is None else sorted(built.system.blocks[j].model.name
                                                      for j in ev_.kernels),
            "lu": None if ev_ is None else ev_.lu_kind,
            # the KLU binding and its factorisations (fresh / refactored / refactor rejected)
            "klu": None if ev_ is None or ev_._klu is None else
            {"binding": type(ev_._klu).__name__, "ordering": getattr(ev_._klu, "ordering", "amd"),
             **getattr(ev_._klu, "counts", {})}}


def run_vscdyn(raw: Path, dyr: Path, bus: int, tf: float) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")])
    p = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", str(raw),
                        str(dyr), str(bus), str(tf)], capture_output=True, text=True, env=env)
    try:
        return json.loads(p.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        return {"ok": False, "error": p.stderr[-400:]}


def run_andes(raw: Path, dyr: Path, bus: int, tf: float, timeout: float) -> dict:
    py = os.environ.get("ANDES_PYTHON", "/work/venvs/andes/bin/python")
    if not Path(py).exists():
        return {"ok": False, "error": f"no ANDES interpreter at {py}"}
    code = (
        "import json, resource, sys, time\n"
        f"sys.path.insert(0, {str(HERE)!r})\n"
        "from andes_peer import run_peer\n"
        "t0 = time.perf_counter()\n"
        f"r = run_peer({str(raw)!r}, {str(dyr)!r}, tf={tf}, tstep=1/120, fault_bus={bus},"
        " t_on=1.0, t_off=1.1, repeat=1, warmup=False)\n"
        "r['total_s'] = time.perf_counter() - t0\n"
        "r['peak_mb'] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024\n"
        "print(json.dumps(r))\n")
    t0 = time.perf_counter()
    try:
        p = subprocess.run([py, "-c", code], capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"ok": False, "error": f"stopped after {timeout:.0f} s", "timeout": True,
                "elapsed_s": time.perf_counter() - t0}
    try:
        r = json.loads(p.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        return {"ok": False, "error": p.stderr[-400:]}
    r.setdefault("ok", True)
    return r


def fit_exponent(sizes: list[int], values: list[float]) -> float:
    """Least-squares slope of log(value) against log(size)."""
    pts = [(math.log(s), math.log(v)) for s, v in zip(sizes, values, strict=True)
           if v and v > 0 and math.isfinite(v)]
    if len(pts) < 2:
        return float("nan")
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx


def main(argv=None) -> int:
    if argv is None and len(sys.argv) > 1 and sys.argv[1] == "--worker":
        raw, dyr, bus, tf = sys.argv[2:6]
        print(json.dumps(worker(raw, dyr, int(bus), float(tf))))
        return 0
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="1000,2000,5000,10000")
    ap.add_argument("--tf", type=float, default=5.0)
    ap.add_argument("--andes-tf", type=float, default=2.0)
    ap.add_argument("--andes-timeout", type=float, default=900.0)
    ap.add_argument("--no-andes", action="store_true")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json")
    a = ap.parse_args(argv)
    sys.path.insert(0, str(HERE))
    from synthetic_grid import make

    rows = []
    print(f"{'buses':>6} {'vars':>6} {'load':>5} | {'vscdyn s/s':>10} {'cpu s/s':>8} "
          f"{'setup s':>8} {'peak MB':>8} | {'ANDES s/s':>10} {'cpu s/s':>8} {'setup s':>8} "
          f"{'peak MB':>8} | {'A/v wall':>8} {'A/v cpu':>8}")
    with tempfile.TemporaryDirectory(prefix="vscdyn-synth-") as tmp:
        for n in [int(x) for x in a.sizes.split(",")]:
            raw, dyr, bus = make(n, Path(tmp), a.seed)
            load = os.getloadavg()[0]
            ours = run_vscdyn(raw, dyr, bus, a.tf)
            peer = ({"ok": False, "error": "not run"} if a.no_andes
                    else run_andes(raw, dyr, bus, a.andes_tf, a.andes_timeout))
            v_ps = ours["wall_s"] / ours["tf"] if ours.get("ok") else float("nan")
            c_ps = ours["cpu_s"] / ours["tf"] if ours.get("ok") else float("nan")
            a_ps = peer["tds_wall_s"] / a.andes_tf if peer.get("ok") else float("nan")
            a_cps = peer["tds_cpu_s"] / a.andes_tf if peer.get("ok") else float("nan")
            a_setup = float(peer.get("setup_s", float("nan")))
            print(f"{n:6d} {ours.get('n_vars', 0):6d} {load:5.1f} | {v_ps:10.3f} {c_ps:8.3f} "
                  f"{ours.get('setup_s', float('nan')):8.2f} {ours.get('peak_mb', 0):8.0f} | "
                  f"{a_ps:10.3f} {a_cps:8.3f} {a_setup:8.2f}"
                  f" {peer.get('peak_mb', float('nan')):8.0f} | {a_ps / v_ps:8.2f}"
                  f" {a_cps / c_ps:8.2f}"
                  + ("" if ours.get("ok") else f"  [vscdyn: {ours.get('error', '')[-200:]}]")
                  + ("" if peer.get("ok") or a.no_andes
                     else f"  [ANDES: {peer.get('error', '')[-120:]}]"), flush=True)
            rows.append({"buses": n, "load": load, "vscdyn": ours, "andes": peer,
                         "vscdyn_s_per_s": v_ps, "vscdyn_cpu_s_per_s": c_ps,
                         "andes_s_per_s": a_ps, "andes_cpu_s_per_s": a_cps})
    sizes = [r["buses"] for r in rows]
    bw = fit_exponent(sizes, [r["vscdyn_s_per_s"] for r in rows])
    bc = fit_exponent(sizes, [r["vscdyn_cpu_s_per_s"] for r in rows])
    ba = fit_exponent(sizes, [r["andes_s_per_s"] for r in rows])
    bac = fit_exponent(sizes, [r["andes_cpu_s_per_s"] for r in rows])
    print(f"growth exponent (time per simulated second ~ buses^b): vscdyn wall {bw:.2f}, "
          f"CPU {bc:.2f}; ANDES wall {ba:.2f}, CPU {bac:.2f} (over the sizes that ran)")
    if a.json:
        Path(a.json).write_text(json.dumps({"rows": rows, "exponent_vscdyn_wall": bw,
                                            "exponent_vscdyn_cpu": bc,
                                            "exponent_andes": ba,
                                            "exponent_andes_cpu": bac}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
