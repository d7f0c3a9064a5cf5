"""The integrator name ``"trbdf2_fn"``, kept as an alias of the engine's ``"trbdf2"``.

It was TR-BDF2 with a full-Newton fallback: the engine's modified Newton kept the Jacobian of
the step's starting point, and when the UPFC's series converter saturated within a step (fault
inception) the chord iteration contracted at about 0.8 and the step failed, while full Newton
from the same start converged in 3-4 iterations. The engine's :class:`~vscdyn.sim.integrator.
Newton` now has that fallback itself (``_full_newton``), so the name maps to the engine's class;
it stays registered for code that still asks for it (:mod:`vscdyn.paper.damping`).
"""

from __future__ import annotations

from ..sim.integrator import INTEGRATORS, TRBDF2

INTEGRATORS.setdefault("trbdf2_fn", TRBDF2)
