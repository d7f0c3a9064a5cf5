"""Events as data.

Each event is a small frozen dataclass with the times at which it acts. The simulation loop
stops exactly at those times, applies the change to the network or a device, re-solves the
algebraic variables (so that the state is consistent) and restarts the integrator.

- :class:`Fault`: a three-phase fault from ``bus`` to ground through ``r + j x`` (pu on the
  system base) between ``t_on`` and ``t_off``.
- :class:`LineTrip`: a branch out of service at ``t``; back in at ``t_reclose`` if given.
- :class:`GeneratorTrip`: a machine disconnected at ``t`` (it injects no current afterwards).
- :class:`SetpointStep`: a device parameter set to ``value`` (or changed by ``delta``) at ``t``,
  e.g. ``SetpointStep("exc.1_1.vref", t=1.0, delta=0.05)`` or ``"upfc.U1.p_ref"``.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Fault:
    bus: str
    t_on: float
    t_off: float | None = None
    r: float = 0.0
    x: float = 1e-4

    def times(self) -> list[float]:
        return [self.t_on] + ([self.t_off] if self.t_off is not None else [])


@dataclass(frozen=True)
class LineTrip:
    branch: str
    t: float
    t_reclose: float | None = None

    def times(self) -> list[float]:
        return [self.t] + ([self.t_reclose] if self.t_reclose is not None else [])


@dataclass(frozen=True)
class GeneratorTrip:
    generator: str
    t: float

    def times(self) -> list[float]:
        return [self.t]


@dataclass(frozen=True)
class SetpointStep:
    target: str  # "<kind>.<name>.<parameter>"
    t: float
    value: float | None = None
    delta: float | None = None

    def times(self) -> list[float]:
        return [self.t]


Event = Fault | LineTrip | GeneratorTrip | SetpointStep
