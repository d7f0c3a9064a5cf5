"""The integrator's per-step cost on a small case: CPU time per step of kundur_full (20 s, a bus
fault, fixed step 1/120 s) and of the paper's 3-machine UPFC case (``ef``, classical machines,
the paper's fault, the study's step and integrator), best of ``--repeat`` after a warm-up, with
the machine's load; ``--out`` saves the trajectories and work counters, ``--compare OLD.npz``
prints the largest change against an earlier run (e.g. before a change of the integrator) and
whether the steps, Newton iterations and factorisations are the same.

    python bench/step_cost.py --out before.npz
    python bench/step_cost.py --out after.npz --compare before.npz
    VSCDYN_STEPPER=python python bench/step_cost.py   # the Python step (the reference)
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import vscdyn


def cases():
    from vscdyn.studies.paper3m.scenarios import build_scenario, fault
    from vscdyn.studies.paper3m.settings import DT, TF, sim_options

    yield ("kundur_full", vscdyn.prepare(vscdyn.load_case("kundur_full")),
           [vscdyn.Fault("7", 1.0, 1.1)], 20.0, 1 / 120, {})
    yield ("paper3m_ef", build_scenario("ef", "classical"), [fault()], TF, DT, sim_options())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out")
    ap.add_argument("--compare")
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}")
    out: dict[str, np.ndarray] = {}
    for name, built, ev, tf, dt, kw in cases():
        vscdyn.simulate(built, 0.1, dt=dt, **kw)  # warm-up (kernels loaded)
        best = np.inf
        for _ in range(a.repeat):
            c0 = time.process_time()
            res = vscdyn.simulate(built, tf, ev, dt=dt, **kw)
            best = min(best, time.process_time() - c0)
        st = res.stats
        counts = [st["steps"], st["newton_iters"], st["nlu"], st["nfev"], st["rejected"]]
        print(f"{name}: {best:.4f} CPU-s for {tf} s, {1e6 * best / st['steps']:.1f} us/step; "
              f"steps/Newton/LU/nfev/rejected {counts}")
        out[name + "|Z"] = res.Z
        out[name + "|stats"] = np.array(counts, dtype=float)
    if a.out:
        np.savez(a.out, **out)
    if a.compare:
        old = dict(np.load(a.compare))
        for k, val in out.items():
            if k.endswith("|Z"):
                d = (float(np.abs(old[k] - val).max()) if old[k].shape == val.shape
                     else float("nan"))
                print(f"{k[:-2]}: largest state change {d:.3g}")
            elif not np.array_equal(old[k], val):
                print(f"{k[:-6]}: work counters differ: {old[k]} -> {val}")


if __name__ == "__main__":
    main()
