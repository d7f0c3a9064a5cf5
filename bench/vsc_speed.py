#!/usr/bin/env python
"""Cost per simulated second of the averaged VSC model and of the switched (abc, PWM) model,
side by side, on the ``vsc_rectifier`` bench's DC load step.

    PYTHONPATH=src python bench/vsc_speed.py [--tf 0.3] [--f-sw 5000] [--n-half 16]
        [--dt 2e-4 5e-4 1e-3] [--json]

Both wall-clock and CPU time (``time.process_time``: what load from other processes does not
inflate) are reported, per simulated second, with the averaged model's step counts and the
switched model's fine steps. The averaged model's step is a choice of accuracy, so each of its
rows also gives its largest deviation from the switched model's cycle averages (currents and
DC voltage, % of rated): compare costs at the step that meets the accuracy you need (the tests
require 2%).
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np


def _timed(fn, *a, **kw):
    w0, c0 = time.perf_counter(), time.process_time()
    out = fn(*a, **kw)
    return out, time.perf_counter() - w0, time.process_time() - c0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tf", type=float, default=0.3)
    ap.add_argument("--f-sw", type=float, default=5000.0)
    ap.add_argument("--n-half", type=int, default=16)
    ap.add_argument("--dt", type=float, nargs="+", default=[2.5e-4, 5e-4, 1e-3, 2e-3])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from vscdyn.benches.rectifier import vsc_rectifier
    from vscdyn.sim import simulate
    from vscdyn.switched import simulate_switched

    rows = []
    for label, opts in (("pi", dict(controller="pi")),
                        ("ef_base_0.35", dict(r1=0.35, r2=0.35, r_basis="base"))):
        bench = vsc_rectifier(**opts)
        ev = bench.events["dc_load_step"]
        simulate(bench.build(), 0.01, ev[:0], dt=1e-3)  # warm-up (imports, caches)
        sw, wall, cpu = _timed(simulate_switched, bench, args.tf, ev, f_sw=args.f_sw,
                               n_half=args.n_half)
        tc, i_sw, v_sw = sw.cycle_average()
        keep = tc > 0.01
        for dt in args.dt:
            res, w_a, c_a = _timed(simulate, bench.build(), args.tf, ev, dt=dt)
            i_av = (np.interp(tc, res.t, res["vsc.R1.i_r"])
                    + 1j * np.interp(tc, res.t, res["vsc.R1.i_i"]))
            v_av = np.interp(tc, res.t, res["vsc.R1.vdc"])
            dev = max(np.max(np.abs((i_sw - i_av).real[keep])) / bench.rated["i"],
                      np.max(np.abs((i_sw - i_av).imag[keep])) / bench.rated["i"],
                      np.max(np.abs(v_sw - v_av)[keep]) / bench.rated["vdc"])
            rows.append({"model": "averaged", "controller": label, "step_s": dt,
                         "steps": res.stats["steps"], "nfev": res.stats["nfev"],
                         "wall_per_sim_s": w_a / args.tf, "cpu_per_sim_s": c_a / args.tf,
                         "max_dev_vs_switched_pct": 100.0 * float(dev)})
        rows.append({"model": "switched", "controller": label, "step_s": sw.stats["h"],
                     "steps": int(sw.stats["steps"]), "nfev": None,
                     "wall_per_sim_s": wall / args.tf, "cpu_per_sim_s": cpu / args.tf,
                     "max_dev_vs_switched_pct": 0.0})
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    if args.json:
        print(json.dumps({"rows": rows, "load_avg_1min": load, "tf": args.tf}, indent=2))
        return 0
    print(f"vsc_rectifier DC load step, {args.tf} s simulated, f_sw = {args.f_sw:.0f} Hz, "
          f"load average {load:.1f}")
    print(f"{'model':9s} {'controller':13s} {'step (s)':>10s} {'steps':>8s} "
          f"{'wall s/sim s':>13s} {'CPU s/sim s':>12s} {'max dev (% rated)':>18s}")
    for r in rows:
        print(f"{r['model']:9s} {r['controller']:13s} {r['step_s']:10.3g} {r['steps']:8d} "
              f"{r['wall_per_sim_s']:13.3f} {r['cpu_per_sim_s']:12.3f} "
              f"{r['max_dev_vs_switched_pct']:18.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
