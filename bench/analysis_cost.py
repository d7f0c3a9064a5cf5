#!/usr/bin/env python
"""The paper job's per-run analysis: its matrix-pencil fits compared and timed between two
source trees, the CPU time of one run's job, and the job's outputs compared.

    python bench/analysis_cost.py records REC.pkl       # the fits' inputs of the job's runs
    python bench/analysis_cost.py fits REC.pkl OUT.pkl  # each fit's poles, residues, modes
    python bench/analysis_cost.py compare A.pkl B.pkl   # largest changes between two
    python bench/analysis_cost.py time REC.pkl          # CPU ms per fit, best of 5
    python bench/analysis_cost.py work [NAME]           # CPU s of runs.work(NAME), best of 5
    python bench/analysis_cost.py outputs DIR_A DIR_B   # metrics JSONs value by value, CSVs

Run ``fits``, ``time`` and ``work`` once with ``PYTHONPATH`` on each tree (e.g. ``git archive
main src | tar -x -C /tmp/main``) to compare them; everything runs with one BLAS thread, as in
the job's workers. ``records`` runs the job's ten runs (the paper's and the damping study's
scenarios, ``ef`` at half the step) in this process and keeps the arguments of each
``matrix_pencil_fit`` call (two per run: G1 and G2 through ``swing_metrics``). ``compare``
matches poles to the nearest and modes by ``(sigma, f)``; relative changes (the phase's in
rad), those of the residues, amplitudes and energies also relative to the fit's largest, and
sigma's relative to the pole's modulus ``|lambda|``. ``outputs`` compares
``metrics.json`` and ``damping_metrics.json`` value by value (wall and compile entries left
out) and every CSV byte for byte.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import sys
import tempfile
import time

import numpy as np
from threadpoolctl import threadpool_limits


def records(path: str) -> None:
    from vscdyn.analysis import modes
    from vscdyn.studies.paper3m import runs
    from vscdyn.studies.paper3m.damping_scenarios import DAMPING_SCENARIOS
    from vscdyn.studies.paper3m.scenarios import SCENARIOS
    from vscdyn.studies.paper3m.settings import DT, TF, default_machines

    got, fit = [], modes.matrix_pencil_fit

    def keep(t, y, **kw):
        got.append((np.array(t), np.array(y), kw))
        return fit(t, y, **kw)

    modes.matrix_pencil_fit = keep
    mach = default_machines()
    specs = [(n, DT) for n in list(SCENARIOS) + list(DAMPING_SCENARIOS)] + [("ef", DT / 2)]
    with threadpool_limits(1):
        for name, dt in specs:
            runs.work(runs.RunSpec(name, mach, dt, TF, None))
    with open(path, "wb") as fh:
        pickle.dump(got, fh)
    print(f"{len(got)} fits of {len(specs)} runs -> {path}")


def _load(path: str):
    with open(path, "rb") as fh:
        return pickle.load(fh)


def fits(rec: str, out: str) -> None:
    from vscdyn.analysis.modes import matrix_pencil_fit

    res = []
    with threadpool_limits(1):
        for t, y, kw in _load(rec):
            f = matrix_pencil_fit(t, y, **kw)
            res.append({"poles": f.poles, "residues": f.residues, "order": f.order,
                        "offset": f.offset, "s": f.singular_values,
                        "modes": np.array([(m.sigma, m.freq_hz, m.damping_ratio, m.amplitude,
                                            m.phase, m.energy) for m in f.modes])})
    with open(out, "wb") as fh:
        pickle.dump(res, fh)


FIELDS = ("sigma", "freq_hz", "damping_ratio", "amplitude", "phase", "energy")


def compare(a_path: str, b_path: str) -> None:
    worst: dict[str, float] = {}

    def up(key: str, v: float) -> None:
        worst[key] = max(worst.get(key, 0.0), float(v))

    a, b = _load(a_path), _load(b_path)
    for fa, fb in zip(a, b, strict=True):
        if fa["order"] != fb["order"] or fa["poles"].size != fb["poles"].size:
            print(f"order differs: {fa['order']} vs {fb['order']}")
            return
        za, zb = fa["poles"], fb["poles"]
        i = np.array([np.argmin(np.abs(zb - z)) for z in za])
        up("pole", np.max(np.abs(zb[i] - za) / np.abs(za)))
        ra, rb = fa["residues"], fb["residues"][i]
        up("residue", np.max(np.abs(rb - ra) / np.abs(ra)))
        up("residue / largest", np.max(np.abs(rb - ra)) / np.max(np.abs(ra)))
        up("offset", abs(fa["offset"] - fb["offset"]) / max(abs(fa["offset"]), 1e-300))
        up("singular value / s_1", np.max(np.abs(fa["s"] - fb["s"])) / fa["s"][0])
        ma, mb = fa["modes"], fb["modes"]
        lam = np.hypot(ma[:, 0], 2 * np.pi * ma[:, 1])
        for j, m in enumerate(ma):
            k = np.argmin(np.abs(mb[:, 0] - m[0]) + np.abs(mb[:, 1] - m[1]))
            for c, name in enumerate(FIELDS):
                d = abs(mb[k, c] - m[c])
                if name == "phase":  # absolute, in rad
                    up("phase [rad]", abs((d + math.pi) % (2 * math.pi) - math.pi))
                else:
                    up(name, d / abs(m[c]) if m[c] != 0 else d)
            up("sigma / |lambda|", abs(mb[k, 0] - ma[j, 0]) / lam[j])
            up("amplitude / largest", abs(mb[k, 3] - m[3]) / ma[:, 3].max())
            up("energy / largest", abs(mb[k, 5] - m[5]) / ma[:, 5].max())
    print(f"{len(a)} fits, orders {min(f['order'] for f in a)}-{max(f['order'] for f in a)}; "
          "largest relative changes:")
    for k, v in worst.items():
        print(f"  {k:22s} {v:.3g}")


def time_fits(rec: str) -> None:
    from vscdyn.analysis.modes import matrix_pencil_fit

    data = _load(rec)
    with threadpool_limits(1):
        for t, y, kw in data[:2]:
            matrix_pencil_fit(t, y, **kw)
        best = []
        for _ in range(5):
            c0 = time.process_time()
            for t, y, kw in data:
                matrix_pencil_fit(t, y, **kw)
            best.append((time.process_time() - c0) / len(data) * 1e3)
    print(f"matrix_pencil_fit: {min(best):.2f} CPU ms per fit, best of 5 over {len(data)} "
          f"fits ({', '.join(f'{b:.2f}' for b in best)}); load {os.getloadavg()[0]:.2f}")


def work(name: str = "ef") -> None:
    from vscdyn.studies.paper3m import _warm, runs
    from vscdyn.studies.paper3m.settings import DT, TF, default_machines

    with threadpool_limits(1):
        _warm.warm()
        spec = runs.RunSpec(name, default_machines(), DT, TF, tempfile.mkdtemp())
        runs.work(spec)
        best, sim = [], []
        for _ in range(5):
            c0 = time.process_time()
            v = runs.work(spec)
            best.append(time.process_time() - c0)
            sim.append(v["stats"]["wall_s"])
    print(f"work({name}): {min(best):.4f} CPU s, best of 5 ({', '.join(f'{b:.4f}' for b in best)}"
          f"); the simulation's wall time {min(sim):.4f} s; load {os.getloadavg()[0]:.2f}")


def _walk(x, y, path: str, out: dict) -> None:
    if any(s in path.lower() for s in ("wall", "compile", "cpu_s")):
        return
    if isinstance(x, dict):
        if not isinstance(y, dict) or set(x) != set(y):
            out["other"].append(path)
            return
        for k in x:
            _walk(x[k], y[k], f"{path}.{k}", out)
    elif isinstance(x, list):
        if not isinstance(y, list) or len(x) != len(y):
            out["other"].append(path)
            return
        for i, (u, v) in enumerate(zip(x, y, strict=True)):
            _walk(u, v, f"{path}[{i}]", out)
    else:
        out["n"] += 1
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (x, y))
        if not numeric:
            if x != y:
                out["other"].append(path)
        elif x != y:
            rel = abs(x - y) / max(abs(x), abs(y))
            if rel > out["max"][0]:
                out["max"] = (rel, path, x, y)


def outputs(a_dir: str, b_dir: str) -> None:
    for name in ("metrics.json", "damping_metrics.json"):
        with open(os.path.join(a_dir, name)) as fa, open(os.path.join(b_dir, name)) as fb:
            out = {"n": 0, "other": [], "max": (0.0, "", None, None)}
            _walk(json.load(fa), json.load(fb), "", out)
        rel, where, x, y = out["max"]
        print(f"{name}: {out['n']} values, {len(out['other'])} other differences "
              f"{out['other'][:3]}; largest relative difference {rel:.3g} at {where} "
              f"({x!r} vs {y!r})")
    csvs = sorted(n for n in os.listdir(a_dir) if n.endswith(".csv"))
    differ = []
    for n in csvs:
        with open(os.path.join(a_dir, n), "rb") as fa, open(os.path.join(b_dir, n), "rb") as fb:
            if fa.read() != fb.read():
                differ.append(n)
    print(f"CSVs byte for byte: {len(csvs) - len(differ)} of {len(csvs)} identical {differ}")


def main(argv: list[str]) -> int:
    cmds = {"records": records, "fits": fits, "compare": compare, "time": time_fits,
            "work": work, "outputs": outputs}
    if not argv or argv[0] not in cmds:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    cmds[argv[0]](*argv[1:])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
