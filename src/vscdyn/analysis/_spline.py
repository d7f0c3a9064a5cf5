r"""Not-a-knot cubic spline interpolation on numpy and :func:`scipy.linalg.solve_banded`.

The spline ``S`` through ``(x_i, y_i)``, ``i = 0 .. n-1`` (``x`` strictly increasing), is on
each interval ``[x_i, x_{i+1}]`` (``h_i = x_{i+1} - x_i``, divided difference
``m_i = (y_{i+1} - y_i) / h_i``) the cubic Hermite polynomial of the values ``y_i, y_{i+1}``
and slopes ``s_i, s_{i+1}``:

.. math::

    S(x) = y_i + s_i u + c_{2,i} u^2 + c_{3,i} u^3, \quad u = x - x_i, \qquad
    c_{2,i} = \frac{3 m_i - 2 s_i - s_{i+1}}{h_i}, \quad
    c_{3,i} = \frac{s_i + s_{i+1} - 2 m_i}{h_i^2}.

A continuous second derivative at each interior knot gives (de Boor, *A Practical Guide to
Splines*, 2001, ch. IV)

.. math::

    h_i s_{i-1} + 2 (h_{i-1} + h_i) s_i + h_{i-1} s_{i+1} = 3 (h_i m_{i-1} + h_{i-1} m_i),
    \qquad i = 1 .. n-2.

The not-a-knot end conditions ask a continuous third derivative at ``x_1`` and ``x_{n-2}``
(the first two and the last two intervals are one cubic each).  At ``x_1``,
``c_{3,0} = c_{3,1}``, with the interior equation at ``i = 1`` used to eliminate ``s_2``:

.. math::

    h_1 s_0 + d_0 s_1 = \frac{(h_0 + 2 d_0) h_1 m_0 + h_0^2 m_1}{d_0}, \qquad d_0 = x_2 - x_0,

and symmetrically at the end (``d = x_{n-1} - x_{n-3}``):
``d s_{n-2} + h_{n-3} s_{n-1} = (h_{n-2}^2 m_{n-3} + (2 d + h_{n-2}) h_{n-3} m_{n-2}) / d``.
With these rows the system for the slopes is tridiagonal.  Three points give the parabola
through them, two the straight line (the not-a-knot spline of so few points).  The spline is
evaluated beyond ``[x_0, x_{n-1}]`` by the end intervals' polynomials.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import solve_banded

__all__ = ["not_a_knot_slopes", "cubic_spline"]

FloatArray = NDArray[np.float64]


def not_a_knot_slopes(x: FloatArray, y: FloatArray) -> FloatArray:
    """The slopes ``s_i`` of the not-a-knot cubic spline through ``(x, y)`` (module docstring);
    ``x`` strictly increasing, at least two points."""
    n = x.size
    h = np.diff(x)
    m = np.diff(y) / h
    if n == 2:
        return np.array([m[0], m[0]])
    if n == 3:  # the parabola through the three points
        c = (m[1] - m[0]) / (x[2] - x[0])  # its second divided difference
        return np.array([m[0] - c * h[0], m[0] + c * h[0], m[1] + c * h[1]])
    # banded storage for solve_banded((1, 1), ...): ab[0] the upper, ab[1] the main, ab[2] the
    # lower diagonal (ab[0, j] = A[j-1, j], ab[2, j] = A[j+1, j])
    ab = np.empty((3, n))
    b = np.empty(n)
    ab[1, 1:-1] = 2.0 * (h[:-1] + h[1:])
    ab[0, 2:] = h[:-1]
    ab[2, :-2] = h[1:]
    b[1:-1] = 3.0 * (h[1:] * m[:-1] + h[:-1] * m[1:])
    d0 = x[2] - x[0]
    ab[1, 0], ab[0, 1] = h[1], d0
    b[0] = ((h[0] + 2.0 * d0) * h[1] * m[0] + h[0] ** 2 * m[1]) / d0
    d1 = x[-1] - x[-3]
    ab[1, -1], ab[2, -2] = h[-2], d1
    b[-1] = (h[-1] ** 2 * m[-2] + (2.0 * d1 + h[-1]) * h[-2] * m[-1]) / d1
    ab[0, 0] = ab[2, -1] = 0.0  # outside the matrix
    return solve_banded((1, 1), ab, b, overwrite_ab=True, overwrite_b=True, check_finite=False)


def cubic_spline(x: ArrayLike, y: ArrayLike, xi: ArrayLike) -> FloatArray:
    """The not-a-knot cubic spline through ``(x, y)`` evaluated at ``xi`` (``x`` strictly
    increasing, at least two points, all finite)."""
    xa = np.asarray(x, dtype=np.float64)
    ya = np.asarray(y, dtype=np.float64)
    xq = np.asarray(xi, dtype=np.float64)
    if xa.ndim != 1 or xa.shape != ya.shape or xa.size < 2:
        raise ValueError("cubic_spline: x and y must be 1-D of equal length >= 2")
    if not np.all(np.diff(xa) > 0):
        raise ValueError("cubic_spline: x must be strictly increasing")
    s = not_a_knot_slopes(xa, ya)
    h = np.diff(xa)
    m = np.diff(ya) / h
    i = np.clip(np.searchsorted(xa, xq, side="right") - 1, 0, xa.size - 2)
    hi, si, sj, mi = h[i], s[i], s[i + 1], m[i]
    c3 = (si + sj - 2.0 * mi) / (hi * hi)
    c2 = (3.0 * mi - 2.0 * si - sj) / hi
    u = xq - xa[i]
    return ((c3 * u + c2) * u + si) * u + ya[i]
