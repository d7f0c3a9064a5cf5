"""Implicit integrators for ``M z' = F(z, t)``.

**TR-BDF2** (Bank et al. 1985; Hosea & Shampine 1996), the default: a trapezoidal stage to
``t + gamma*h`` followed by a BDF2 stage to ``t + h``, with ``gamma = 2 - sqrt(2)``::

    M (z_g - z_n)  = (gamma h / 2) (F(z_g) + F(z_n))
    M (z_1 - [z_g - (1-gamma)^2 z_n] / (gamma (2-gamma))) = ((1-gamma)/(2-gamma)) h F(z_1)

It is one-step (it restarts at events without a start-up procedure), second-order and
L-stable: a fast mode (a converter current loop of a millisecond at a step of several ms) is
damped, not left ringing as with the trapezoidal rule. With this ``gamma`` both stages have the
same iteration matrix ``M - d h J`` (``d = gamma/2 = (1-gamma)/(2-gamma)``), so one sparse LU
serves both. Rows with ``M = 0`` (algebraic equations) are solved as ``F = 0`` at each stage.

**BE** (backward Euler) is kept for comparison and for the first-order check of the tests.

Newton is *modified*: the LU of the iteration matrix is kept across steps while it converges
quickly; it is refreshed when the contraction rate is poor, after ``max_age`` steps, at events,
or when the step size changes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.linalg.lapack import dgetrf as _getrf
from scipy.linalg.lapack import dgetrs as _getrs

from ..errors import SimulationError
from .system import System

_all = np.logical_and.reduce
_max = np.maximum.reduce

GAMMA = 2.0 - np.sqrt(2.0)
D_TRBDF2 = GAMMA / 2.0


#: up to this many variables the iteration matrix is factored as a dense matrix (LAPACK), above
#: by SuperLU; OpenBLAS factors such a matrix in one thread (m n < 10000)
DENSE_LU_MAX = 99


class DenseLU:
    """LU factors of a dense matrix with the ``solve`` of scipy's SuperLU object; LAPACK's
    getrf/getrs called directly (``scipy.linalg.lu_solve``'s checks cost more than the solve
    at this size). Raises RuntimeError for an exactly singular matrix, as ``splu`` does."""

    def __init__(self, A: np.ndarray):
        lu, piv, info = _getrf(A, overwrite_a=True)
        if info > 0:
            raise RuntimeError(f"Factor is exactly singular (pivot {info - 1} is zero)")
        if info < 0:  # pragma: no cover
            raise ValueError(f"getrf: illegal argument {-info}")
        self._lu, self._piv = lu, piv

    def solve(self, b: np.ndarray) -> np.ndarray:
        x, info = _getrs(self._lu, self._piv, b)
        return x


@dataclass
class Counters:
    """Work counters (as scipy's ``nfev``, ``njev``, ``nlu``)."""

    steps: int = 0
    nfev: int = 0
    njev: int = 0
    nlu: int = 0
    newton_iters: int = 0
    rejected: int = 0

    def as_dict(self) -> dict[str, int]:
        return dict(self.__dict__)


@dataclass
class Newton:
    """Modified Newton with a cached LU of ``M - d h J``."""

    tol: float = 1e-5
    max_iter: int = 12
    max_age: int = 50
    slow_iter: int = 2  # a solve needing more iterations refreshes the Jacobian next time
    counters: Counters = field(default_factory=Counters)
    #: factor dense above DENSE_LU_MAX too (set for a run by the compiled step, whose LU is
    #: dense, so that the steps it gives back use the same kind of factors)
    dense: bool = False

    def __post_init__(self) -> None:
        self.lu = None
        self.key: float | None = None
        self.age = 0
        self.eta = 1.0

    def invalidate(self) -> None:
        self.lu = None
        self.eta = 1.0

    def _factor(self, sys: System, z: np.ndarray, t: float, dh: float) -> None:
        try:
            if sys.nz <= DENSE_LU_MAX or self.dense:
                A = sys.jacobian_dense(z, t)
                self.counters.njev += 1
                A *= -dh
                A.flat[:: sys.nz + 1] += sys.M  # M - dh J
                self.lu = DenseLU(A)
            elif getattr(sys, "evaluator", None) is not None:
                # compiled evaluator: fixed pattern, KLU (symbolic analysis reused) or SuperLU
                self.lu = sys.evaluator.factor(z, t, dh)
                self.counters.njev += 1
            else:
                J = sys.jacobian(z, t)
                self.counters.njev += 1
                self.lu = spla.splu((sp.diags(sys.M) - dh * J).tocsc())
        except RuntimeError as exc:  # singular
            raise SimulationError(
                f"singular iteration matrix at t = {t:.6g} s ({exc}); an island without a "
                "source, or a device whose equations do not determine its variables") from None
        self.counters.nlu += 1
        self.key = dh
        self.age = 0

    def solve(self, sys: System, z0: np.ndarray, t: float, dh: float,
              resid) -> np.ndarray:
        """Solve ``resid(z) = 0`` where ``resid`` has Jacobian ``M - dh J``.

        Convergence test of Hairer & Wanner (IV.8): with the contraction rate ``theta``
        estimated from successive increments, ``eta = theta/(1 - theta)`` bounds the remaining
        error by ``eta*|dz|``; the first iteration uses the rate of the previous solve.
        """
        fresh = False
        if self.lu is None or self.key is None or abs(self.key - dh) > 1e-12 * abs(dh) \
                or self.age >= self.max_age:
            self._factor(sys, z0, t, dh)
            fresh = True
        for _attempt in range(2):
            z = z0.copy()
            prev = None
            ok = False
            eta = max(self.eta, 1e-4) ** 0.8
            for _it in range(self.max_iter):
                R = resid(z)
                self.counters.nfev += 1
                self.counters.newton_iters += 1
                if not _all(np.isfinite(R)):  # (the ufunc reductions: no Python wrapper)
                    break
                dz = self.lu.solve(R)  # the increment is -dz (the solve is linear: exact)
                z -= dz
                nd = float(_max(np.abs(dz, out=dz))) if dz.size else 0.0  # (dz is ours)
                if prev is not None:
                    theta = nd / prev if prev > 0 else 0.0
                    if theta > 0.9:
                        break
                    eta = theta / (1.0 - theta)
                if eta * nd <= self.tol or nd <= 1e-3 * self.tol:
                    ok = True
                    break
                prev = nd
            if ok:
                self.eta = eta
                self.age += 1
                if _it >= self.slow_iter:  # slow contraction: the Jacobian is stale
                    self.age = self.max_age
                return z
            self.eta = 1.0
            if fresh:
                break
            self._factor(sys, z0, t, dh)
            fresh = True
        return self._full_newton(sys, z0, t, dh, resid)

    def _full_newton(self, sys: System, z0: np.ndarray, t: float, dh: float,
                     resid) -> np.ndarray:
        """Last resort: the Jacobian refreshed at every iterate.

        When a limit switches inside a step (a converter saturating at fault inception), the
        Jacobian of the step's starting point describes the unsaturated device and the chord
        iteration contracts too slowly; full Newton from the same start converges.
        """
        z = z0.copy()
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
                self.age = 0
                return z
        F = resid(z)
        name, val = sys.worst(F)
        raise SimulationError(
            f"Newton iteration did not converge at t = {t:.6g} s, even with the Jacobian "
            f"refreshed at every iterate (largest residual {val:.3g} in the equation of {name});"
            " try a smaller time step, or check the device parameters and the operating point")


class TRBDF2:
    """Second-order, L-stable one-step method; see the module docstring.

    Error estimate for adaptive steps (Hosea & Shampine 1996): the method is the ESDIRK with
    weights ``b = (w, w, d)``, ``w = sqrt(2)/4``; its embedded third-order companion has
    ``b_hat = ((1-w)/3, w + 1/3, d/3)``. With the stage values ``k_i = F(z_i)`` (recovered from
    the stage equations, no extra evaluation) the estimate ``h sum (b_hat - b)_i k_i`` is
    filtered through the iteration matrix, ``err = (M - d h J)^{-1} h sum (b_hat - b)_i k_i``,
    which keeps it bounded on stiff components.
    """

    name = "trbdf2"
    order = 2
    W = np.sqrt(2.0) / 4.0
    E = np.array([(1.0 - 4.0 * np.sqrt(2.0) / 4.0) / 3.0, 1.0 / 3.0, -2.0 * D_TRBDF2 / 3.0])

    def __init__(self, tol: float = 1e-5):
        self.newton = Newton(tol=tol)
        self.counters = self.newton.counters
        self._zdot: np.ndarray | None = None
        self._f_next: np.ndarray | None = None
        self.error: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the Jacobian and the predictor (after an event)."""
        self.newton.invalidate()
        self._zdot = None
        self._f_next = None

    def forget_derivative(self) -> None:
        """The state was changed outside the integrator (limits clipped): re-evaluate F."""
        self._f_next = None

    def step(self, sys: System, t: float, z: np.ndarray, h: float,
             estimate: bool = False) -> np.ndarray:
        M = sys.M
        dh = D_TRBDF2 * h
        if self._f_next is None:
            Fn = sys.residual(z, t)
            self.counters.nfev += 1
            expl = np.where(sys.is_alg, 0.0, Fn)
        else:
            expl = self._f_next
        tg = t + GAMMA * h
        # (the vector expressions below in place on new arrays: the same operations, in the
        # same order, as the textbook forms in the comments)
        if self._zdot is None:
            zg0 = z
        else:  # z + GAMMA h zdot
            zg0 = self._zdot * (GAMMA * h)
            zg0 += z

        mdh = -dh

        def r1(y: np.ndarray) -> np.ndarray:
            # M (y - z) - dh (F + expl), in place on the fresh F (the same operations:
            # a - b is a + (-b), and (-dh) x is -(dh x), exactly)
            F = sys.residual(y, tg)
            F += expl
            F *= mdh
            d = y - z
            d *= M
            F += d
            return F

        zg = self.newton.solve(sys, zg0, tg, dh, r1)
        c1 = 1.0 / (GAMMA * (2.0 - GAMMA))
        c0 = (1.0 - GAMMA) ** 2 * c1
        base = c1 * zg  # c1 zg - c0 z
        base -= c0 * z
        t1 = t + h
        z10 = zg - z  # z + (zg - z) / GAMMA
        z10 /= GAMMA
        z10 += z

        def r2(y: np.ndarray) -> np.ndarray:
            F = sys.residual(y, t1)  # M (y - base) - dh F, in place as in r1
            F *= mdh
            d = y - base
            d *= M
            F += d
            return F

        z1 = self.newton.solve(sys, z10, t1, dh, r2)
        # F at the stages from the stage equations (differential rows; algebraic rows are 0)
        k3 = z1 - base  # M (z1 - base) / dh
        k3 *= M
        k3 /= dh
        if estimate:
            k2 = M * (zg - z) / dh - expl
            e = self.E
            self.error = self.newton.lu.solve(h * (e[0] * expl + e[1] * k2 + e[2] * k3))
        self._f_next = k3
        zd = z1 - z  # (z1 - z) / h
        zd /= h
        self._zdot = zd
        self.counters.steps += 1
        return z1


class BackwardEuler:
    """First-order, L-stable; ``M (z_1 - z_n) = h F(z_1)``."""

    name = "be"
    order = 1

    def __init__(self, tol: float = 1e-5):
        self.newton = Newton(tol=tol)
        self.counters = self.newton.counters
        self._zdot: np.ndarray | None = None

    def reset(self) -> None:
        self.newton.invalidate()
        self._zdot = None

    def forget_derivative(self) -> None:
        pass

    def step(self, sys: System, t: float, z: np.ndarray, h: float,
             estimate: bool = False) -> np.ndarray:
        M = sys.M
        t1 = t + h
        z0 = z if self._zdot is None else z + h * self._zdot

        def r(y: np.ndarray) -> np.ndarray:
            return M * (y - z) - h * sys.residual(y, t1)

        z1 = self.newton.solve(sys, z0, t1, h, r)
        self._zdot = (z1 - z) / h
        self.counters.steps += 1
        return z1


class TRBDF2DampedStart(TRBDF2):
    """TR-BDF2 whose first step after every reset (an event, a device switching mode) is a
    backward-Euler step.

    The trapezoidal stage uses ``F(z_n)``; just after a discontinuity (a fault applied to a
    converter whose current loop acts in milliseconds) that derivative is large and changes
    within the step, and the stage carries it across the whole stage: the current overshoots
    past a limiter that the exact solution never crosses. A backward-Euler step needs no
    ``F(z_n)``. One first-order step per discontinuity keeps the method's global order 2.
    """

    name = "trbdf2-be"

    def __init__(self, tol: float = 1e-5):
        super().__init__(tol)
        self._be = BackwardEuler.step.__get__(self)
        self._start = True

    def reset(self) -> None:
        super().reset()
        self._start = True

    def step(self, sys: System, t: float, z: np.ndarray, h: float,
             estimate: bool = False) -> np.ndarray:
        if not self._start:
            return super().step(sys, t, z, h, estimate)
        z1 = self._be(sys, t, z, h)
        self._start = False  # (a failed step is retried, smaller, as backward Euler again)
        self._f_next = None  # the next stage re-evaluates F at z1
        self.error = None
        return z1


INTEGRATORS = {"trbdf2": TRBDF2, "be": BackwardEuler, "trbdf2-be": TRBDF2DampedStart}


def solve_algebraic(sys: System, z: np.ndarray, t: float, tol: float = 1e-10,
                    max_iter: int = 30) -> np.ndarray:
    """Re-solve the algebraic variables with the states held (consistent initial values).

    Full Newton on ``diag(1 - a) dz = 0`` for states and ``F_a(z) = 0`` for algebraic rows;
    with the compiled evaluator the matrix is factored by KLU on the Jacobian's fixed pattern
    (its symbolic analysis shared with the integrator's), a small system's (at most
    ``DENSE_LU_MAX`` variables) by LAPACK, else by SuperLU.
    """
    a = sys.is_alg.astype(float)
    z = z.copy()
    ev = getattr(sys, "evaluator", None) if sys.nz > DENSE_LU_MAX else None
    for _ in range(max_iter):
        F = sys.residual(z, t) * a
        if np.max(np.abs(F), initial=0.0) <= tol:
            return z
        lu = None
        if ev is not None:
            try:
                lu = ev.algebraic_factor(z, t, a)
            except RuntimeError:  # singular: SuperLU below says so (or gives non-finite dz)
                lu = None
        if lu is not None:
            dz = lu.solve(-F)
        elif sys.nz <= DENSE_LU_MAX:  # a small system: dense, as the integrator's own LU
            A = sys.jacobian_dense(z, t)
            A *= a[:, None]
            A.flat[:: sys.nz + 1] += 1.0 - a
            try:
                dz = np.linalg.solve(A, -F)
            except np.linalg.LinAlgError as exc:
                raise SimulationError(f"cannot re-solve the network at t = {t:.6g} s: "
                                      f"{exc}") from None
        else:
            J = sys.jacobian(z, t)
            A = (sp.diags(1.0 - a) + sp.diags(a) @ J).tocsc()
            try:
                dz = spla.spsolve(A, -F)
            except RuntimeError as exc:
                raise SimulationError(f"cannot re-solve the network at t = {t:.6g} s: "
                                      f"{exc}") from None
        if not np.all(np.isfinite(dz)):
            break
        z += dz
    name, val = sys.worst(sys.residual(z, t), sys.is_alg)
    raise SimulationError(
        f"the algebraic equations cannot be solved at t = {t:.6g} s (largest residual {val:.3g} "
        f"at {name}); the network may have collapsed (voltage collapse or a solid fault on a "
        "source bus)")
