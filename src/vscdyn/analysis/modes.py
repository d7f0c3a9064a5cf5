r"""Modal estimation of ringdown signals with the matrix pencil method.

The signal is modelled as a sum of ``M`` complex exponentials sampled at
``t_k = t_0 + k\,\Delta t``, ``k = 0 .. N-1``:

.. math::

    y_k = \sum_{i=1}^{M} R_i z_i^k, \qquad z_i = e^{(\sigma_i + j\omega_i)\Delta t}.

Matrix pencil (Hua & Sarkar, IEEE Trans. ASSP 38(5), 1990; the SVD / "TLS" variant,
Sarkar & Pereira, IEEE AP Magazine 37(1), 1995):

1. Build the ``(N-L) x (L+1)`` Hankel matrix ``Y[r, c] = y_{r+c}`` with the pencil
   parameter ``L`` (``N/3 <= L <= N/2`` is best in noise).
2. SVD ``Y = U S V^H`` (of the triangular ``R`` of ``Y = Q R``: the same ``S`` and ``V^H``;
   ``U`` is not needed).  The model order ``M`` is the number of singular values with
   ``s_i / s_1 > sv_threshold`` (or a fixed ``order``).  The row space of ``Y`` is
   spanned by ``b_i = [1, z_i, ..., z_i^L]``; with ``V' = (V^H)[:M].T`` it holds
   ``b_i = V' c_i``.
3. The shift invariance ``b_i[1:] = z_i b_i[:-1]`` gives ``V'_2 c = z V'_1 c`` with
   ``V'_1 = V'[:-1]``, ``V'_2 = V'[1:]``: the ``z_i`` are the eigenvalues of
   ``pinv(V'_1) V'_2`` (formed with the Sherman-Morrison formula, as ``V'`` has orthonormal
   columns).
4. Residues ``R_i`` from the linear least-squares fit of ``y_k = sum R_i z_i^k`` (real data:
   in real unknowns, one pair of them per conjugate pair of poles).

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
from scipy.linalg import lstsq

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


def _vandermonde(z: NDArray[np.complex128], n: int) -> NDArray[np.complex128]:
    """``V[k, i] = z_i^k``, ``k = 0 .. n-1``, by cumulative products along ``k`` (the relative
    rounding error of ``z^k`` grows like ``k`` machine epsilons, as with the power itself)."""
    v = np.empty((n, z.size), dtype=np.result_type(z, np.float64))
    v[0] = 1.0
    v[1:] = z
    with np.errstate(over="ignore", invalid="ignore"):
        np.cumprod(v, axis=0, out=v)
    return v


_OVERFLOW = ("matrix_pencil: an estimated mode grows so fast that it overflows over the "
             "record; shorten the analysis window or lower the order.")


def _fit_residues(
    z: NDArray[np.complex128], b: NDArray[np.float64], constant: bool
) -> tuple[NDArray[np.complex128], float, NDArray[np.intp], NDArray[np.float64]]:
    """Residues ``R`` of the least-squares fit ``b_k = sum R_i z_i^k (+ c)``, ``k = 0 ..
    n-1`` (``c`` with ``constant``, returned; else 0), the poles that carry a mode (``keep``:
    a real pole, or the one of positive imaginary part of a pair) and each such mode over the
    record (``comp[k, j]``: ``2 Re(R z^k)`` for a pair, ``R z^k`` for a real pole).

    The data are real and the poles come in conjugate pairs (the eigenvalues of a real
    matrix, each pair in a row with the positive imaginary part first), so the residues do
    too: with ``R z^k + conj(R z^k) = 2 Re(R) Re(z^k) - 2 Im(R) Im(z^k)`` it is a real
    least-squares problem of the same size in real unknowns (QR with column pivoting, LAPACK
    ``gelsy``), for which the powers of the conjugate partners are not needed.  Poles
    without that structure are fitted as complex."""
    n = b.size
    pos = np.flatnonzero(z.imag > 0.0)
    neg = np.flatnonzero(z.imag < 0.0)
    keep = np.flatnonzero(z.imag >= 0.0)
    if not (neg.size == pos.size and np.array_equal(neg, pos + 1)
            and np.array_equal(z[neg], np.conj(z[pos]))):
        vander = _vandermonde(z, n)
        if not np.all(np.isfinite(vander)):
            raise ModeEstimationError(_OVERFLOW)
        a = np.column_stack([vander, np.ones(n)]) if constant else vander
        coef, *_ = np.linalg.lstsq(a, b.astype(np.complex128), rcond=None)
        res = coef[:-1] if constant else coef
        pair = z.imag[keep] > 0.0
        comp = np.real(res[keep] * vander[:, keep]) * np.where(pair, 2.0, 1.0)
        return res, float(coef[-1].real) if constant else 0.0, keep, comp
    vk = _vandermonde(z[keep], n)
    if not np.all(np.isfinite(vk)):
        raise ModeEstimationError(_OVERFLOW)
    pair = z.imag[keep] > 0.0
    vp, vr = vk[:, pair], vk[:, ~pair].real
    cols = [vp.real, vp.imag, vr] + ([np.ones((n, 1))] if constant else [])
    a = np.hstack(cols)
    coef, *_ = lstsq(a, b, cond=np.finfo(np.float64).eps * max(a.shape),
                     lapack_driver="gelsy", check_finite=False)
    npair, nreal = pos.size, vr.shape[1]
    c1, c2, cr = coef[:npair], coef[npair:2 * npair], coef[2 * npair:2 * npair + nreal]
    residues = np.empty(z.size, dtype=np.complex128)
    residues[pos] = 0.5 * (c1 - 1j * c2)
    residues[neg] = np.conj(residues[pos])
    residues[np.flatnonzero(z.imag == 0.0)] = cr
    comp = np.empty((n, keep.size))
    comp[:, pair] = a[:, :npair] * c1 + a[:, npair:2 * npair] * c2
    comp[:, ~pair] = vr * cr
    return residues, float(coef[-1]) if constant else 0.0, keep, comp


def _modes(z: NDArray[np.complex128], r: NDArray[np.complex128], energy: NDArray[np.float64],
           dt: float) -> list[Mode]:
    """One :class:`Mode` per pole ``z`` (a real pole, or the one of positive imaginary part of
    a pair) with residue ``r`` and ``energy`` (module docstring), in the order given."""
    pair = z.imag > 0.0
    sigma = np.log(np.abs(z)) / dt
    omega = np.abs(np.arctan2(z.imag, z.real)) / dt
    mag = np.hypot(sigma, omega)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(mag == 0.0, 0.0, -sigma / mag)
    amp = np.where(pair, 2.0, 1.0) * np.abs(r)
    phase = np.where(pair, np.angle(r), np.where(r.real >= 0, 0.0, math.pi))
    return [Mode(*row) for row in zip(sigma.tolist(), (omega / (2.0 * math.pi)).tolist(),
                                      zeta.tolist(), amp.tolist(), phase.tolist(),
                                      energy.tolist(), strict=True)]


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


def _right_singular(a: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Singular values and the rows of ``V^H`` of ``a = U S V^H``: for a tall ``a`` those of
    the triangular factor ``R`` of ``a = Q R`` (the same ``S`` and ``V^H``, as ``Q`` has
    orthonormal columns; neither ``Q`` nor ``U`` is formed)."""
    if a.shape[0] > a.shape[1]:
        a = np.linalg.qr(a, mode="r")
    _, s, vh = np.linalg.svd(a, full_matrices=False)
    return s, vh


