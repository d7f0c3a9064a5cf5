r"""Modal estimation of ringdown signals with the matrix pencil method.

The signal is modelled as a sum of ``M`` complex exponentials sampled at
``t_k = t_0 + k\,\Delta t``, ``k = 0 .. N-1``:

.. math::

    y_k = \sum_{i=1}^{M} R_i z_i^k, \qquad z_i = e^{(\sigma_i + j\omega_i)\Delta t}.

Matrix pencil (Hua & Sarkar, IEEE Trans. ASSP 38(5), 1990; the SVD / "TLS" variant,
Sarkar & Pereira, IEEE AP Magazine 37(1), 1995):

1. Build the ``(N-L) x (L+1)`` Hankel matrix ``Y[r, c] = y_{r+c}`` with the pencil
   parameter ``L`` (``N/3 <= L <= N/2`` is best in noise).
2. SVD ``Y = U S V^H``.  The model order ``M`` is the number of singular values with
   ``s_i / s_1 > sv_threshold`` (or a fixed ``order``).  The row space of ``Y`` is
   spanned by ``b_i = [1, z_i, ..., z_i^L]``; with ``V' = (V^H)[:M].T`` it holds
   ``b_i = V' c_i``.
3. The shift invariance ``b_i[1:] = z_i b_i[:-1]`` gives ``V'_2 c = z V'_1 c`` with
   ``V'_1 = V'[:-1]``, ``V'_2 = V'[1:]``: the ``z_i`` are the eigenvalues of
   ``pinv(V'_1) V'_2``.
4. Residues ``R_i`` from the linear least-squares fit of ``y_k = sum R_i z_i^k``.

Each complex-conjugate pair (real data) is reported as one real mode

.. math::

    y_i(t) = A_i e^{\sigma_i (t - t_0)} \cos(\omega_i (t - t_0) + \phi_i),
    \qquad A_i = 2|R_i|,\ \phi_i = \arg R_i,

with damping ratio :math:`\zeta_i = -\sigma_i / \sqrt{\sigma_i^2 + \omega_i^2}`.  A real
pole (``z_i > 0``) is a zero-frequency mode ``R_i e^{\sigma_i (t-t_0)}``, reported with
``A_i = |R_i|`` and ``\phi_i \in \{0, \pi\}``; a constant offset is such a mode with
``\sigma_i \approx 0``.  The phase is referred to the first analysed sample ``t_0``.
Modes are sorted by their energy :math:`\sum_k y_i(t_k)^2 \Delta t` over the record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._signal import as_series, dedup_time, is_uniform, resample_uniform
from .errors import ModeEstimationError, NoModeInRangeError, SignalError

__all__ = ["Mode", "MatrixPencilFit", "matrix_pencil", "matrix_pencil_fit", "dominant_mode"]

Detrend = Literal["final", "mean", "none", "difference"]
MIN_SAMPLES = 8


@dataclass(frozen=True)
class Mode:
    """One real mode ``A e^{sigma (t-t0)} cos(2 pi f (t-t0) + phase)``."""

    sigma: float
    """Real part of the continuous-time eigenvalue [1/s] (negative = decaying)."""
    freq_hz: float
    """Oscillation frequency [Hz] (0 for a real pole)."""
    damping_ratio: float
    """``zeta = -sigma / sqrt(sigma^2 + omega^2)``; +-1 for a real pole, 0 if both vanish."""
    amplitude: float
    """Amplitude at ``t0`` in signal units."""
    phase: float
    """Phase at ``t0`` [rad]."""
    energy: float = 0.0
    """Energy of the mode over the analysed record, ``sum y_i(t_k)^2 dt``."""

    @property
    def omega(self) -> float:
        """Angular frequency [rad/s]."""
        return 2.0 * math.pi * self.freq_hz


@dataclass(frozen=True)
class MatrixPencilFit:
    """Full matrix-pencil result: modes plus the data needed to check the fit."""

    modes: list[Mode]
    t0: float
    dt: float
    offset: float
    """Value subtracted before the fit (detrending); add it back to reconstruct."""
    order: int
    singular_values: NDArray[np.float64] = field(repr=False)
    poles: NDArray[np.complex128] = field(repr=False)
    residues: NDArray[np.complex128] = field(repr=False)

    def reconstruct(self, t: ArrayLike) -> NDArray[np.float64]:
        """Evaluate the fitted model (including the detrending offset) at times ``t``."""
        k = (np.asarray(t, dtype=np.float64) - self.t0) / self.dt
        s = np.log(self.poles.astype(np.complex128))  # per-sample continuous pole
        y = (self.residues[None, :] * np.exp(np.outer(k, s))).sum(axis=1)
        return np.real(y) + self.offset


def _damping_ratio(sigma: float, omega: float) -> float:
    mag = math.hypot(sigma, omega)
    return 0.0 if mag == 0.0 else -sigma / mag


def _prepare(
    t: ArrayLike, y: ArrayLike, max_samples: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    ta, ya = as_series(t, y, name="matrix_pencil", min_samples=MIN_SAMPLES)
    ta, ya = dedup_time(ta, ya)
    if ta.size < MIN_SAMPLES:
        raise SignalError(
            f"matrix_pencil: only {ta.size} distinct time stamps, at least {MIN_SAMPLES} "
            "needed; use a longer record or a smaller output step."
        )
    n = ta.size
    if n > max_samples:
        n = max_samples
    if n != ta.size or not is_uniform(ta):
        ta, ya = resample_uniform(ta, ya, n)
    return ta, ya


def _pencil_poles(
    x: NDArray[np.float64],
    order: int | None,
    sv_threshold: float,
    max_order: int | None,
    pencil_fraction: float,
    detrend: str,
) -> tuple[NDArray[np.complex128], NDArray[np.float64], int]:
    """Poles ``z_i``, singular values and model order from the Hankel SVD of ``x``."""
    n = x.size
    pencil = min(max(int(round(pencil_fraction * n)), 2), n - 2)
    rows = n - pencil
    hankel = np.lib.stride_tricks.sliding_window_view(x, pencil + 1)[:rows]
    _, s, vh = np.linalg.svd(hankel, full_matrices=False)
    if s[0] == 0.0:
        raise ModeEstimationError("matrix_pencil: the Hankel matrix is zero.")
    cap = min(pencil, rows, s.size)
    if order is not None:
        if not isinstance(order, int | np.integer) or order < 1 or order > cap:
            raise ModeEstimationError(
                f"matrix_pencil: order={order!r} must be an integer in [1, {cap}] for "
                f"{n} samples (pencil parameter {pencil})."
            )
        m = int(order)
    else:
        m = int(np.count_nonzero(s / s[0] > sv_threshold))
        m = max(1, min(m, cap, max_order if max_order is not None else cap))
    vp = vh[:m].T  # (L+1) x M; columns span the b_i
    z = np.linalg.eigvals(np.linalg.pinv(vp[:-1]) @ vp[1:])
    z = z[np.abs(z) > 1e-12]  # a zero pole carries no information
    if z.size == 0:
        raise ModeEstimationError("matrix_pencil: all estimated poles are zero.")
    return z, s, m


def matrix_pencil_fit(
    t: ArrayLike,
    y: ArrayLike,
    *,
    order: int | None = None,
    sv_threshold: float = 1e-2,
    max_order: int | None = None,
    pencil_fraction: float = 0.4,
    detrend: Detrend = "final",
    max_samples: int = 600,
) -> MatrixPencilFit:
    """Estimate the modes of ``y(t)`` by the SVD matrix pencil (see module docstring).

    Parameters
    ----------
    t, y:
        Time [s] and signal; ``t`` may be non-uniform (it is then resampled onto a
        uniform grid with a cubic spline) and may repeat time stamps (last value kept).
    order:
        Fixed number of complex exponentials ``M`` (a damped sinusoid counts 2, a
        constant 1).  ``None`` selects ``M`` by ``sv_threshold``.
    sv_threshold:
        Keep singular values with ``s_i / s_1 > sv_threshold``.  Use about the
        noise-to-signal amplitude ratio or above; the default ``1e-2`` suits
        30-40 dB SNR and noise-free records whose modes are within 1:100.
    max_order:
        Upper bound on the automatically selected order.
    pencil_fraction:
        Pencil parameter ``L = round(pencil_fraction * N)``; between 1/3 and 1/2.
    detrend:
        ``"final"`` subtracts the last sample, ``"mean"`` the mean, ``"none"`` nothing
        (a constant offset then appears as a zero-frequency mode if its singular value
        passes the threshold), ``"difference"`` estimates the poles from the first
        difference ``y_{k+1} - y_k`` (a constant cancels exactly whatever its size) and
        then fits the constant with the extra pole ``z = 1``; it is stored as ``offset``.
        ``"difference"`` suits noise-free simulation output; differencing lowers the SNR
        of slow modes by about ``omega dt``, so prefer ``"none"`` for noisy measurements.
    max_samples:
        Longer records are resampled to this many points to bound the SVD cost.
    """
    if detrend not in ("final", "mean", "none", "difference"):
        raise ModeEstimationError(
            f"detrend={detrend!r} is not supported; use 'final', 'mean', 'none' or 'difference'."
        )
    if not 0.0 < pencil_fraction < 1.0:
        raise ModeEstimationError(f"pencil_fraction={pencil_fraction} must be in (0, 1).")
    if not 0.0 < sv_threshold < 1.0:
        raise ModeEstimationError(f"sv_threshold={sv_threshold} must be in (0, 1).")
    if max_samples < MIN_SAMPLES:
        raise ModeEstimationError(f"max_samples={max_samples} must be >= {MIN_SAMPLES}.")
    ta, ya = _prepare(t, y, max_samples)
    n = ta.size
    dt = (ta[-1] - ta[0]) / (n - 1)
    if detrend == "difference":
        # (1 - q^-1) annihilates a constant exactly and keeps every other pole z_i
        # (residue R_i (z_i - 1)); the constant is fitted afterwards with the pole z = 1.
        x, offset = np.diff(ya), 0.0
    else:
        offset = {"final": ya[-1], "mean": float(ya.mean()), "none": 0.0}[detrend]
        x = ya - offset
    if np.max(np.abs(x)) <= 1e-12 * np.max(np.abs(ya)) or not np.any(x):
        raise ModeEstimationError(
            "matrix_pencil: the signal is constant after detrending "
            f"(detrend={detrend!r}), so there is no mode to estimate."
        )
    z, s, m = _pencil_poles(x, order, sv_threshold, max_order, pencil_fraction, detrend)
    k = np.arange(n)
    with np.errstate(over="ignore", invalid="ignore"):
        vander = z[None, :] ** k[:, None]
    if not np.all(np.isfinite(vander)):
        raise ModeEstimationError(
            "matrix_pencil: an estimated mode grows so fast that it overflows over the "
            "record; shorten the analysis window or lower the order."
        )
    if detrend == "difference":
        coef, *_ = np.linalg.lstsq(
            np.column_stack([vander, np.ones(n)]), ya.astype(np.complex128), rcond=None
        )
        residues, offset = coef[:-1], float(coef[-1].real)
    else:
        residues, *_ = np.linalg.lstsq(vander, x.astype(np.complex128), rcond=None)

    modes: list[Mode] = []
    for zi, ri, col in zip(z, residues, vander.T, strict=True):
        if zi.imag < 0.0:
            continue  # the conjugate partner carries this pair
        pair = zi.imag > 0.0
        comp = 2.0 * np.real(ri * col) if pair else np.real(ri * col)
        sigma = math.log(abs(zi)) / dt
        omega = abs(math.atan2(zi.imag, zi.real)) / dt
        modes.append(
            Mode(
                sigma=sigma,
                freq_hz=omega / (2.0 * math.pi),
                damping_ratio=_damping_ratio(sigma, omega),
                amplitude=float((2.0 if pair else 1.0) * abs(ri)),
                phase=float(np.angle(ri)) if pair else (0.0 if ri.real >= 0 else math.pi),
                energy=float(np.sum(comp**2) * dt),
            )
        )
    modes.sort(key=lambda md: md.energy, reverse=True)
    return MatrixPencilFit(
        modes=modes,
        t0=float(ta[0]),
        dt=float(dt),
        offset=float(offset),
        order=m,
        singular_values=s,
        poles=z,
        residues=residues,
    )


def matrix_pencil(t: ArrayLike, y: ArrayLike, **kwargs: object) -> list[Mode]:
    """Modes of ``y(t)`` sorted by energy; see :func:`matrix_pencil_fit` for options."""
    return matrix_pencil_fit(t, y, **kwargs).modes  # type: ignore[arg-type]


def dominant_mode(
    modes: list[Mode], fmin: float = 0.1, fmax: float = 3.0, *, required: bool = True
) -> Mode | None:
    """Most energetic mode with ``fmin <= freq_hz <= fmax`` (electromechanical range).

    Raises :class:`NoModeInRangeError` if there is none (or returns ``None`` when
    ``required=False``).
    """
    if not fmin <= fmax:
        raise ModeEstimationError(f"dominant_mode: fmin={fmin} must not exceed fmax={fmax}.")
    inside = [m for m in modes if fmin <= m.freq_hz <= fmax]
    if inside:
        return max(inside, key=lambda m: m.energy)
    if not required:
        return None
    found = ", ".join(f"{m.freq_hz:.3g}" for m in modes) or "none"
    raise NoModeInRangeError(
        f"no mode between {fmin:g} and {fmax:g} Hz (found frequencies [Hz]: {found}); "
        "widen the range, lengthen the window or lower sv_threshold."
    )
