#!/usr/bin/env python
"""Which part of a time step grows faster than the grid: per-call CPU time of each engine part
on the synthetic cases of :mod:`synthetic_grid` (this directory), and the fitted growth exponent
of each over the sizes.

    python bench/scaling_parts.py [--sizes 1000,2000,5000,10000] [--repeat 5]

Per size (one process, the case prepared at its equilibrium): the residual (network product +
compiled kernels), the Jacobian values, the network product alone, KLU's numeric factorisation
of ``M - d h J`` and a triangular solve by ``kvxopt``'s binding, then by the direct binding
(:mod:`vscdyn.compile.klu_ctypes`) for each ordering (AMD, COLAMD, METIS nested dissection when
``pymetis`` is installed): the analysis, a factorisation with partial pivoting, a
refactorisation on its pivots, the pivot-growth check, a solve; the same solve by SuperLU
(and by MKL PARDISO when ``pypardiso`` is installed), and the fill of each (non-zeros of
L + U per variable); then the set-up parts (parse, power flow, models and initialisation).
Best of ``--repeat`` (CPU seconds, ``time.process_time``); the load average is printed, since
the machine may be shared.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _best(f, repeat: int, number: int) -> float:
    best = math.inf
    for _ in range(repeat):
        c0 = time.process_time()
        for _ in range(number):
            f()
        best = min(best, (time.process_time() - c0) / number)
    return best


def _solve(num, b: np.ndarray) -> np.ndarray:
    """A solve as :class:`vscdyn.compile.linsolve.KLUFactor` does it (the right-hand side
    copied in, the solution copied out)."""
    x = b.copy()
    num.solve_inplace(x)
    return x


def _pardiso(S, b: np.ndarray, out: dict, repeat: int, number: int) -> None:
    """MKL PARDISO through ``pypardiso`` when it is installed (not a dependency of vscdyn):
    analysis, numeric factorisation and solve called phase by phase, so that the wrapper's
    check of the matrix at each solve is not timed; ``MKL_NUM_THREADS`` sets its threads."""
    try:
        import pypardiso
    except Exception:  # not installed, or MKL's runtime not found
        return
    A = S.tocsr()
    A.sort_indices()
    ps = pypardiso.PyPardisoSolver()
    ps.set_phase(11)
    c0 = time.process_time()
    ps._call_pardiso(A, b)
    out["pardiso analyze"] = time.process_time() - c0
    ps.set_phase(22)
    out["pardiso factor"] = _best(lambda: ps._call_pardiso(A, b), repeat, max(3, number // 10))
    ps.set_phase(33)
    out["pardiso solve"] = _best(lambda: ps._call_pardiso(A, b), repeat, number)
    out["pardiso fill"] = ps.iparm[17] / A.shape[0]  # iparm(18): non-zeros of the factors


def measure(n_bus: int, repeat: int) -> dict:
    import scipy.sparse as sp

    import vscdyn
    from vscdyn.compile import linsolve
    from vscdyn.network.powerflow import power_flow
    from vscdyn.sim.build import build, make_models

    sys.path.insert(0, str(HERE))
    import synthetic_grid

    with tempfile.TemporaryDirectory() as tmp:
        raw, dyr, _bus = synthetic_grid.make(n_bus, Path(tmp))
        c0 = time.process_time()
        case = vscdyn.load_case(str(raw), dyr=str(dyr))
        c1 = time.process_time()
    pf = power_flow(case)
    c2 = time.process_time()
    built = build(case, pf, make_models(case))
    c3 = time.process_time()
    sysm = built.system
    ev = sysm.evaluator
    z = built.z0.copy()
    t, dh = 0.5, (2.0 - math.sqrt(2.0)) / 2.0 / 120.0
    ev.residual(z, t)
    number = max(3, int(2e5 // sysm.nz))
    out = {"buses": n_bus, "vars": sysm.nz, "parse_s": c1 - c0, "powerflow_s": c2 - c1,
           "build_init_s": c3 - c2}
    out["residual"] = _best(lambda: ev.residual(z, t), repeat, number)
    out["network product"] = _best(lambda: ev._net_product(z), repeat, number)
    out["Jacobian values"] = _best(lambda: ev.jacobian_values(z, t), repeat, max(3, number // 10))
    data = ev.jacobian_values(z, t)
    data *= -dh
    pat = ev._pattern
    data[pat.diag] += sysm.M
    b = np.random.default_rng(1).standard_normal(sysm.nz)
    if linsolve._klu is not None:  # kvxopt's binding (AMD, a fresh numeric factorisation)
        klu = linsolve.KvxoptKLUPattern(pat.nz, pat.indices, pat.indptr)
        f = klu.factor(data)
        out["kvxopt factor"] = _best(lambda: klu.factor(data), repeat, max(3, number // 10))
        out["kvxopt solve"] = _best(lambda: f.solve(b), repeat, number)
        try:
            L, U, *_ = linsolve._klu.get_numeric(f._A, klu._symbolic, f._N)
            out["kvxopt fill"] = (len(L) + len(U)) / sysm.nz
        except Exception:  # the binding's accessor differs between versions
            out["kvxopt fill"] = float("nan")
    # the direct binding: each ordering; factor = klu_factor, refactor = klu_refactor on its
    # pivots (+ the pivot-growth check, timed apart)
    from vscdyn.compile import klu_ctypes

    orders = ["amd", "colamd"] + (["metis"] if klu_ctypes.metis_available() else [])
    if klu_ctypes.load() is None:
        orders = []
    Ax = np.ascontiguousarray(data)
    for o in orders:
        c0 = time.process_time()
        sym = klu_ctypes.Symbolic(pat.nz, pat.indptr, pat.indices, o)
        out[f"{o} analyze"] = time.process_time() - c0
        num = klu_ctypes.Numeric(sym, Ax)
        out[f"{o} factor"] = _best(lambda s=sym: klu_ctypes.Numeric(s, Ax), repeat,
                                   max(3, number // 10))
        out[f"{o} refactor"] = _best(lambda m=num: m.refactor(Ax), repeat, max(3, number // 10))
        out[f"{o} rgrowth"] = _best(lambda m=num: m.rgrowth(Ax), repeat, number)
        out[f"{o} solve"] = _best(lambda m=num: _solve(m, b), repeat, number)
        out[f"{o} fill"] = num.fill() / sysm.nz
        del num, sym
    S = sp.csc_matrix((data, pat.indices, pat.indptr), shape=(pat.nz, pat.nz))
    _pardiso(S, b, out, repeat, number)
    slu = linsolve.superlu(S)
    out["SuperLU solve"] = _best(lambda: slu.solve(b), repeat, number)
    out["SuperLU fill"] = (slu.L.nnz + slu.U.nnz) / sysm.nz
    return out


def _parts(r: dict) -> list[str]:
    return [k for k in r if k not in ("buses", "vars", "load") and not k.endswith("_s")
            and not k.endswith("fill") and not k.endswith("analyze")]


def fit(sizes, values) -> float:
    pts = [(math.log(s), math.log(v)) for s, v in zip(sizes, values, strict=True)
           if v > 0 and math.isfinite(v)]
    if len(pts) < 2:
        return float("nan")
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    return (sum((p[0] - mx) * (p[1] - my) for p in pts)
            / sum((p[0] - mx) ** 2 for p in pts))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="1000,2000,5000,10000")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", help="write the rows here")
    a = ap.parse_args(argv)
    rows = []
    for n in (int(s) for s in a.sizes.split(",")):
        load = os.getloadavg()[0]
        r = measure(n, a.repeat)
        r["load"] = load
        rows.append(r)
        print(f"{n} buses, {r['vars']} vars, load {load:.1f}: "
              + ", ".join(f"{k} {1e6 * r[k]:.1f} us" for k in _parts(r))
              + "; fill per var: " + ", ".join(f"{k[:-5]} {r[k]:.1f}" for k in r
                                               if k.endswith("fill"))
              + "; analyze: " + ", ".join(f"{k[:-8]} {r[k]:.3f} s" for k in r
                                          if k.endswith("analyze"))
              + f"; set-up: parse {r['parse_s']:.2f} s, power flow {r['powerflow_s']:.2f} s, "
              f"build+init {r['build_init_s']:.2f} s", flush=True)
    sizes = [r["buses"] for r in rows]
    keys = _parts(rows[0]) + [k for k in rows[0] if k.endswith("_s")]
    print("growth exponents: " + ", ".join(
        f"{k} {fit(sizes, [r.get(k, math.nan) for r in rows]):.2f}" for k in keys))
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
