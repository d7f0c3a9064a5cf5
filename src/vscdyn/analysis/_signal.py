"""Validation and resampling helpers for sampled time series ``(t, y)``."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._spline import cubic_spline
from .errors import SignalError

__all__ = ["as_series", "dedup_time", "is_uniform", "resample_uniform"]

FloatArray = NDArray[np.float64]


def as_series(
    t: ArrayLike, y: ArrayLike, *, name: str = "signal", min_samples: int = 2
) -> tuple[FloatArray, FloatArray]:
    """Return ``(t, y)`` as float64 1-D arrays after checking them.

    Checks: 1-D, equal lengths, at least ``min_samples`` samples, all finite, real,
    ``t`` non-decreasing.  Raises :class:`SignalError` naming ``name`` otherwise.
    """
    try:
        ta = np.asarray(t, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise SignalError(f"{name}: time vector is not numeric ({exc}).") from exc
    ya_raw = np.asarray(y)
    if np.iscomplexobj(ya_raw):
        raise SignalError(f"{name}: values must be real, got a complex array.")
    try:
        ya = np.asarray(ya_raw, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise SignalError(f"{name}: values are not numeric ({exc}).") from exc
    if ta.ndim != 1 or ya.ndim != 1:
        raise SignalError(
            f"{name}: t and y must be 1-D arrays, got shapes {ta.shape} and {ya.shape}."
        )
    if ta.size != ya.size:
        raise SignalError(f"{name}: t has {ta.size} samples but y has {ya.size}.")
    if ta.size < min_samples:
        raise SignalError(
            f"{name}: {ta.size} samples given, at least {min_samples} needed; "
            "use a longer record or a smaller output step."
        )
    for label, arr in (("t", ta), ("y", ya)):
        bad = ~np.isfinite(arr)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise SignalError(
                f"{name}: {label} contains {int(bad.sum())} non-finite value(s) (NaN/inf), "
                f"first at index {i}; the simulation probably diverged - check the record."
            )
    if np.any(np.diff(ta) < 0):
        i = int(np.flatnonzero(np.diff(ta) < 0)[0])
        raise SignalError(
            f"{name}: time vector decreases at index {i + 1} "
            f"({ta[i]:.9g} -> {ta[i + 1]:.9g}); sort the samples by time."
        )
    return ta, ya


def dedup_time(t: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Drop repeated time stamps, keeping the *last* value at each time.

    Simulators emit two samples at a switching instant (before and after the event);
    the later one is the value that holds afterwards.
    """
    keep = np.ones(t.size, dtype=bool)
    keep[:-1] = np.diff(t) > 0
    return t[keep], y[keep]


def is_uniform(t: FloatArray, rtol: float = 1e-6) -> bool:
    """True if all steps of ``t`` equal their mean within relative ``rtol``."""
    dt = np.diff(t)
    mean = dt.mean()
    return bool(mean > 0 and np.max(np.abs(dt - mean)) <= rtol * mean)


def resample_uniform(t: FloatArray, y: FloatArray, n: int) -> tuple[FloatArray, FloatArray]:
    """Resample ``y(t)`` onto ``n`` equally spaced points spanning ``[t[0], t[-1]]``.

    Uses a not-a-knot cubic spline (:func:`._spline.cubic_spline`), so a smooth simulated
    waveform is reproduced with an error of order ``h^4 y''''`` (``h`` the largest original
    step).
    """
    tu = np.linspace(t[0], t[-1], n)
    return tu, cubic_spline(t, y, tu)
