"""Sweeps over real cases through the engine target (``case = "<built-in>"``)."""

from __future__ import annotations

import pandas as pd
import pytest

from vscdyn.analysis.errors import SweepSpecError
from vscdyn.analysis.sweep import load_spec, run_sweep


def spec(params: dict) -> dict:
    return {"sweep": {"case": "smib", "metric": "first_negative_swing_mw"},
            "parameters": params}


def test_sweep_over_inertia_and_fault_duration(tmp_path):
    s = load_spec(spec({"gen.1_1.H": {"values": [3.0, 4.0]},
                        "fault.duration": {"values": [0.05, 0.1]},
                        "fault.bus": {"values": [2]}, "sim.tf": {"values": [2.5]}}))
    res = run_sweep(s, None, tmp_path, workers=1, progress=False)
    assert res.n_failed == 0
    df = pd.read_csv(tmp_path / "results.csv")
    piv = df.pivot(index="gen.1_1.H", columns="fault.duration", values="first_negative_swing_mw")
    # physics, not stored numbers: a longer fault swings deeper, more inertia swings less
    assert (piv[0.1] > piv[0.05]).all()
    assert (piv.loc[4.0] < piv.loc[3.0]).all()


@pytest.mark.parametrize("bad", ["gen.9_9.H", "bogus.x", "upfc.U1.r1", "exc.1_1.KA"])
def test_unknown_parameters_are_rejected_before_work(bad):
    """smib has machines 1_1 (GENCLS) and 3_1 (INFBUS), no exciter and no devices."""
    with pytest.raises(SweepSpecError, match="not known"):
        load_spec(spec({bad: {"values": [1.0]}}))
