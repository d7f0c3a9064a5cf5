r"""Demonstration ``evaluate`` functions (importable, so they run on workers and Dask).

* :func:`damped_oscillator_metrics`: swing metrics of the synthetic record
  :math:`p = p_0 - A e^{-\sigma\tau}\sin(2\pi f\tau)` after clearing (cheap, ~10 ms).
* :func:`smib_cct_point`: critical clearing time of a classical SMIB by bisection on a
  direct swing-equation integration, compared with the equal-area answer (CPU-bound,
  ~0.3 s per point); used by ``bench/sweep_throughput.py``.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from ..cct import critical_clearing_time, smib_equal_area_cct
from ..metrics import swing_metrics

__all__ = ["damped_oscillator_metrics", "smib_clearing_is_stable", "smib_cct_point"]

T_ON, T_OFF = 1.0, 1.15


def damped_oscillator_metrics(point: dict[str, Any]) -> dict[str, float]:
    """Metrics of a synthetic swing with parameters ``osc.sigma`` [1/s], ``osc.freq_hz``,
    ``osc.amplitude_mw`` (default 100) and ``osc.p0_mw`` (default 500).

    Besides :func:`~vscdyn.analysis.metrics.swing_metrics` keys it returns the exact
    damping ratio ``zeta_exact = sigma / sqrt(sigma^2 + omega^2)``.
    """
    sigma = float(point["osc.sigma"])
    f = float(point["osc.freq_hz"])
    amp = float(point.get("osc.amplitude_mw", 100.0))
    p0 = float(point.get("osc.p0_mw", 500.0))
    if f <= 0:
        raise ValueError(f"osc.freq_hz = {f} must be > 0")
    t = np.round(np.arange(0.0, 15.0, 2e-3), 12)
    tau = np.clip(t - T_OFF, 0.0, None)
    p = np.where(t < T_ON, p0, p0 - amp * np.exp(-sigma * tau) * np.sin(2 * np.pi * f * tau))
    p[(t >= T_ON) & (t < T_OFF)] = p0 - 2.0 * amp
    out = swing_metrics(t, p, T_ON, T_OFF)
    out["zeta_exact"] = sigma / math.hypot(sigma, 2 * math.pi * f)
    return out


def _known_osc() -> list[str]:
    return ["osc.sigma", "osc.freq_hz", "osc.amplitude_mw", "osc.p0_mw"]


damped_oscillator_metrics.known_parameters = _known_osc  # type: ignore[attr-defined]


def smib_clearing_is_stable(
    tc: float, pm: float, pre: float, pf: float, post: float, h: float, f_n: float
) -> bool:
    """Integrate the classical SMIB through a fault cleared after ``tc`` s (no damping);
    unstable if the angle passes the post-fault unstable equilibrium within 5 s."""
    ws = 2 * math.pi * f_n
    d0, dmax = math.asin(pm / pre), math.pi - math.asin(pm / post)

    def rhs(pmax: float):  # noqa: ANN202 - local closure
        return lambda _t, x: [x[1], ws / (2 * h) * (pm - pmax * math.sin(x[0]))]

    x = np.array([d0, 0.0])
    if tc > 0:
        x = solve_ivp(rhs(pf), (0, tc), x, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]
    if x[0] >= dmax:
        return False

    def cross(_t: float, y: np.ndarray) -> float:
        return y[0] - dmax

    cross.terminal, cross.direction = True, 1.0  # type: ignore[attr-defined]
    sol = solve_ivp(rhs(post), (0, 5.0), x, method="DOP853", rtol=1e-10, atol=1e-12, events=cross)
    return sol.t_events[0].size == 0


def smib_cct_point(point: dict[str, Any]) -> dict[str, float]:
    """CCT of a SMIB: parameters ``smib.pm``, ``smib.H``, ``smib.pmax_fault`` and optional
    ``smib.pmax_pre`` (1.8), ``smib.pmax_post`` (1.5), ``smib.f_n`` (60), ``bisect.tol``
    (1e-3).  Returns ``cct_s`` (bisection midpoint), ``cct_equal_area_s``, ``n_evals`` and
    ``cpu_s`` (CPU time of this evaluation, for throughput benchmarks)."""
    cpu0 = time.process_time()
    pm, h = float(point["smib.pm"]), float(point["smib.H"])
    pf = float(point.get("smib.pmax_fault", 0.0))
    pre, post = float(point.get("smib.pmax_pre", 1.8)), float(point.get("smib.pmax_post", 1.5))
    f_n, tol = float(point.get("smib.f_n", 60.0)), float(point.get("bisect.tol", 1e-3))
    ea = smib_equal_area_cct(pm, pre, pf, post, h, f_n)
    res = critical_clearing_time(
        lambda tc: smib_clearing_is_stable(tc, pm, pre, pf, post, h, f_n), 0.0, 2.0, tol=tol
    )
    return {
        "cct_s": res.midpoint,
        "cct_equal_area_s": ea.cct_s,
        "n_evals": float(res.n_evals),
        "cpu_s": time.process_time() - cpu0,
    }
