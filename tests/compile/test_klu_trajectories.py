"""Whole runs with the direct KLU binding (refactorisations on kept pivots) against the same
runs with kvxopt's KLU binding (a fresh factorisation each time) and with SuperLU (scipy):
the synthetic 1,000-bus grid of ``bench/synthetic_grid.py`` and NPCC 140-bus."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import vscdyn
from vscdyn.compile import klu_ctypes, linsolve

BENCH = Path(__file__).resolve().parents[2] / "bench"


def _synthetic(tmp_path):
    sys.path.insert(0, str(BENCH))
    try:
        import synthetic_grid
    finally:
        sys.path.remove(str(BENCH))
    raw, dyr, bus = synthetic_grid.make(1000, tmp_path)
    return vscdyn.prepare(vscdyn.load_case(str(raw), dyr=str(dyr))), str(bus)


def _npcc(tmp_path):
    from .cases import load

    built = load("npcc")
    if built is None:
        pytest.fail("npcc: the case did not load (see tests/compile/cases.py)")
    return built, "4"


def _run(built, bus, monkeypatch, lu: str, klu: str | None):
    ev = built.system.evaluator
    if klu is None:
        monkeypatch.delenv("VSCDYN_KLU", raising=False)
    else:
        monkeypatch.setenv("VSCDYN_KLU", klu)
    ev.lu_kind, ev._klu = lu, None  # (the pattern is made anew at the first factorisation)
    r = vscdyn.simulate(built, 3.0, [vscdyn.Fault(bus=bus, t_on=1.0, t_off=1.1)], dt=1 / 120)
    assert r.status == "completed"
    return r, ev._klu


@pytest.mark.parametrize("case", [_synthetic, _npcc], ids=["synthetic1000", "npcc"])
def test_trajectories_unchanged_by_the_lu(case, tmp_path, monkeypatch):
    pytest.importorskip("numba")
    pytest.importorskip("kvxopt")
    if klu_ctypes.load() is None:
        pytest.skip(f"no direct KLU ({klu_ctypes.why_not()})")
    built, bus = case(tmp_path)
    if built.system.evaluator is None or built.system.nz <= 100:
        pytest.skip("not on the sparse path")
    monkeypatch.delenv("VSCDYN_KLU_REFACTOR", raising=False)
    monkeypatch.delenv("VSCDYN_KLU_ORDER", raising=False)
    ref, kpat = _run(built, bus, monkeypatch, "klu", "kvxopt")
    assert isinstance(kpat, linsolve.KvxoptKLUPattern)
    new, pat = _run(built, bus, monkeypatch, "klu", None)
    assert isinstance(pat, linsolve.KLUPattern)
    assert pat.counts["refactor"] > pat.counts["factor"]  # the pivots were reused
    slu, _ = _run(built, bus, monkeypatch, "superlu", None)
    scale = 1.0 + np.abs(ref.Z)
    for r in (new, slu):
        assert np.array_equal(r.t, ref.t)
        for k in ("steps", "newton_iters", "nlu"):
            assert r.stats[k] == ref.stats[k], k
        # Round-off only: each LU solves to ~1e-15 relative (a refactorisation on pivots
        # chosen for other values too); the Newton iterates that the tolerance (1e-5) accepts
        # then differ by the propagated round-off (the largest differences measured are in
        # docs/performance.md, section 6.1), far below any modelling effect.
        assert np.max(np.abs(r.Z - ref.Z) / scale) <= 1e-10
