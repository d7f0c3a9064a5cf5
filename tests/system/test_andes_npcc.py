"""NPCC 140-bus (27 GENROU, 21 GENCLS, 24 IEEEX1, 29 TGOV1) against ANDES on the same files.

Reference: tests/reference/data/npcc_full.csv (+ .json: ANDES 2.0.0, trapezoid at 1/480 s with
1/7680 s around the fault, bus-55 fault 1.0-1.1 s, r = 0, x = 1e-4). Tolerances are the
project's (0.5 deg, 1e-4 pu, 0.005 pu). Angles are compared relative to the first machine:
no bus is fixed in this case and both simulators drift with the post-fault frequency.
Measured: 0.17 deg (machine 23_2), 1.5e-5 pu, 5.7e-5 pu at dt = 1/240 s; the angle residue is
the IEEEX1 limits, which ANDES scales by the terminal voltage and PSS/E (and vscdyn) do not.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import vscdyn

ROOT = Path(__file__).resolve().parents[2]
REF = ROOT / "tests" / "reference" / "data" / "npcc_full.csv"
DATA = ROOT / "tests" / "data" / "npcc"


@pytest.mark.skipif(not REF.exists(), reason="no ANDES reference for npcc_full")
def test_npcc_full_matches_andes():
    ref = pd.read_csv(REF)
    t = ref["t"].to_numpy()
    case = vscdyn.load_case(str(DATA / "npcc.raw"), dyr=str(DATA / "npcc_full.dyr"))
    res = vscdyn.simulate(case, float(t[-1]), [vscdyn.Fault("55", 1.0, 1.1)], dt=1 / 240)
    assert res.status == "completed"
    keep = (np.abs(t - 1.0) > 2e-3) & (np.abs(t - 1.1) > 2e-3)  # not at the switching instants
    gens = [c[4:-6] for c in ref.columns if c.endswith(".delta")]
    assert len(gens) == 48
    g0 = gens[0]
    for g in gens:
        ours = np.interp(t, res.t, res[f"gen.{g}.delta"] - res[f"gen.{g0}.delta"])
        theirs = (ref[f"gen.{g}.delta"] - ref[f"gen.{g0}.delta"]).to_numpy()
        assert np.rad2deg(np.abs(ours - theirs)[keep]).max() < 0.5, g
        w = np.interp(t, res.t, res[f"gen.{g}.omega"]) - ref[f"gen.{g}.omega"].to_numpy()
        assert np.abs(w[keep]).max() < 1e-4, g
    for c in (c for c in ref.columns if c.endswith(".v")):
        dv = np.interp(t, res.t, res[c]) - ref[c].to_numpy()
        assert np.abs(dv[keep]).max() < 0.005, c
