"""Matrix pencil against synthetic sums of damped sinusoids with known parameters."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vscdyn.analysis.errors import (
    AnalysisError,
    ModeEstimationError,
    NoModeInRangeError,
    SignalError,
)
from vscdyn.analysis.modes import Mode, dominant_mode, matrix_pencil, matrix_pencil_fit

# (amplitude, sigma [1/s], frequency [Hz], phase [rad])
ONE = [(1.0, -0.3, 0.8, 0.3)]
TWO = [(1.0, -0.3, 0.8, 0.3), (0.5, -0.5, 1.7, -1.0)]
THREE = [(1.0, -0.3, 0.8, 0.3), (0.5, -0.5, 1.7, -1.0), (0.3, -0.2, 0.35, 2.0)]


def synth(t: np.ndarray, comps: list[tuple[float, float, float, float]]) -> np.ndarray:
    return sum(a * np.exp(s * t) * np.cos(2 * np.pi * f * t + ph) for a, s, f, ph in comps)


def zeta(sigma: float, f: float) -> float:
    return -sigma / math.hypot(sigma, 2 * math.pi * f)


def closest(modes: list[Mode], f: float) -> Mode:
    return min(modes, key=lambda m: abs(m.freq_hz - f))


@pytest.mark.parametrize("comps", [ONE, TWO, THREE], ids=["1 mode", "2 modes", "3 modes"])
@pytest.mark.parametrize("detrend", ["final", "none"])
def test_noise_free_modes_exact(comps, detrend):
    t = np.arange(0.0, 10.0, 0.02)
    modes = matrix_pencil(t, synth(t, comps), detrend=detrend)
    osc = [m for m in modes if m.freq_hz > 0]
    assert len(osc) == len(comps)
    for a, s, f, ph in comps:
        m = closest(modes, f)
        assert m.freq_hz == pytest.approx(f, rel=1e-9)
        assert m.sigma == pytest.approx(s, rel=1e-9)
        assert m.damping_ratio == pytest.approx(zeta(s, f), rel=1e-8)
        assert m.amplitude == pytest.approx(a, rel=1e-8)
        assert m.phase == pytest.approx(ph, abs=1e-8)


def test_sorted_by_energy_and_energy_value():
    t = np.arange(0.0, 10.0, 0.02)
    modes = matrix_pencil(t, synth(t, THREE), detrend="none")
    energies = [m.energy for m in modes]
    assert energies == sorted(energies, reverse=True)
    # energy of mode 1 computed directly from its own samples
    a, s, f, ph = THREE[0]
    direct = np.sum(synth(t, [THREE[0]]) ** 2) * 0.02
    assert closest(modes, f).energy == pytest.approx(direct, rel=1e-8)
    assert modes[0].freq_hz == pytest.approx(0.8, rel=1e-9)


def test_fixed_order_and_reconstruction():
    t = np.arange(0.0, 8.0, 0.01)
    y = synth(t, TWO)
    # max_samples above the 800 samples: no resampling, so the fit is exact to round-off
    fit = matrix_pencil_fit(t, y, order=4, detrend="none", max_samples=1000)
    assert fit.order == 4
    assert len(fit.modes) == 2
    assert np.max(np.abs(fit.reconstruct(t) - y)) < 1e-9
    # too low a fixed order cannot represent both modes
    fit2 = matrix_pencil_fit(t, y, order=2, detrend="none", max_samples=1000)
    assert len(fit2.modes) == 1
    assert np.max(np.abs(fit2.reconstruct(t) - y)) > 1e-2


def test_growing_mode_has_negative_damping():
    t = np.arange(0.0, 5.0, 0.01)
    m = closest(matrix_pencil(t, synth(t, [(0.2, +0.15, 1.1, 0.0)])), 1.1)
    assert m.sigma == pytest.approx(0.15, rel=1e-8)
    assert m.damping_ratio == pytest.approx(zeta(0.15, 1.1), rel=1e-8)
    assert m.damping_ratio < 0


def test_constant_offset_as_zero_frequency_mode():
    t = np.arange(0.0, 10.0, 0.02)
    y = 3.5 + synth(t, ONE)
    modes = matrix_pencil(t, y, detrend="none")
    dc = closest(modes, 0.0)
    assert dc.freq_hz == 0.0
    assert abs(dc.sigma) < 1e-10
    assert dc.amplitude == pytest.approx(3.5, rel=1e-10)
    assert dc.phase == 0.0
    osc = closest(modes, 0.8)
    assert osc.damping_ratio == pytest.approx(zeta(-0.3, 0.8), rel=1e-8)
    # negative offset: phase pi
    neg = closest(matrix_pencil(t, synth(t, ONE) - 2.0, detrend="none"), 0.0)
    assert neg.amplitude == pytest.approx(2.0, rel=1e-10)
    assert neg.phase == pytest.approx(math.pi)


def test_offset_with_final_value_detrend():
    t = np.arange(0.0, 10.0, 0.02)
    y = 120.0 + synth(t, TWO)
    fit = matrix_pencil_fit(t, y, detrend="final")
    assert fit.offset == pytest.approx(y[-1])
    for _a, s, f, _ph in TWO:
        assert closest(fit.modes, f).damping_ratio == pytest.approx(zeta(s, f), rel=1e-8)
    # the residual constant y(inf) - y[-1] = 120 - y[-1] is the DC mode
    assert closest(fit.modes, 0.0).amplitude == pytest.approx(abs(120.0 - y[-1]), rel=1e-6)


def test_difference_detrend_removes_large_offset_exactly():
    """A 0.5-amplitude swing on a 500 offset: the constant cancels in the difference."""
    t = np.arange(0.0, 10.0, 0.02)
    y = 500.0 + 0.5 * synth(t, TWO)
    fit = matrix_pencil_fit(t, y, detrend="difference")
    assert fit.offset == pytest.approx(500.0, rel=1e-12)
    assert [m.freq_hz > 0 for m in fit.modes] == [True, True]
    for a, s, f, ph in TWO:
        m = closest(fit.modes, f)
        assert m.damping_ratio == pytest.approx(zeta(s, f), rel=1e-8)
        assert m.amplitude == pytest.approx(0.5 * a, rel=1e-8)
        assert m.phase == pytest.approx(ph, abs=1e-8)
    assert np.max(np.abs(fit.reconstruct(t) - y)) < 1e-8


@pytest.mark.parametrize("seed", [0, 1])
def test_noisy_with_offset_final_detrend(seed):
    # measured max over 20 seeds at 40 dB with a 5x offset: 0.07 % frequency, 0.7 % damping
    t = np.arange(0.0, 10.0, 0.02)
    y = synth(t, THREE)
    noise = np.random.default_rng(seed).normal(size=t.size) * np.sqrt(np.mean(y**2)) / 100
    modes = matrix_pencil(t, 5.0 + y + noise, detrend="final")
    for _a, s, f, _ph in THREE:
        m = closest(modes, f)
        assert m.freq_hz == pytest.approx(f, rel=0.005)
        assert m.damping_ratio == pytest.approx(zeta(s, f), rel=0.02)


@pytest.mark.parametrize(
    ("snr_db", "f_tol", "z_tol"),
    # tolerances: max over 20 seeds measured 0.2 % / 2.5 % (30 dB), 0.07 % / 0.8 % (40 dB)
    [(30.0, 0.01, 0.05), (40.0, 0.005, 0.02)],
)
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_noisy_three_modes(snr_db, f_tol, z_tol, seed):
    t = np.arange(0.0, 10.0, 0.02)
    y = synth(t, THREE)
    rng = np.random.default_rng(seed)
    noise = rng.normal(size=t.size) * np.sqrt(np.mean(y**2)) / 10 ** (snr_db / 20)
    modes = matrix_pencil(t, y + noise, detrend="none")
    for _a, s, f, _ph in THREE:
        m = closest(modes, f)
        assert m.freq_hz == pytest.approx(f, rel=f_tol)
        assert m.damping_ratio == pytest.approx(zeta(s, f), rel=z_tol)
    assert dominant_mode(modes).freq_hz == pytest.approx(0.8, rel=f_tol)


def test_non_uniform_time_is_resampled():
    rng = np.random.default_rng(5)
    # variable-step output: random steps between 5 and 25 ms, plus a duplicated event time
    steps = rng.uniform(0.005, 0.025, size=600)
    t = np.concatenate([[0.0], np.cumsum(steps)])
    t = t[t <= 10.0]
    y = synth(t, TWO)
    t = np.insert(t, 100, t[100])
    y = np.insert(y, 100, y[100] + 5.0)  # pre-event value; the later one is kept
    modes = matrix_pencil(t, y)
    for _a, s, f, _ph in TWO:
        m = closest(modes, f)
        # the cubic-spline resampling error (h ~ 25 ms) limits the accuracy to ~1e-6
        assert m.freq_hz == pytest.approx(f, rel=1e-5)
        assert m.damping_ratio == pytest.approx(zeta(s, f), rel=1e-4)


def test_long_record_is_decimated():
    t = np.arange(0.0, 20.0, 0.001)  # 20000 samples
    y = synth(t, ONE)
    fit = matrix_pencil_fit(t, y, max_samples=800)
    assert fit.dt == pytest.approx(20.0 / 799 * (t[-1] / 20.0), rel=1e-12)
    assert closest(fit.modes, 0.8).damping_ratio == pytest.approx(zeta(-0.3, 0.8), rel=1e-6)


def test_dominant_mode_range():
    t = np.arange(0.0, 10.0, 0.02)
    modes = matrix_pencil(t, synth(t, THREE + [(2.0, -0.4, 5.0, 0.0)]))
    assert modes[0].freq_hz == pytest.approx(5.0, rel=1e-8)  # most energetic overall
    dom = dominant_mode(modes)  # default 0.1-3 Hz excludes it
    assert dom.freq_hz == pytest.approx(0.8, rel=1e-8)
    assert dominant_mode(modes, 1.0, 2.0).freq_hz == pytest.approx(1.7, rel=1e-8)
    with pytest.raises(NoModeInRangeError, match="no mode between 6 and 9 Hz"):
        dominant_mode(modes, 6.0, 9.0)
    assert dominant_mode(modes, 6.0, 9.0, required=False) is None
    with pytest.raises(ModeEstimationError, match="fmin"):
        dominant_mode(modes, 3.0, 1.0)


def test_errors_are_clear():
    t = np.arange(0.0, 1.0, 0.2)
    with pytest.raises(SignalError, match="5 samples given, at least 8"):
        matrix_pencil(t, np.sin(t))
    t = np.arange(0.0, 5.0, 0.01)
    y = np.sin(2 * np.pi * t)
    y[37] = np.nan
    with pytest.raises(SignalError, match="non-finite value.*first at index 37"):
        matrix_pencil(t, y)
    with pytest.raises(SignalError, match="decreases at index"):
        matrix_pencil(t[::-1], np.sin(t))
    with pytest.raises(SignalError, match="t has 500 samples but y has 499"):
        matrix_pencil(t, np.sin(t)[:-1])
    with pytest.raises(ModeEstimationError, match="constant after detrending"):
        matrix_pencil(t, np.full(t.size, 7.0))
    with pytest.raises(ModeEstimationError, match="constant after detrending"):
        matrix_pencil(t, np.full(t.size, 7.0), detrend="difference")
    with pytest.raises(ModeEstimationError, match="order=0 must be an integer"):
        matrix_pencil(t, np.sin(t), order=0)
    with pytest.raises(ModeEstimationError, match="detrend='linear'"):
        matrix_pencil(t, np.sin(t), detrend="linear")
    with pytest.raises(SignalError, match="complex"):
        matrix_pencil(t, np.exp(1j * t))
    # the whole family is catchable as AnalysisError / ValueError
    assert issubclass(SignalError, AnalysisError) and issubclass(AnalysisError, ValueError)
