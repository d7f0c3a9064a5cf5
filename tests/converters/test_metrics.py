"""Step-response metrics against closed forms: first-order ``1 - exp(-t/T)`` (rise time
``T ln 9``, no overshoot, 2% settling ``T ln 50``, IAE of the error ``T``) and the second-order
underdamped step (overshoot ``exp(-pi zeta / sqrt(1 - zeta^2))``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vscdyn.benches.metrics import iae, overshoot, peak_deviation, rise_time, settling_time

T0, TAU = 0.1, 0.02
t = np.linspace(0.0, 0.5, 200001)
first = np.where(t < T0, 0.0, 1.0 - np.exp(-(t - T0) / TAU))


def test_first_order():
    assert rise_time(t, first, T0) == pytest.approx(TAU * math.log(9), rel=1e-4)
    assert overshoot(t, first, T0) == 0.0
    assert settling_time(t, first, T0) == pytest.approx(TAU * math.log(50), rel=1e-3)
    assert iae(t, 1.0 - first, T0) == pytest.approx(TAU, rel=1e-4)
    assert peak_deviation(t, first, np.ones_like(t), T0) == pytest.approx(1.0, abs=1e-9)


def test_second_order_overshoot_and_no_step():
    zeta, wn = 0.3, 200.0
    wd = wn * math.sqrt(1 - zeta**2)
    s = np.clip(t - T0, 0, None)
    y = 1 - np.exp(-zeta * wn * s) * (np.cos(wd * s) + zeta / math.sqrt(1 - zeta**2)
                                      * np.sin(wd * s))
    expect = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    assert overshoot(t, y, T0) == pytest.approx(expect, rel=1e-3)
    flat = np.ones_like(t)
    assert math.isnan(rise_time(t, flat, T0)) and math.isnan(overshoot(t, flat, T0))
