r"""Critical clearing time: generic bisection and the classical SMIB equal-area answer.

Bisection
---------
:func:`critical_clearing_time` brackets the stability boundary of any black-box test
``is_stable(t_clear) -> bool`` (typically a full simulation) between a stable ``t_lo``
and an unstable ``t_hi`` and halves the bracket until it is narrower than ``tol``.
The reported ``cct_s`` is the *lower* end of the final bracket, i.e. the longest clearing
time actually verified stable (conservative); the true boundary lies in ``bracket``.

Equal-area criterion (classical SMIB)
-------------------------------------
Swing equation in per unit on the machine base, angle :math:`\delta` [rad]:

.. math::

    \frac{2H}{\omega_s}\ddot\delta = P_m - P_{max} \sin\delta, \qquad \omega_s = 2\pi f_n,

with :math:`P_{max}` equal to ``pmax_pre`` before, ``pmax_fault`` during and
``pmax_post`` after the fault.  Pre-fault equilibrium
:math:`\delta_0 = \arcsin(P_m/P_{pre})`; post-fault unstable equilibrium
:math:`\delta_{max} = \pi - \arcsin(P_m/P_{post})`.  Equating the accelerating area
:math:`A_1 = \int_{\delta_0}^{\delta_c}(P_m - P_f\sin\delta)d\delta` and the decelerating area
:math:`A_2 = \int_{\delta_c}^{\delta_{max}}(P_{post}\sin\delta - P_m)d\delta` gives the
critical clearing angle

.. math::

    \cos\delta_c = \frac{P_m(\delta_{max}-\delta_0) + P_{post}\cos\delta_{max}
                         - P_f\cos\delta_0}{P_{post} - P_f}.

The critical clearing time is the time the fault-on trajectory (starting at rest at
:math:`\delta_0`) takes to reach :math:`\delta_c`.  For :math:`P_f = 0` the fault-on motion
is uniformly accelerated and

.. math::

    t_c = \sqrt{\frac{4H(\delta_c - \delta_0)}{\omega_s P_m}} .

For :math:`P_f > 0` there is no elementary closed form (it is an elliptic integral), so the
fault-on swing equation is integrated with :func:`scipy.integrate.solve_ivp` (DOP853,
``rtol=1e-12``) up to the event :math:`\delta = \delta_c`.  If the fault-on trajectory
turns back before reaching :math:`\delta_c` the system is stable for every clearing time
and ``cct_s`` is ``inf``: since :math:`A_2 - A_1` decreases with the clearing angle, any
clearing at :math:`\delta \le \delta_c` is stable.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .errors import CCTBracketError, CCTError

__all__ = ["CCTSearch", "EqualAreaResult", "critical_clearing_time", "smib_equal_area_cct"]


@dataclass(frozen=True)
class CCTSearch:
    """Result of :func:`critical_clearing_time`."""

    cct_s: float
    """Longest clearing time verified stable (lower end of ``bracket``) [s]."""
    bracket: tuple[float, float]
    """Final ``(stable, unstable)`` clearing times, ``bracket[1] - bracket[0] <= tol``."""
    n_evals: int
    """Number of calls of ``is_stable``."""
    history: list[tuple[float, bool]] = field(default_factory=list)
    """``(t_clear, stable)`` in evaluation order."""

    @property
    def midpoint(self) -> float:
        """Centre of the final bracket (best point estimate, error <= tol/2)."""
        return 0.5 * (self.bracket[0] + self.bracket[1])


def _call(is_stable: Callable[[float], bool], tc: float) -> bool:
    res = is_stable(tc)
    if not isinstance(res, bool | np.bool_):
        raise CCTError(
            f"is_stable({tc:.6g}) returned {res!r} of type {type(res).__name__}; "
            "it must return True (stable) or False (unstable)."
        )
    return bool(res)


def critical_clearing_time(
    is_stable: Callable[[float], bool],
    t_lo: float,
    t_hi: float,
    tol: float = 1e-3,
    *,
    max_evals: int = 200,
) -> CCTSearch:
    """Bisection for the critical clearing time of ``is_stable``.

    ``is_stable(t_lo)`` must be True and ``is_stable(t_hi)`` False (checked first, with a
    :class:`CCTBracketError` otherwise).  Uses ``2 + ceil(log2((t_hi - t_lo) / tol))``
    evaluations.  Assumes a single stable-to-unstable transition inside the bracket.
    """
    for name, val in (("t_lo", t_lo), ("t_hi", t_hi), ("tol", tol)):
        if not isinstance(val, int | float | np.floating) or not math.isfinite(val):
            raise CCTError(f"critical_clearing_time: {name}={val!r} must be a finite number.")
    if not 0.0 <= t_lo < t_hi:
        raise CCTError(f"critical_clearing_time: need 0 <= t_lo < t_hi, got {t_lo}, {t_hi}.")
    if tol <= 0.0:
        raise CCTError(f"critical_clearing_time: tol={tol} must be positive.")
    need = 2 + math.ceil(math.log2((t_hi - t_lo) / tol)) if t_hi - t_lo > tol else 2
    if need > max_evals:
        raise CCTError(
            f"critical_clearing_time: {need} evaluations needed for tol={tol} over "
            f"[{t_lo}, {t_hi}], more than max_evals={max_evals}; raise max_evals or tol."
        )
    history: list[tuple[float, bool]] = []

    def probe(tc: float) -> bool:
        ok = _call(is_stable, tc)
        history.append((float(tc), ok))
        return ok

    if not probe(t_lo):
        raise CCTBracketError(
            f"clearing at t_lo={t_lo:.6g} s is already unstable, so the CCT is below the "
            "bracket; lower t_lo (e.g. towards 0) and retry."
        )
    if probe(t_hi):
        raise CCTBracketError(
            f"clearing at t_hi={t_hi:.6g} s is still stable, so the CCT is above the "
            "bracket; raise t_hi and retry (a system stable for any clearing time has no CCT)."
        )
    lo, hi = float(t_lo), float(t_hi)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if probe(mid):
            lo = mid
        else:
            hi = mid
    return CCTSearch(cct_s=lo, bracket=(lo, hi), n_evals=len(history), history=history)


@dataclass(frozen=True)
class EqualAreaResult:
    """Classical SMIB critical clearing angle and time."""

    cct_s: float
    """Critical clearing time [s]; ``inf`` if the fault-on trajectory never reaches
    ``delta_cr``."""
    delta0_rad: float
    delta_cr_rad: float
    delta_max_rad: float
    method: str
    """``"closed form"`` (P_fault = 0), ``"ode"`` or ``"never reaches delta_cr"``."""


def _positive(name: str, val: float) -> float:
    v = float(val)
    if not math.isfinite(v) or v <= 0.0:
        raise CCTError(f"smib_equal_area_cct: {name}={val!r} must be a positive number.")
    return v


def smib_equal_area_cct(
    pm: float,
    pmax_pre: float,
    pmax_fault: float,
    pmax_post: float,
    H: float,
    f_n: float,
    *,
    t_max: float = 20.0,
) -> EqualAreaResult:
    """CCT of the classical SMIB by the equal-area criterion (module docstring).

    Powers in per unit of the machine base, ``H`` in s (MW s / MVA), ``f_n`` in Hz.
    ``t_max`` bounds the fault-on integration when ``pmax_fault > 0``.
    """
    pm = _positive("pm", pm)
    pre = _positive("pmax_pre", pmax_pre)
    post = _positive("pmax_post", pmax_post)
    h = _positive("H", H)
    ws = 2.0 * math.pi * _positive("f_n", f_n)
    pf = float(pmax_fault)
    if not math.isfinite(pf) or pf < 0.0:
        raise CCTError(f"smib_equal_area_cct: pmax_fault={pmax_fault!r} must be >= 0.")
    if pm >= pre:
        raise CCTError(
            f"smib_equal_area_cct: pm={pm} >= pmax_pre={pre}: no pre-fault equilibrium; "
            "lower the loading or raise pmax_pre."
        )
    if pm >= post:
        raise CCTError(
            f"smib_equal_area_cct: pm={pm} >= pmax_post={post}: no post-fault equilibrium, "
            "the system is unstable for any clearing time."
        )
    if pf >= post:
        raise CCTError(
            f"smib_equal_area_cct: pmax_fault={pf} >= pmax_post={post}: the 'fault' does not "
            "reduce the transfer capability; check the three reactances."
        )
    d0 = math.asin(pm / pre)
    dmax = math.pi - math.asin(pm / post)
    if d0 >= dmax:
        raise CCTError(
            f"smib_equal_area_cct: the pre-fault angle {d0:.4f} rad lies beyond the post-fault "
            f"unstable equilibrium {dmax:.4f} rad: unstable for any clearing time."
        )
    cos_dc = (pm * (dmax - d0) + post * math.cos(dmax) - pf * math.cos(d0)) / (post - pf)
    if cos_dc > math.cos(d0):
        raise CCTError(
            "smib_equal_area_cct: the decelerating area after clearing at delta0 is smaller "
            "than needed: unstable even for instantaneous clearing."
        )
    if cos_dc < math.cos(dmax):
        # clearing at any angle up to delta_max is stable
        return EqualAreaResult(math.inf, d0, dmax, dmax, "never reaches delta_cr")
    dc = math.acos(cos_dc)
    if pf == 0.0:
        tc = math.sqrt(4.0 * h * (dc - d0) / (ws * pm))
        return EqualAreaResult(tc, d0, dc, dmax, "closed form")

    def rhs(_t: float, x: np.ndarray) -> list[float]:
        return [x[1], ws / (2.0 * h) * (pm - pf * math.sin(x[0]))]

    def reach(_t: float, x: np.ndarray) -> float:
        return x[0] - dc

    reach.terminal = True  # type: ignore[attr-defined]
    reach.direction = 1.0  # type: ignore[attr-defined]
    from scipy.integrate import solve_ivp  # here: the package's import does not pay for it

    sol = solve_ivp(
        rhs, (0.0, t_max), [d0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12, events=reach
    )
    if not sol.success:  # pragma: no cover - DOP853 on a pendulum does not fail
        raise CCTError(f"smib_equal_area_cct: fault-on integration failed: {sol.message}")
    if sol.t_events[0].size == 0:
        return EqualAreaResult(math.inf, d0, dc, dmax, "never reaches delta_cr")
    return EqualAreaResult(float(sol.t_events[0][0]), d0, dc, dmax, "ode")