def _shift_operator(vp: NDArray[np.float64]) -> NDArray[np.float64]:
    """``pinv(V_1) V_2`` (``V_1 = vp[:-1]``, ``V_2 = vp[1:]``) for ``vp`` with orthonormal
    columns: then ``V_1^T V_1 = I - u u^T`` with ``u`` the last row of ``vp``, and by the
    Sherman-Morrison formula ``pinv(V_1) = (I + u u^T / (1 - u^T u)) V_1^T`` (``V_1`` has full
    column rank while ``u^T u < 1``; near 1 the pseudo-inverse is taken from an SVD)."""
    v1, v2, u = vp[:-1], vp[1:], vp[-1]
    uu = float(u @ u)
    if uu > 0.99:
        return np.linalg.pinv(v1) @ v2
    g = v1.T @ v2
    return g + np.outer(u, (u @ g) / (1.0 - uu))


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
    s, vh = _right_singular(hankel)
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
    z = np.linalg.eigvals(_shift_operator(vp))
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
    if detrend == "difference":
        residues, offset, keep, comp = _fit_residues(z, ya, constant=True)
    else:
        residues, _, keep, comp = _fit_residues(z, x, constant=False)
    modes = _modes(z[keep], residues[keep], np.einsum("ij,ij->j", comp, comp) * dt, dt)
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
