#!/usr/bin/env python
"""vscdyn against ANDES on the same PSS/E files, same end time, same fixed step, in one run.

    python bench/engine_vs_andes.py [--cases kundur_gencls,kundur_full,...] [--tstep 0.008333]

ANDES runs in its own virtual environment (it is GPL and never imported by vscdyn): set
``ANDES_PYTHON`` to its interpreter (default /work/venvs/andes/bin/python; create one with
``python -m venv venv-andes && venv-andes/bin/pip install andes``). Both sides time only the
time-domain run, after parsing, power flow and initialisation; each side's best of ``--repeat``
(3 by default: the best of three after a warm-up).
It prints one row per case: both wall times, the ratio ANDES / vscdyn and vscdyn's work counters,
plus a profile summary of vscdyn's run on the first case (``--profile``).

vscdyn is timed twice on the same built case: with the compiled evaluator (numba kernels,
``vscdyn.compile``; the default when numba is installed) and with it detached (the numpy path,
``numpy s``: what the code did before the compiled evaluator). Wall and CPU seconds are printed,
with the machine's load average (``os.getloadavg``) at the start of each row; on a shared
machine the CPU seconds and the ratios are the figures to compare.

Both tools run with ``NUMPY_MADVISE_HUGEPAGE=0`` (numpy's switch, set here before numpy is
imported and inherited by the ANDES process; ``--numpy-hugepage`` keeps numpy's default): on a
machine whose transparent huge pages are in ``madvise`` mode with ``defrag=madvise``, numpy's
advice makes the kernel compact memory at the first touch of every large array, and on a
shared, fragmented machine that system time (a large part of a GBnetwork run) measures the
other jobs' memory, not either simulator; it is the same setting for both.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
CASES = {
    "kundur_gencls": ("kundur/kundur.raw", "kundur/kundur_gencls_notoggle.dyr", 8),
    "kundur_full": ("kundur/kundur.raw", "kundur/kundur_full_notoggle.dyr", 8),
    "ieee14": ("ieee14/ieee14.raw", "ieee14/ieee14_notoggle.dyr", 9),
    "wecc_gencls": ("wecc/wecc.raw", "wecc/wecc_gencls.dyr", 5),
    "npcc": ("npcc/npcc.raw", "npcc/npcc_full.dyr", 4),
    "wecc_full": ("wecc/wecc.raw", "wecc/wecc_full.dyr", 5),
    # the largest ANDES case vscdyn runs (2,224 buses, GENCLS), in ANDES's own format (no dyr);
    # the fault at a load bus in the middle of the load list
    "gbnetwork": ("andes/GBnetwork/GBnetwork.xlsx", None, 879),
}


def run_vscdyn(raw: Path, dyr: Path, bus: int, tf: float, tstep: float, repeat: int,
               profile: bool, numpy_path: bool = True) -> dict:
    import numpy as np

    import vscdyn

    case = vscdyn.load_case(str(raw), dyr=str(dyr) if dyr else None, ignore_unsupported=True)
    built = vscdyn.prepare(case)
    ev = [vscdyn.Fault(bus=str(bus), t_on=1.0, t_off=1.1)]
    evaluator = built.system.evaluator

    def timed():
        best, best_cpu, res = float("inf"), float("inf"), None
        for _ in range(repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            res = vscdyn.simulate(built, tf, ev, dt=tstep)
            best = min(best, time.perf_counter() - t0)
            best_cpu = min(best_cpu, time.process_time() - c0)
        return best, best_cpu, res

    # warm-up (kernels loaded, caches filled), with a fault as andes_peer's warm-up has: the
    # first fault of a process loads what a faulted network needs (its re-solve, refactoring)
    vscdyn.simulate(built, 0.1, [vscdyn.Fault(bus=str(bus), t_on=0.05, t_off=0.08)], dt=tstep)
    best, best_cpu, res = timed()
    out = {"ok": res.status == "completed", "wall_s": best, "cpu_s": best_cpu,
           "steps": res.stats["steps"], "newton_iters": res.stats["newton_iters"],
           "nlu": res.stats["nlu"], "n_vars": built.system.nz,
           "compiled_models": [] if evaluator is None else sorted(
               built.system.blocks[j].model.name for j in evaluator.kernels)}
    if numpy_path and evaluator is not None:
        built.system.evaluator = None
        try:
            nb, nc, rn = timed()
        finally:
            built.system.evaluator = evaluator
        out.update(numpy_wall_s=nb, numpy_cpu_s=nc,
                   max_traj_diff=float(np.abs(rn.Z - res.Z).max())
                   if rn.Z.shape == res.Z.shape else float("nan"))
    if profile:
        pr = cProfile.Profile()
        pr.enable()
        vscdyn.simulate(built, tf, ev, dt=tstep)
        pr.disable()
        st = pstats.Stats(pr)
        st.sort_stats("tottime")
        rows = []
        for (fn, line, name), (_cc, nc, tt, _ct, _) in list(st.stats.items()):
            rows.append((tt, f"{Path(fn).name}:{line}({name})", nc))
        rows.sort(reverse=True)
        total = sum(r[0] for r in rows)
        out["profile"] = [(f"{100 * tt / total:5.1f}%", name, n) for tt, name, n in rows[:12]]
    return out


def run_andes(raw: Path, dyr: Path, bus: int, tf: float, tstep: float, repeat: int) -> dict:
    py = os.environ.get("ANDES_PYTHON", "/work/venvs/andes/bin/python")
    if not Path(py).exists():
        return {"ok": False, "error": f"no ANDES interpreter at {py} (set ANDES_PYTHON)"}
    cmd = [py, str(ROOT / "bench" / "andes_peer.py"), "--raw", str(raw),
           *(["--dyr", str(dyr)] if dyr else []), "--tf", str(tf), "--tstep", str(tstep),
           "--fault-bus", str(bus), "--t-on", "1.0",
           "--t-off", "1.1", "--repeat", str(repeat)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    try:
        return json.loads(p.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        return {"ok": False, "error": p.stderr[-500:]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases",
                    default="kundur_gencls,kundur_full,ieee14,npcc,wecc_gencls,wecc_full,"
                    "gbnetwork")
    ap.add_argument("--tf", type=float, default=20.0)
    ap.add_argument("--tstep", type=float, default=1 / 120)
    ap.add_argument("--repeat", type=int, default=3,
                    help="best of this many timed runs per tool, after a warm-up (default 3)")
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--json", help="also write the rows to this file")
    ap.add_argument("--numpy-hugepage", action="store_true",
                    help="keep numpy's default of advising huge pages for large arrays "
                    "(see the module docstring)")
    args = ap.parse_args(argv)
    if not args.numpy_hugepage:  # before numpy is imported here; the ANDES process inherits it
        os.environ.setdefault("NUMPY_MADVISE_HUGEPAGE", "0")
    print(f"NUMPY_MADVISE_HUGEPAGE={os.environ.get('NUMPY_MADVISE_HUGEPAGE', '(unset)')} "
          "for both tools")
    rows = []
    print("wall s and CPU s of the time-domain run; ratios ANDES / vscdyn (compiled) and ANDES /"
          f" numpy path, by wall and by CPU (tf {args.tf:.0f} s, fixed step {args.tstep:.5f} s)")
    print(f"{'case':>14} {'vars':>6} {'load':>5} {'numpy':>7} {'vscdyn':>7} {'ANDES':>7} "
          f"{'cpu np':>7} {'cpu vs':>7} {'cpu AN':>7} {'wall A/v':>8} {'cpu A/v':>8} "
          f"{'cpu A/np':>8}")
    for k, name in enumerate(args.cases.split(",")):
        raw, dyr, bus = CASES[name]
        raw, dyr = DATA / raw, (DATA / dyr if dyr else None)
        if not raw.exists() or (dyr is not None and not dyr.exists()):
            print(f"{name:>14}  missing data files", file=sys.stderr)
            continue
        load = os.getloadavg()[0]
        ours = run_vscdyn(raw, dyr, bus, args.tf, args.tstep, args.repeat,
                          args.profile and k == 0)
        peer = run_andes(raw, dyr, bus, args.tf, args.tstep, args.repeat)
        ta = peer.get("tds_wall_s", float("nan"))
        ratio = ta / ours["wall_s"] if peer.get("ok") else float("nan")
        tn = ours.get("numpy_wall_s", float("nan"))
        ratio_n = ta / tn if peer.get("ok") else float("nan")
        ca = peer.get("tds_cpu_s", float("nan"))
        ratio_c = ca / ours["cpu_s"] if peer.get("ok") else float("nan")
        ratio_cn = ca / ours.get("numpy_cpu_s", float("nan")) if peer.get("ok") else float("nan")
        print(f"{name:>14} {ours['n_vars']:6d} {load:5.1f} {tn:7.3f} {ours['wall_s']:7.3f} "
              f"{ta:7.3f} {ours.get('numpy_cpu_s', float('nan')):7.3f} {ours['cpu_s']:7.3f} "
              f"{ca:7.3f} {ratio:8.2f} {ratio_c:8.2f} {ratio_cn:8.2f}  "
              f"steps {ours['steps']}, Newton {ours['newton_iters']}, LU {ours['nlu']}, "
              f"compiled {','.join(ours['compiled_models']) or '-'}, "
              f"max |dz| vs numpy {ours.get('max_traj_diff', float('nan')):.1e}"
              + ("" if peer.get("ok") else f"  [ANDES: {peer.get('error', 'failed')[:80]}]"))
        if "profile" in ours:
            print("   vscdyn profile (share of run time, function, calls):")
            for share, fn, n in ours["profile"]:
                print(f"     {share} {fn} x{n}")
        rows.append({"case": name, "load": load, "vscdyn": ours, "andes": peer, "ratio": ratio,
                     "numpy_madvise_hugepage": os.environ.get("NUMPY_MADVISE_HUGEPAGE"),
                     "ratio_numpy": ratio_n, "ratio_cpu": ratio_c, "ratio_cpu_numpy": ratio_cn})
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
