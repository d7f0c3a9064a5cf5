"""Agreement with ANDES 2.0.0 on the Kundur two-area system (reference trajectories made by
``tests/reference/make_andes_refs.py``; conventions in ``docs/andes_conventions.md``).

Three-phase fault at bus 8 from 1.0 to 1.1 s, 20 s run, with the fault impedance, times and
step recorded in each reference's JSON sidecar. Our run uses the same fixed step. Both series
are compared on the reference's time grid, without the rows exactly at the switching
instants (the reference holds the pre-switch value there); our series is interpolated
piecewise between events, so that no interval straddles a switching.

Angles: both simulators keep the raw slack angle and no infinite bus, so the rotor angles are
in the same (nominal-frequency) frame.

- ``kundur_gencls``: absolute angles are compared (measured: 0.019 deg at most; speeds 2e-6 pu,
  voltages 1e-5 pu).
- ``kundur_full``: angles *relative to machine 1_1* are always compared (measured 0.11 deg
  against ANDES at h = 1/480 s; 0.004 deg against the reference file present when this test
  was written, which agrees with the ANDES runs at h/2 and h/4 extrapolated to h -> 0).
  Absolute angles are compared at 0.5 deg only when the reference's own step-halving check
  (``convergence_check`` in its JSON) shows a discretisation error below 0.1 deg; otherwise
  the bound is three times that error. Reason: while the EXDC2 regulators sit at VRMAX
  (about 1.03-1.15 s), ANDES' limiter treatment has a first-order error that raises its
  system frequency by up to 2.5e-5 pu for a few seconds, a common drift of the absolute
  angles of 1.15 deg at h = 1/480 s; ANDES runs at h/2 and h/4 approach our trajectory as
  1.13, 0.58, 0.29 deg (0-6 s), i.e. towards zero difference. Our limiter pins a state that
  reaches its limit within a step (see ``vscdyn.sim.system.System.pin_crossings``).
Speeds and voltages are compared absolutely in both cases.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from vscdyn.case.loader import load_case
from vscdyn.sim import Fault, simulate

ROOT = Path(__file__).resolve().parents[1]
REF = ROOT / "reference" / "data"

ANGLE_TOL_DEG = 0.5
SPEED_TOL = 1e-4
VOLTAGE_TOL = 0.005


def read_reference(case: str) -> tuple[dict[str, np.ndarray], dict]:
    with open(REF / f"{case}.csv") as fh:
        rows = list(csv.reader(fh))
    data = np.array(rows[1:], dtype=float)
    series = {h: data[:, k] for k, h in enumerate(rows[0])}
    meta = json.loads((REF / f"{case}.json").read_text())
    return series, meta


def run_ours(meta: dict):
    f = meta["fault"]
    case = load_case(ROOT.parent / meta["raw"], dyr=ROOT.parent / meta["dyr"])
    cfg = meta["tds_config"]
    res = simulate(case, cfg["tf"], [Fault(str(f["bus"]), f["t_on"], f["t_off"],
                                           r=f["rf_pu_sys"], x=f["xf_pu_sys"])],
                   dt=cfg["tstep"])
    assert res.status == "completed", res.message
    return res, (f["t_on"], f["t_off"])


def sampler(res, events, t_ref):
    """Our series at the reference times, interpolated within each interval between events
    (at an event time our results hold the pre- and the post-switch point; the later one
    starts the next interval)."""
    t = res.t
    edges = [t[0], *events, t[-1] + 1.0]

    def at(name: str) -> np.ndarray:
        y = res[name]
        out = np.full(len(t_ref), np.nan)
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            sel = (t_ref > a) & (t_ref < b) | ((a == t[0]) & (t_ref == a))
            idx = np.flatnonzero((t >= a - 1e-9) & (t <= b + 1e-9))
            if a != t[0]:
                # start at the post-switch point: the last sample at the event time
                first = np.flatnonzero(np.abs(t[idx] - a) < 1e-9)
                idx = idx[first[-1]:] if len(first) else idx
            out[sel] = np.interp(t_ref[sel], t[idx], y[idx])
        return out

    return at


def compare(case: str):
    ref, meta = read_reference(case)
    res, events = run_ours(meta)
    t_ref = ref["t"]
    keep = ~np.any([np.isclose(t_ref, te, rtol=0, atol=1e-9) for te in events], axis=0)
    t_ref = t_ref[keep]
    at = sampler(res, events, t_ref)
    gens = [h.split(".")[1] for h in ref if h.endswith(".delta")]
    buses = [h.split(".")[1] for h in ref if h.endswith(".v")]
    d = {g: at(f"gen.{g}.delta") for g in gens}
    out = {"abs_deg": {}, "rel_deg": {}, "omega": {}, "v": {}}
    g0 = gens[0]
    for g in gens:
        rd = ref[f"gen.{g}.delta"][keep]
        out["abs_deg"][g] = float(np.rad2deg(np.max(np.abs(d[g] - rd))))
        rel = (d[g] - d[g0]) - (rd - ref[f"gen.{g0}.delta"][keep])
        out["rel_deg"][g] = float(np.rad2deg(np.max(np.abs(rel))))
        out["omega"][g] = float(np.max(np.abs(at(f"gen.{g}.omega")
                                              - ref[f"gen.{g}.omega"][keep])))
    for b in buses:
        out["v"][b] = float(np.max(np.abs(at(f"bus.{b}.v") - ref[f"bus.{b}.v"][keep])))
    assert len(gens) == 4 and len(buses) == 10
    return out


def need(case: str) -> None:
    if not (REF / f"{case}.csv").exists():
        pytest.skip(f"reference {case}.csv not generated")


@pytest.mark.slow
def test_kundur_gencls_matches_andes():
    need("kundur_gencls")
    m = compare("kundur_gencls")
    assert max(m["abs_deg"].values()) < ANGLE_TOL_DEG, m["abs_deg"]
    assert max(m["omega"].values()) < SPEED_TOL, m["omega"]
    assert max(m["v"].values()) < VOLTAGE_TOL, m["v"]
    # measured 0.035 deg, 1.5e-6 pu, 1e-5 pu: far inside; a regression shows up here first
    assert max(m["abs_deg"].values()) < 0.1


@pytest.mark.slow
def test_kundur_full_matches_andes():
    need("kundur_full")
    m = compare("kundur_full")
    # relative angles (see the module docstring for why not absolute ones)
    assert max(m["rel_deg"].values()) < ANGLE_TOL_DEG, m["rel_deg"]
    assert max(m["omega"].values()) < SPEED_TOL, m["omega"]
    assert max(m["v"].values()) < VOLTAGE_TOL, m["v"]
    ref_err = read_reference("kundur_full")[1]["convergence_check"]["max_abs_diff"]["delta"]
    if ref_err["max_abs_diff"] < 0.1:
        assert max(m["abs_deg"].values()) < ANGLE_TOL_DEG, m["abs_deg"]
    else:
        # the reference's own first-order error dominates the absolute angles (docstring)
        assert max(m["abs_deg"].values()) < 3 * ref_err["max_abs_diff"], m["abs_deg"]
