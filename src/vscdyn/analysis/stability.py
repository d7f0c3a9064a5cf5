"""Transient-stability tests by simulation: critical clearing time of a bus fault."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

from ..sim.events import Fault
from ..sim.simulate import LossOfSynchronism, prepare, simulate


@dataclass
class CCTResult:
    cct_s: float
    bracket: tuple[float, float]
    evaluations: int
    bus: str


def fault_is_stable(built, bus: str, t_on: float, t_clear: float, t_post: float, dt: float,
                    sync_limit_deg: float = 180.0) -> bool:
    """True when the machines stay in synchronism after a fault cleared after ``t_clear`` s."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LossOfSynchronism)
        res = simulate(built, t_on + t_clear + t_post,
                       [Fault(bus=bus, t_on=t_on, t_off=t_on + t_clear)], dt=dt,
                       sync_limit_deg=sync_limit_deg)
    return res.status == "completed"


def bus_fault_cct(case, bus: str, *, tol: float = 1e-3, t_on: float = 0.1,
                           t_max: float = 1.0, t_post: float = 3.0, dt: float = 0.002,
                           sync_limit_deg: float = 180.0) -> CCTResult:
    """Bisection on the fault duration between 0 (stable) and ``t_max`` (must be unstable)."""
    from ..errors import SimulationError

    built = case if hasattr(case, "system") else prepare(case)
    lo, hi = 0.0, t_max
    n = 0

    def stable(tc: float) -> bool:
        nonlocal n
        n += 1
        return fault_is_stable(built, bus, t_on, tc, t_post, dt, sync_limit_deg)

    if stable(hi):
        raise SimulationError(f"a fault at bus {bus} cleared after {t_max} s is still stable; "
                              "raise t_max (--t-max) to bracket the critical clearing time")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if stable(mid):
            lo = mid
        else:
            hi = mid
    return CCTResult(0.5 * (lo + hi), (lo, hi), n, str(bus))
