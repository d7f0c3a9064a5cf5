#!/usr/bin/env python
"""Linearisation and eigenvalues against case size.

    python bench/eig_scaling.py

For each case: the number of states and variables, the time to build the Jacobian and reduce it
to the state matrix ``A = fx - fy gy^-1 gx``, the time of the dense eigen-decomposition (with
left vectors for participation factors), and the exponent of the growth with the state count.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import scipy.linalg

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
CASES = [
    ("smib", None),
    ("wscc9_detailed", None),
    ("kundur_full", None),
    ("kundur.raw+kundur_full", ("kundur/kundur.raw", "kundur/kundur_full_notoggle.dyr")),
    ("wecc_gencls", ("wecc/wecc.raw", "wecc/wecc_gencls.dyr")),
    ("npcc_full", ("npcc/npcc.raw", "npcc/npcc_full.dyr")),
]


def main() -> int:
    import vscdyn
    from vscdyn.analysis.eig import eigenanalysis, state_matrix

    rows = []
    print(f"{'case':>24} {'states':>7} {'vars':>6} {'A (s)':>8} {'eig (s)':>8} {'total (s)':>9}")
    for name, files in CASES:
        if files is None:
            case = vscdyn.load_case(name)
        else:
            case = vscdyn.load_case(str(DATA / files[0]), dyr=str(DATA / files[1]))
        built = vscdyn.prepare(case)
        t0 = time.perf_counter()
        A, names = state_matrix(built.system, built.z0)
        t_a = time.perf_counter() - t0
        t0 = time.perf_counter()
        scipy.linalg.eig(A, left=True, right=True)
        t_e = time.perf_counter() - t0
        t0 = time.perf_counter()
        eigenanalysis(built.system, built.z0)
        t_all = time.perf_counter() - t0
        rows.append((len(names), t_a, t_e))
        print(f"{name:>24} {len(names):7d} {built.system.nz:6d} {t_a:8.4f} {t_e:8.4f} "
              f"{t_all:9.4f}")
    n = np.array([r[0] for r in rows], float)
    big = n >= 20
    if big.sum() >= 2:
        for k, label in ((1, "state matrix"), (2, "eigen-decomposition")):
            y = np.array([r[k] for r in rows])[big]
            slope = np.polyfit(np.log(n[big]), np.log(y), 1)[0]
            print(f"growth of the {label} time with the number of states: ~n^{slope:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
