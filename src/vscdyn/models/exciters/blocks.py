"""Small transfer-function helpers of the control models (exciters; governors and PSS too).

Each block is written as a state ``x`` with ``T * dx/dt = f`` plus an explicit output, so that
a time constant of zero (common in dyr data) turns the state into an algebraic variable
(``mass() = T``) and the output into the right static relation:

- lag ``K/(1 + sT)``: ``T x' = K u - x``, ``y = x`` (``T = 0``: ``y = K u``);
- lead-lag ``(1 + sTa)/(1 + sTb)``: ``Tb x' = u - x``, ``y = x + (Ta/Tb)(u - x)``
  (``Tb = 0``: ``y = u``);
- washout ``K s/(1 + sT)``: ``T x' = u - x``, ``y = (K/T)(u - x)``; with ``T = 0`` this is a
  pure derivative, which is not representable, so the output is 0 and models require
  ``T > 0`` where the block matters.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..base import NP_OPS

# Each helper takes arrays, or one instance's Python floats with ``ops = PY_OPS`` (the scalar
# path of contract rule 9).


def ratio(a: np.ndarray, b: np.ndarray, ops: Any = NP_OPS) -> np.ndarray:
    """``a/b`` where ``b != 0``, else 0."""
    nz = b != 0
    return ops.where(nz, a / ops.where(nz, b, 1.0), 0.0)


def leadlag_out(u: np.ndarray, x: np.ndarray, ta: np.ndarray, tb: np.ndarray,
                ops: Any = NP_OPS) -> np.ndarray:
    """Output of ``(1 + s ta)/(1 + s tb)`` with state ``x`` (``tb x' = u - x``)."""
    return ops.where(tb > 0, x + ratio(ta, tb, ops) * (u - x), u)


def washout_out(u: np.ndarray, x: np.ndarray, k: np.ndarray, t: np.ndarray,
                ops: Any = NP_OPS) -> np.ndarray:
    """Output of ``k s/(1 + s t)`` with state ``x`` (``t x' = u - x``); 0 when ``t = 0``."""
    return ratio(k, t, ops) * (u - x)


def limited_lag_rhs(k_u: np.ndarray, x: np.ndarray, t: np.ndarray, lo: np.ndarray,
                    hi: np.ndarray, ops: Any = NP_OPS) -> np.ndarray:
    """Right-hand side of a non-windup lag ``T x' = K u - x`` in ``[lo, hi]``.

    With ``T > 0`` the model declares ``nonwindup`` for ``x`` and the assembly holds it at its
    limits. With ``T = 0`` the row is algebraic, so the limit is applied to the input instead:
    ``0 = clip(K u, lo, hi) - x``.
    """
    return ops.where(t > 0, k_u, ops.clip(k_u, lo, hi)) - x
