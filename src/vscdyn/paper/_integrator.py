"""TR-BDF2 whose Newton falls back to full Newton (Jacobian refreshed at each iterate).

The engine's modified Newton (:class:`vscdyn.sim.integrator.Newton`) keeps the Jacobian of the
step's starting point and, when that fails, retries with the Jacobian of the *same* point. When
a converter limit switches on within a step (the UPFC's series converter saturating at fault
inception) that Jacobian describes the unsaturated converter, the chord iteration contracts at
a rate of about 0.8 and the step fails. Full Newton from the same start converges in 3-4
iterations. This class adds that fallback; it is registered as ``"trbdf2_fn"`` and used by the
paper reproduction. It is a proposal for the engine (the fallback belongs in ``Newton.solve``).
"""

from __future__ import annotations

import numpy as np

from ..errors import SimulationError
from ..sim.integrator import INTEGRATORS, TRBDF2, Newton


class FallbackNewton(Newton):
    """:class:`Newton` plus a full-Newton fallback (one Jacobian per iteration)."""

    fallbacks: int = 0

    def solve(self, sys, z0: np.ndarray, t: float, dh: float, resid) -> np.ndarray:
        try:
            return super().solve(sys, z0, t, dh, resid)
        except SimulationError:
            pass
        z = z0.copy()
        self.fallbacks += 1
        for _it in range(2 * self.max_iter):
            self._factor(sys, z, t, dh)
            R = resid(z)
            self.counters.nfev += 1
            self.counters.newton_iters += 1
            if not np.all(np.isfinite(R)):
                break
            dz = self.lu.solve(-R)
            z += dz
            if float(np.max(np.abs(dz), initial=0.0)) <= self.tol:
                self.eta = 1.0
                return z
        name, val = sys.worst(resid(z))
        raise SimulationError(
            f"Newton iteration did not converge at t = {t:.6g} s, even with the Jacobian "
            f"refreshed at every iterate (largest residual {val:.3g} in the equation of {name});"
            " try a smaller time step")


class TRBDF2FullNewtonFallback(TRBDF2):
    """TR-BDF2 with :class:`FallbackNewton`."""

    name = "trbdf2_fn"

    def __init__(self, tol: float = 1e-6):
        super().__init__(tol=tol)
        self.newton = FallbackNewton(tol=tol)
        self.counters = self.newton.counters


INTEGRATORS.setdefault(TRBDF2FullNewtonFallback.name, TRBDF2FullNewtonFallback)
