"""Small-signal eigenvalues against ANDES's EIG routine on the same PSS/E files.

References: tests/reference/data/eig_<case>.csv, made by tests/reference/make_andes_refs.py
(settings in the JSON sidecar). Electromechanical modes must agree to 1e-3 (1/s) in real and
imaginary part.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import vscdyn

ROOT = Path(__file__).resolve().parents[2]
REF = ROOT / "tests" / "reference" / "data"
DATA = ROOT / "tests" / "data"

CASES = {
    "kundur_gencls": ("kundur/kundur.raw", "kundur/kundur_gencls_notoggle.dyr"),
    "kundur_full": ("kundur/kundur.raw", "kundur/kundur_full_notoggle.dyr"),
}


def electromechanical(lam: np.ndarray, fmin=0.1, fmax=3.0) -> np.ndarray:
    f = np.abs(lam.imag) / (2 * np.pi)
    sel = (lam.imag > 0) & (f >= fmin) & (f <= fmax)
    out = lam[sel]
    return out[np.argsort(out.imag)]


@pytest.mark.parametrize("name", list(CASES))
def test_electromechanical_modes_match_andes(name):
    ref_file = REF / f"eig_{name}.csv"
    if not ref_file.exists():
        pytest.skip(f"no ANDES eigenvalue reference {ref_file.name} yet")
    ref = pd.read_csv(ref_file)
    lam_ref = electromechanical(ref["real"].to_numpy() + 1j * ref["imag"].to_numpy())
    raw, dyr = CASES[name]
    case = vscdyn.load_case(str(DATA / raw), dyr=str(DATA / dyr))
    er = vscdyn.eigenanalysis(case)
    lam = electromechanical(er.eigenvalues)
    assert len(lam) >= len(lam_ref) > 0
    for lr in lam_ref:
        k = np.argmin(np.abs(lam - lr))
        assert abs(lam[k].real - lr.real) < 1e-3, (lam[k], lr)
        assert abs(lam[k].imag - lr.imag) < 1e-3, (lam[k], lr)
