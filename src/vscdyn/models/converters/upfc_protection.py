"""The UPFC's protection: discrete logic after each time step (contract rule 11).

Series converter: bypassed when ``V_dc`` leaves ``[vdc_byp_lo, vdc_byp_hi]`` or
``|i_s| > is_trip``; restarted once ``V_dc`` is within ``[vdc_ok_lo, vdc_ok_hi]`` and
``|i_s| < restart_margin is_trip`` for ``t_restart``. Shunt converter: blocked when ``V_dc``
leaves ``[vdc_blk_lo, vdc_blk_hi]`` or ``|i_sh| > ish_trip``; restarted once
``|V_i| > e_ok_lo`` for ``t_restart``. The mode flags ``bypass`` and ``block_sh`` and the timers
``t_ok_s``, ``t_ok_sh`` are parameters of the model, which its equations read; see the module
docstring of :mod:`.upfc` ("Ratings and protection").
"""

from __future__ import annotations

from typing import Any

import numpy as np


def protect(model: Any, v: Any, t: float) -> list[str]:
    """Apply the protection of every instance of ``model`` at the point ``v`` (time ``t``);
    returns one log line per action."""
    p = model.p
    out: list[str] = []
    ish = np.hypot(v.ishr, v.ishi)
    is_ = np.hypot(v.isr, v.isi)
    E = np.hypot(v.vmir, v.vmii)
    vdc = v.vdc
    for k in _candidates(model, p, vdc, is_, ish):
        if p.protection[k] == 0:
            continue
        name = model.names[k]
        if p.bypass[k] == 0:
            why = _outside(vdc[k], p.vdc_byp_lo[k], p.vdc_byp_hi[k], "V_dc")
            if is_[k] > p.is_trip[k]:
                why = f"|i_s| = {is_[k]:.3f} pu > is_trip = {p.is_trip[k]:.3g} pu"
            if why:
                p.bypass[k], p.t_ok_s[k] = 1.0, np.nan
                out.append(f"upfc {name}: series converter bypassed ({why})")
        else:
            ok = (p.vdc_ok_lo[k] <= vdc[k] <= p.vdc_ok_hi[k]
                  and is_[k] < p.restart_margin[k] * p.is_trip[k])
            if _timer(p, p.t_ok_s, k, ok, t):
                p.bypass[k] = 0.0
                out.append(f"upfc {name}: series converter restarted (V_dc = "
                           f"{vdc[k]:.3f} pu, |i_s| = {is_[k]:.3f} pu)")
        if p.block_sh[k] == 0:
            why = _outside(vdc[k], p.vdc_blk_lo[k], p.vdc_blk_hi[k], "V_dc")
            if ish[k] > p.ish_trip[k]:
                why = f"|i_sh| = {ish[k]:.3f} pu > ish_trip = {p.ish_trip[k]:.3g} pu"
            if why:
                p.block_sh[k], p.t_ok_sh[k] = 1.0, np.nan
                out.append(f"upfc {name}: shunt converter blocked ({why})")
        elif _timer(p, p.t_ok_sh, k, E[k] > p.e_ok_lo[k], t):
            p.block_sh[k] = 0.0
            out.append(f"upfc {name}: shunt converter restarted (|V_i| = {E[k]:.3f} pu, "
                       f"V_dc = {vdc[k]:.3f} pu)")
    return out


#: relative margin below a current trip level within which :func:`idle` leaves the decision
#: to :func:`protect` (its magnitudes are ``hypot``'s; the squares summed here differ from
#: their squares by a few units in the last place)
_TRIP_MARGIN = 1e-9
#: the variables :func:`idle` reads
_IDLE_VARS = ("vdc", "isr", "isi", "ishr", "ishi")


