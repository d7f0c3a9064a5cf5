"""Quadratic saturation function of PSS/E (machines and DC exciters).

Given two points ``(E1, S1)`` and ``(E2, S2)`` of the saturation factor ``S(E)``, PSS/E uses::

    S(x) = B * (x - A)**2 / x      for x > A,      0 otherwise

so that ``S(E1) = S1`` and ``S(E2) = S2``. With ``a = sqrt(S1*E1 / (S2*E2))``::

    A = (E1 - a*E2) / (1 - a)          B = S2*E2 * (1 - a)**2 / (E2 - E1)**2

Saturation is disabled (``B = 0``) when either factor is zero (the usual "no data" entry).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...errors import CaseError
from ..base import NP_OPS


def quad_sat_coeffs(e1: np.ndarray, s1: np.ndarray, e2: np.ndarray, s2: np.ndarray,
                    who: str = "saturation", source: str | None = None
                    ) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` of the quadratic saturation through ``(E1, S1)`` and ``(E2, S2)``."""
    e1, s1, e2, s2 = (np.asarray(x, dtype=float) for x in (e1, s1, e2, s2))
    on = (s1 > 0) & (s2 > 0)
    A = np.zeros_like(e1)
    B = np.zeros_like(e1)
    if not on.any():
        return A, B
    bad = on & ((e1 <= 0) | (e2 <= 0) | (e1 == e2))
    if bad.any():
        raise CaseError(f"{who}: saturation points need E1, E2 > 0 and E1 != E2 "
                        f"(got E1={e1[bad][0]}, E2={e2[bad][0]})", source)
    a = np.sqrt(np.where(on, s1 * e1, 1.0) / np.where(on, s2 * e2, 1.0))
    bad = on & (np.abs(a - 1.0) < 1e-12)
    if bad.any():
        raise CaseError(f"{who}: saturation data with S1*E1 == S2*E2 define no quadratic curve",
                        source)
    A = np.where(on, (e1 - a * e2) / np.where(on, 1.0 - a, 1.0), 0.0)
    B = np.where(on, s2 * e2 * (1.0 - a) ** 2 / np.where(on, (e2 - e1) ** 2, 1.0), 0.0)
    return A, B


def quad_sat(x: np.ndarray, A: np.ndarray, B: np.ndarray, ops: Any = NP_OPS) -> np.ndarray:
    """``S(x) = B (x - A)^2 / x`` above ``A``, else 0 (``x`` > 0). Arrays, or floats with
    ``ops = PY_OPS``."""
    d = x - A
    return ops.where(x > A, B * (d * d) / ops.maximum(x, 1e-6), 0.0)


def quad_sat_times_x(x: np.ndarray, A: np.ndarray, B: np.ndarray,
                     ops: Any = NP_OPS) -> np.ndarray:
    """``S(x) * x = B (x - A)^2`` above ``A``, else 0 (valid for any sign of ``x``)."""
    d = x - A
    return ops.where(x > A, B * (d * d), 0.0)
