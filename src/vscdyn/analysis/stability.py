"""Transient stability by simulation: the critical clearing time of a bus fault.

The bisection itself is :func:`vscdyn.analysis.cct.critical_clearing_time`; this module supplies
its stability test: a fault at ``bus`` from ``t_on`` for ``t_clear`` seconds, then ``t_post``
seconds of simulation, stable when no machine lost synchronism (angle spread criterion of
:func:`vscdyn.simulate`).
"""

from __future__ import annotations

import warnings

from ..sim.events import Fault
from ..sim.simulate import LossOfSynchronism, prepare, simulate
from .cct import CCTSearch, critical_clearing_time


def fault_is_stable(built, bus: str, t_on: float, t_clear: float, t_post: float, dt: float,
                    sync_limit_deg: float = 180.0, x_fault: float = 1e-4) -> bool:
    """True when the machines stay in synchronism after a fault cleared after ``t_clear`` s."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LossOfSynchronism)
        res = simulate(built, t_on + t_clear + t_post,
                       [Fault(bus=bus, t_on=t_on, t_off=t_on + t_clear, x=x_fault)], dt=dt,
                       sync_limit_deg=sync_limit_deg)
    return res.status == "completed"


def bus_fault_cct(case, bus: str, *, tol: float = 1e-3, t_on: float = 0.1, t_min: float = 0.0,
                  t_max: float = 1.0, t_post: float = 3.0, dt: float = 0.002,
                  sync_limit_deg: float = 180.0, x_fault: float = 1e-4) -> CCTSearch:
    """Critical clearing time of a three-phase fault at ``bus`` by bisection on simulations.

    ``[t_min, t_max]`` must bracket it (stable, unstable); an error says which end to move.
    Returns the bracket ``(stable, unstable)`` of width ``<= tol``; ``cct_s`` is its stable end.
    """
    built = case if hasattr(case, "system") else prepare(case)
    built.case.bus(bus)  # a clear error for an unknown bus

    def stable(tc: float) -> bool:
        if tc <= 0.0:
            return True
        return fault_is_stable(built, str(bus), t_on, tc, t_post, dt, sync_limit_deg, x_fault)

    return critical_clearing_time(stable, t_min, t_max, tol)