def idle(model: Any, z: np.ndarray, gidx: np.ndarray, pos: dict[str, int]) -> bool:
    """True when :func:`protect` would do nothing at the system's point ``z``: for every
    instance, protection off, or both converters in service, ``V_dc`` inside both the bypass
    and the blocking windows and both currents below their trip levels (by a margin, so that
    a current at its trip level goes to :func:`protect`). The window tests are
    :func:`protect`'s comparisons (false for a NaN, which acts nowhere there); a NaN current
    or trip level is not idle here (:func:`protect` decides). One gather of the five
    variables from the system's vector, no variable view."""
    p = model.p
    cache = model.__dict__.get("_idle_rows")
    if cache is None or cache[0] is not gidx:
        cache = model._idle_rows = (gidx, gidx[[pos[n] for n in _IDLE_VARS]])
    w = z[cache[1]]  # (5, n)
    if model.n == 1:
        if p.protection[0] == 0:
            return True
        if p.bypass[0] != 0 or p.block_sh[0] != 0:
            return False
        vdc, isr, isi, ishr, ishi = w[:, 0].tolist()
        its, itsh = float(p.is_trip[0]), float(p.ish_trip[0])
        return not (vdc < p.vdc_byp_lo[0] or vdc > p.vdc_byp_hi[0]
                    or vdc < p.vdc_blk_lo[0] or vdc > p.vdc_blk_hi[0]) and (
            its > 0 and isr * isr + isi * isi <= its * its * (1 - _TRIP_MARGIN)) and (
            itsh > 0 and ishr * ishr + ishi * ishi <= itsh * itsh * (1 - _TRIP_MARGIN))
    vdc, isr, isi, ishr, ishi = w
    with np.errstate(invalid="ignore"):
        quiet = ((p.bypass == 0) & (p.block_sh == 0)
                 & ~((vdc < p.vdc_byp_lo) | (vdc > p.vdc_byp_hi)
                     | (vdc < p.vdc_blk_lo) | (vdc > p.vdc_blk_hi))
                 & (p.is_trip > 0) & (isr * isr + isi * isi
                                      <= p.is_trip * p.is_trip * (1 - _TRIP_MARGIN))
                 & (p.ish_trip > 0) & (ishr * ishr + ishi * ishi
                                       <= p.ish_trip * p.ish_trip * (1 - _TRIP_MARGIN)))
    return bool(np.all(quiet | (p.protection == 0)))


#: from this many instances on, the instances to visit are selected by array operations
#: (a fixed cost per model); below, the per-instance checks of the loop cost less
VECTOR_MIN = 16


def _candidates(model: Any, p: Any, vdc: np.ndarray, is_: np.ndarray, ish: np.ndarray):
    """The instances the logic of :func:`protect` can act on (or whose restart timer runs):
    with protection on, a converter bypassed or blocked, or a trip condition holding; the
    others are left unchanged by it. Many instances: these, by the same comparisons
    vectorised; few: all of them (the loop checks each)."""
    if model.n < VECTOR_MIN:
        return range(model.n)
    act = (p.protection != 0) & (
        (p.bypass != 0) | (p.block_sh != 0)
        | (vdc < p.vdc_byp_lo) | (vdc > p.vdc_byp_hi) | (is_ > p.is_trip)
        | (vdc < p.vdc_blk_lo) | (vdc > p.vdc_blk_hi) | (ish > p.ish_trip))
    return np.flatnonzero(act).tolist()


def _timer(p: Any, since: np.ndarray, k: int, ok: bool, t: float) -> bool:
    """Track since when a restart condition holds; True once it held ``t_restart``."""
    if not ok:
        since[k] = np.nan
        return False
    if not np.isfinite(since[k]):
        since[k] = t
    if t - since[k] >= p.t_restart[k] - 1e-12:
        since[k] = np.nan
        return True
    return False


def _outside(x: float, lo: float, hi: float, what: str) -> str:
    if x < lo:
        return f"{what} = {x:.3f} pu < {lo:.3g} pu"
    if x > hi:
        return f"{what} = {x:.3f} pu > {hi:.3g} pu"
    return ""
