"""The UPFC protection's fast test (``upfc_protection.idle``, the model's ``discrete_idle``)
against the protection itself: wherever the test says idle, :func:`protect` changes no flag or
timer and logs nothing (so skipping it makes the same decisions); on an ordinary point in
service it says idle (so it is used); at a trip level, with a converter out of service or a
NaN, it leaves the decision to :func:`protect`. One instance (the scalar path) and several
(the vectorised one)."""

from __future__ import annotations

import copy
import functools
from types import SimpleNamespace

import numpy as np
import pytest

from vscdyn.models.converters.upfc_protection import idle, protect
from vscdyn.studies.paper3m.scenarios import build_scenario

FIELDS = ("protection", "bypass", "block_sh", "t_ok_s", "t_ok_sh", "vdc_byp_lo", "vdc_byp_hi",
          "is_trip", "vdc_ok_lo", "vdc_ok_hi", "restart_margin", "vdc_blk_lo", "vdc_blk_hi",
          "ish_trip", "e_ok_lo", "t_restart")
VARS = ("vdc", "isr", "isi", "ishr", "ishi", "vmir", "vmii")


@functools.lru_cache(maxsize=1)
def _paper_params():
    m1 = next(b.model for b in build_scenario("ef", "classical").system.blocks
              if b.model.kind == "upfc")
    return {f: float(getattr(m1.p, f)[0]) for f in FIELDS}


def _model(n):
    p = SimpleNamespace(**{f: np.full(n, v) for f, v in _paper_params().items()})
    return SimpleNamespace(p=p, n=n, names=[f"u{i}" for i in range(n)])


def _system(vals):
    """A system vector holding the variables ``vals`` (name -> n values) in scattered
    places, with the block's index matrix and row positions."""
    n = len(vals["vdc"])
    pos = {name: k for k, name in enumerate(VARS)}
    rng = np.random.default_rng(0)
    gidx = rng.permutation(3 * len(VARS) * n)[:len(VARS) * n].reshape(len(VARS), n)
    z = np.full(3 * len(VARS) * n, 7.0)
    for name, k in pos.items():
        z[gidx[k]] = vals[name]
    return z, gidx, pos


def _agrees(m, vals):
    """idle's answer; asserts that protect then acts nowhere."""
    z, gidx, pos = _system(vals)
    quiet = idle(m, z, gidx, pos)
    if quiet:
        before = copy.deepcopy(m.p)
        assert protect(m, SimpleNamespace(**vals), 3.0) == []
        for f in FIELDS:
            assert np.array_equal(getattr(m.p, f), getattr(before, f), equal_nan=True), f
    return quiet


def _quiet_point(n):
    return {"vdc": np.ones(n), "isr": np.full(n, 0.6), "isi": np.full(n, 0.2),
            "ishr": np.full(n, 0.3), "ishi": np.full(n, -0.1), "vmir": np.ones(n),
            "vmii": np.zeros(n)}


@pytest.mark.parametrize("n", [1, 3])
def test_idle_on_a_quiet_point_and_not_where_the_protection_acts(n):
    m = _model(n)
    p = m.p
    assert _agrees(m, _quiet_point(n))
    at_trip = _quiet_point(n)
    at_trip["isr"][-1], at_trip["isi"][-1] = float(p.is_trip[0]), 0.0  # |i_s| = is_trip
    assert not _agrees(m, at_trip)
    low = _quiet_point(n)
    low["vdc"][-1] = float(p.vdc_blk_lo[0]) - 1e-3
    assert not _agrees(m, low)
    assert protect(m, SimpleNamespace(**low), 3.0)  # (it does act there)
    m = _model(n)
    m.p.bypass[-1] = 1.0  # a bypassed converter's restart timer runs: not idle
    assert not _agrees(m, _quiet_point(n))
    m = _model(n)
    m.p.protection[:] = 0.0
    assert _agrees(m, low)  # protection off everywhere: nothing can act


@pytest.mark.parametrize("n", [1, 4])
def test_idle_implies_no_action_on_random_points(n):
    rng = np.random.default_rng(1)
    base = _model(n).p
    scale = {"vdc": (float(base.vdc_blk_lo[0]), float(base.vdc_byp_hi[0])),
             "is": float(base.is_trip[0]), "ish": float(base.ish_trip[0])}
    seen = {True: 0, False: 0}
    for _ in range(400):
        m = _model(n)
        m.p.bypass[:] = rng.random(n) < 0.04
        m.p.block_sh[:] = rng.random(n) < 0.04
        m.p.protection[:] = rng.random(n) > 0.1
        lo, hi = scale["vdc"]
        vals = {"vdc": rng.uniform(lo - 0.02, hi + 0.02, n),
                "isr": rng.uniform(-1.02, 1.02, n) * scale["is"], "isi": np.zeros(n),
                "ishr": rng.uniform(-1.02, 1.02, n) * scale["ish"], "ishi": np.zeros(n),
                "vmir": np.ones(n), "vmii": np.zeros(n)}
        vals["isi"], vals["ishi"] = vals["isr"] * 0.1, vals["ishr"] * -0.1
        if rng.random() < 0.05:
            vals["vdc"][0] = np.nan
        seen[_agrees(m, vals)] += 1
    assert seen[True] > 20 and seen[False] > 20  # both answers exercised
