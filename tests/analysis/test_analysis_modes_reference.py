"""The matrix pencil (``analysis/modes.py``) against the textbook algorithm written out here in
its plainest form (Hua & Sarkar 1990, the SVD variant: the full SVD of the Hankel matrix, the
pseudo-inverse, the complex Vandermonde matrix ``z ** k`` and its complex least squares): the
package computes the same quantities by cheaper but equivalent linear algebra, so poles,
residues and modes agree to round-off, also where the model order is large."""

from __future__ import annotations

import numpy as np
import pytest

from vscdyn.analysis import modes
from vscdyn.analysis.modes import matrix_pencil_fit


def textbook(x: np.ndarray, b: np.ndarray, m_threshold: float, constant: bool):
    """Poles from the Hankel SVD of ``x``; residues fitting ``b`` (with a constant)."""
    n = x.size
    L = min(max(int(round(0.4 * n)), 2), n - 2)
    H = np.array([x[r:r + L + 1] for r in range(n - L)])
    _, s, vh = np.linalg.svd(H)
    m = int(np.count_nonzero(s / s[0] > m_threshold))
    vp = vh[:m].T
    z = np.linalg.eigvals(np.linalg.pinv(vp[:-1]) @ vp[1:])
    z = z[np.abs(z) > 1e-12]
    k = np.arange(b.size)
    V = z[None, :] ** k[:, None]
    A = np.column_stack([V, np.ones(b.size)]) if constant else V
    coef = np.linalg.lstsq(A, b.astype(complex), rcond=None)[0]
    return z, (coef[:-1] if constant else coef), m


def record(nmodes: int, seed: int, n: int = 600, noise: float = 0.0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.02
    amp = 10 ** rng.uniform(-1.5, 0.0, nmodes)
    sig = -rng.uniform(0.02, 0.8, nmodes)
    f = rng.uniform(0.05, 8.0, nmodes)
    ph = rng.uniform(-np.pi, np.pi, nmodes)
    y = 5.0 + sum(a * np.exp(s * t) * np.cos(2 * np.pi * ff * t + p)
                  for a, s, ff, p in zip(amp, sig, f, ph, strict=True))
    return t, y + noise * rng.normal(size=n)


def matched(z_ref: np.ndarray, z: np.ndarray) -> np.ndarray:
    idx = np.array([np.argmin(np.abs(z - zr)) for zr in z_ref])
    assert len(set(idx.tolist())) == z_ref.size
    return idx


@pytest.mark.parametrize("nmodes, noise, seed", [(3, 0.0, 1), (12, 0.0, 2), (30, 1e-4, 3),
                                                  (40, 3e-3, 4)])
@pytest.mark.parametrize("detrend", ["difference", "none"])
def test_same_poles_residues_modes_as_textbook(nmodes, noise, seed, detrend):
    t, y = record(nmodes, seed, noise=noise)
    fit = matrix_pencil_fit(t, y, detrend=detrend)
    x = np.diff(y) if detrend == "difference" else y
    z, r, m = textbook(x, y, 1e-2, constant=detrend == "difference")
    assert fit.order == m
    i = matched(z, fit.poles)
    assert np.max(np.abs(fit.poles[i] - z) / np.abs(z)) < 1e-9
    # residues: relative to the largest (the smallest ones are fitted noise)
    assert np.max(np.abs(fit.residues[i] - r)) < 1e-9 * np.max(np.abs(r))
    dt = 0.02
    for zi, ri in zip(z, r, strict=True):
        if zi.imag < 0:
            continue
        sigma = np.log(abs(zi)) / dt
        mode = min(fit.modes, key=lambda md: abs(md.sigma - sigma)
                   + abs(md.freq_hz - abs(np.angle(zi)) / dt / 2 / np.pi))
        col = 2 * np.real(ri * zi ** np.arange(t.size)) if zi.imag > 0 else np.real(
            ri * zi ** np.arange(t.size))
        assert mode.sigma == pytest.approx(sigma, rel=1e-9, abs=1e-12)
        assert mode.amplitude == pytest.approx((2 if zi.imag > 0 else 1) * abs(ri),
                                               abs=1e-9 * np.max(np.abs(r)))
        assert mode.energy == pytest.approx(np.sum(col ** 2) * dt,
                                            abs=1e-9 * max(md.energy for md in fit.modes))


def test_large_order_as_in_the_paper_job():
    """Some 70-80 poles (many modes and noise at the threshold), as on the job's records."""
    t, y = record(100, 5, noise=1e-3)
    fit = matrix_pencil_fit(t, y, detrend="difference", sv_threshold=3e-3)
    z, r, m = textbook(np.diff(y), y, 3e-3, constant=True)
    assert m >= 70 and fit.order == m
    i = matched(z, fit.poles)
    assert np.max(np.abs(fit.poles[i] - z) / np.abs(z)) < 1e-9
    assert np.max(np.abs(fit.residues[i] - r)) < 1e-9 * np.max(np.abs(r))


def test_shift_operator_is_the_pseudo_inverse_product():
    rng = np.random.default_rng(0)
    for rows, cols, tilt in ((241, 120, 0.0), (241, 120, 6.0), (30, 29, 0.0)):
        a = rng.normal(size=(rows, cols))
        a[-1] *= 1.0 + tilt  # a heavy last row: u^T u near 1 (the pseudo-inverse path)
        vp = np.linalg.qr(a)[0]
        ref = np.linalg.pinv(vp[:-1]) @ vp[1:]
        assert np.allclose(modes._shift_operator(vp), ref, rtol=0, atol=1e-12)


def test_residues_of_unpaired_poles_fitted_as_complex():
    """Poles not in conjugate pairs side by side (the complex fallback) give the same
    residues as the paired order."""
    t, y = record(4, 6)
    fit = matrix_pencil_fit(t, y, detrend="none")
    perm = np.random.default_rng(1).permutation(fit.poles.size)
    r, _, _, _ = modes._fit_residues(fit.poles[perm], y, constant=False)
    assert np.allclose(r, fit.residues[perm], rtol=1e-9, atol=1e-12)
