#!/usr/bin/env python
"""Where the time of a run goes: a cProfile summary grouped by part of the engine.

    python bench/profile_run.py RAW DYR FAULT_BUS [--tf 5] [--numpy]

Simulates the case at the fixed step 1/120 s with a bus fault from 1.0 to 1.1 s (after an
untimed warm-up) and prints the share of the run's time spent in: the model residuals
(compiled kernels or the numpy/scalar path), the Jacobian (kernels, finite differences,
assembly), the LU factorisation, the triangular solves, the network product and the rest
(integrator and event bookkeeping); "case copy" is ``simulate``'s copy of the case (per call,
outside the integration loop). ``--numpy`` detaches the compiled evaluator (the path
before it existed).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

GROUPS = [  # (group, substrings of the profiler's function label) -- first match wins
    ("LU solve", ("klu.solve", "'solve' of 'SuperLU'", "dgetrs", "klu_ctypes.py(solve)")),
    ("LU factor", ("klu.numeric", "klu.symbolic", "gstrf", "dgetrf", "gssv",
                   "klu_ctypes.py(__init__)", "klu_ctypes.py(refactor)",
                   "klu_ctypes.py(rgrowth)")),
    ("Jacobian", ("jacobian_values", "_block_derivatives", "_fd_stacked", "_fd_loop",
                  "(jacobian)", "(jacobian_dense)", "(iteration_matrix)", "(_factor)",
                  "(factor)")),
    ("residual", ("(residual)", "(_local)", "(_scalar_block)", "(residual_scalar)",
                  "(equations)", "/models/")),
    ("network product", ("csr_matvec", "(_net_product)")),
    ("case copy", ("copy.py", "(copy)")),
]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("raw")
    ap.add_argument("dyr")
    ap.add_argument("bus")
    ap.add_argument("--tf", type=float, default=5.0)
    ap.add_argument("--numpy", action="store_true")
    a = ap.parse_args(argv)
    import vscdyn

    built = vscdyn.prepare(vscdyn.load_case(a.raw, dyr=a.dyr, ignore_unsupported=True))
    if a.numpy:
        built.system.evaluator = None
    ev = [vscdyn.Fault(bus=a.bus, t_on=1.0, t_off=1.1)]
    vscdyn.simulate(built, 0.05, dt=1 / 120)
    c0 = time.process_time()
    vscdyn.simulate(built, a.tf, ev, dt=1 / 120)
    cpu = time.process_time() - c0
    pr = cProfile.Profile()
    pr.enable()
    vscdyn.simulate(built, a.tf, ev, dt=1 / 120)
    pr.disable()
    st = pstats.Stats(pr)
    tot = {}
    total = 0.0
    for (f, _line, name), (_cc, _nc, tt, _ct, _) in st.stats.items():
        total += tt
        label = f"{f}({name})"
        for g, keys in GROUPS:
            if any(k in label for k in keys):
                tot[g] = tot.get(g, 0.0) + tt
                break
        else:
            tot["rest"] = tot.get("rest", 0.0) + tt
    print(f"{a.raw} ({built.system.nz} variables), tf {a.tf} s, "
          f"{'numpy path' if a.numpy else 'compiled'}: {cpu:.3f} CPU-s without the profiler")
    for g in [g for g, _ in GROUPS] + ["rest"]:
        print(f"  {g:>16}: {100 * tot.get(g, 0.0) / total:5.1f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
