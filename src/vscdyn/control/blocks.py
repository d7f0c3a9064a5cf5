"""Control blocks as pure functions ``(inputs, state, params) -> (output, derivative)``.

They are vectorised over instances (numpy arrays) and used inside device models, whose
``residual`` turns the derivatives into state equations.
"""

from __future__ import annotations

import numpy as np


def lag(u: np.ndarray, x: np.ndarray, T: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """First-order lag ``T x' = u - x``; returns ``(x, u - x)`` (the right-hand side of T x')."""
    return x, u - x


def pi_aw(err: np.ndarray, xi: np.ndarray, kp: np.ndarray | float, ki: np.ndarray | float,
          lo: np.ndarray | float, hi: np.ndarray | float,
          kaw: np.ndarray | float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """PI with output limits and anti-windup.

    ``y_un = kp*err + xi``, ``y = clip(y_un, lo, hi)`` and ``xi' = ki*err + kaw*(y - y_un)``
    (back-calculation with gain ``kaw`` in 1/s); with ``kaw = 0`` the integrator is *clamped*:
    it stops when the output is limited and the error pushes further into the limit.
    The integrator state ``xi`` is the integral part itself (units of the output).
    """
    y_un = kp * err + xi
    y = np.clip(y_un, lo, hi)
    dxi = ki * err + kaw * (y - y_un)
    pushing = ((y_un > hi) & (err * np.sign(ki) > 0)) | ((y_un < lo) & (err * np.sign(ki) < 0))
    dxi = np.where((np.asarray(kaw) == 0) & pushing, 0.0, dxi)
    return y, dxi


def limit_magnitude(u: np.ndarray, umax: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Scale a complex vector back to ``|u| <= umax``; returns ``(u_limited, saturated mask)``."""
    mag = np.abs(u)
    sat = mag > umax
    # ufuncs only (np.where costs ~15 ufunc calls on small arrays); mag = 0 gives scale 1
    scale = np.minimum(1.0, umax / np.maximum(mag, 1e-300))
    return u * scale, sat
