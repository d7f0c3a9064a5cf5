"""Step-response metrics of a converter run (pure functions of arrays).

For a response ``y(t)`` to an event at ``t0``, with ``y0`` the value just before it and
``yf`` the final value (last sample), ``D = yf - y0``:

- ``rise_time``: time from the first crossing of ``y0 + 0.1 D`` to the first crossing of
  ``y0 + 0.9 D`` (linear interpolation); NaN if ``|D| <= min_step`` (no step to rise to).
- ``overshoot``: ``100 * max(0, max_t s (y - yf)) / |D|`` percent with ``s = sign(D)``; NaN as
  above.
- ``settling_time``: time from ``t0`` after which ``|y - yf|`` stays within ``band`` (an
  absolute tolerance; by default 2% of ``|D|``); 0 if it never leaves the band.
- ``iae``: the integral of ``|e(t)|`` from ``t0`` (trapezoidal), e.g. of the complex current
  error ``i - i*``.
- ``peak_deviation``: ``max |y - ref|`` from ``t0``.
"""

from __future__ import annotations

import math

import numpy as np


def _after(t: np.ndarray, t0: float) -> np.ndarray:
    return t >= t0


def _value_before(t: np.ndarray, y: np.ndarray, t0: float) -> float:
    k = np.flatnonzero(t <= t0)
    return float(y[k[0] if len(k) == 0 else k[-1]]) if len(k) else float(y[0])


def _crossing(t: np.ndarray, y: np.ndarray, level: float, rising: bool) -> float:
    s = (y - level) if rising else (level - y)
    k = np.flatnonzero(s >= 0)
    if len(k) == 0:
        return math.nan
    j = k[0]
    if j == 0:
        return float(t[0])
    a, b = s[j - 1], s[j]
    return float(t[j - 1] + (t[j] - t[j - 1]) * (-a) / (b - a)) if b != a else float(t[j])


def rise_time(t, y, t0: float, min_step: float = 1e-6) -> float:
    t, y = np.asarray(t, float), np.asarray(y, float)
    y0, yf = _value_before(t, y, t0), float(y[-1])
    D = yf - y0
    if abs(D) <= min_step:
        return math.nan
    m = _after(t, t0)
    # the first sample at t0 may be the pre-event value (events appear twice)
    t1 = _crossing(t[m], y[m], y0 + 0.1 * D, D > 0)
    t9 = _crossing(t[m], y[m], y0 + 0.9 * D, D > 0)
    return t9 - t1


def overshoot(t, y, t0: float, min_step: float = 1e-6) -> float:
    t, y = np.asarray(t, float), np.asarray(y, float)
    y0, yf = _value_before(t, y, t0), float(y[-1])
    D = yf - y0
    if abs(D) <= min_step:
        return math.nan
    m = _after(t, t0)
    return 100.0 * max(0.0, float(np.max(np.sign(D) * (y[m] - yf)))) / abs(D)


def settling_time(t, y, t0: float, band: float | None = None) -> float:
    t, y = np.asarray(t, float), np.asarray(y, float)
    y0, yf = _value_before(t, y, t0), float(y[-1])
    if band is None:
        band = 0.02 * abs(yf - y0)
    m = _after(t, t0)
    tt, out = t[m], np.abs(y[m] - yf) > band
    k = np.flatnonzero(out)
    if len(k) == 0:
        return 0.0
    j = k[-1]
    if j + 1 >= len(tt):
        return math.inf
    return float(tt[j + 1] - t0)


def iae(t, e, t0: float) -> float:
    t, e = np.asarray(t, float), np.abs(np.asarray(e))
    m = _after(t, t0)
    tt, ee = t[m], e[m]
    return float(np.sum(0.5 * (ee[1:] + ee[:-1]) * np.diff(tt)))


def peak_deviation(t, y, ref, t0: float) -> float:
    t = np.asarray(t, float)
    m = _after(t, t0)
    return float(np.max(np.abs(np.asarray(y)[m] - np.asarray(ref)[m])))
