"""CCT bisection and the SMIB equal-area criterion against a direct swing-equation ODE."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vscdyn.analysis.cct import critical_clearing_time, smib_equal_area_cct
from vscdyn.analysis.errors import CCTBracketError, CCTError

H, FN = 5.0, 60.0


def smib_is_stable(tc: float, pm: float, pre: float, pf: float, post: float) -> bool:
    """Independent check: integrate fault-on for ``tc`` s, then see if delta passes delta_max.

    No damping, so a trajectory that does not cross the post-fault unstable equilibrium
    within 8 s (many periods; the near-critical saddle dwell is ~ ln(1e6)/6.9 s) never does.
    """
    ws = 2 * math.pi * FN
    d0 = math.asin(pm / pre)
    dmax = math.pi - math.asin(pm / post)

    def f(pmax):
        return lambda _t, x: [x[1], ws / (2 * H) * (pm - pmax * math.sin(x[0]))]

    x = np.array([d0, 0.0])
    if tc > 0:
        on = solve_ivp(f(pf), (0, tc), x, method="DOP853", rtol=1e-11, atol=1e-12)
        x = on.y[:, -1]
    if x[0] >= dmax:
        return False

    def cross(_t, y):
        return y[0] - dmax

    cross.terminal = True
    cross.direction = 1.0
    after = solve_ivp(f(post), (0, 8.0), x, method="DOP853", rtol=1e-11, atol=1e-12, events=cross)
    return after.t_events[0].size == 0


def test_bisection_synthetic_threshold():
    threshold = 0.2371234
    calls: list[float] = []

    def stable(tc: float) -> bool:
        calls.append(tc)
        return tc < threshold

    res = critical_clearing_time(stable, 0.05, 0.5, tol=1e-4)
    lo, hi = res.bracket
    assert lo < threshold <= hi
    assert hi - lo <= 1e-4
    assert res.cct_s == lo
    assert abs(res.midpoint - threshold) <= 0.5e-4
    assert res.n_evals == len(calls) == 2 + math.ceil(math.log2(0.45 / 1e-4))
    assert [h[0] for h in res.history] == calls
    assert all(ok == (tc < threshold) for tc, ok in res.history)


def test_bisection_bracket_errors():
    with pytest.raises(CCTBracketError, match="t_lo=0.3 s is already unstable"):
        critical_clearing_time(lambda tc: tc < 0.2, 0.3, 0.5)
    with pytest.raises(CCTBracketError, match="t_hi=0.5 s is still stable.*raise t_hi"):
        critical_clearing_time(lambda tc: tc < 0.7, 0.1, 0.5)
    with pytest.raises(CCTError, match="returned None"):
        critical_clearing_time(lambda tc: None, 0.1, 0.5)  # type: ignore[arg-type,return-value]
    with pytest.raises(CCTError, match="need 0 <= t_lo < t_hi"):
        critical_clearing_time(lambda tc: True, 0.5, 0.1)
    with pytest.raises(CCTError, match="tol=0"):
        critical_clearing_time(lambda tc: True, 0.1, 0.5, tol=0)
    with pytest.raises(CCTError, match="more than max_evals=5"):
        critical_clearing_time(lambda tc: tc < 0.2, 0.1, 0.5, tol=1e-6, max_evals=5)
    # numpy booleans are accepted
    res = critical_clearing_time(lambda tc: np.bool_(tc < 0.2), 0.1, 0.5, tol=1e-2)
    assert res.bracket[0] < 0.2 <= res.bracket[1]


@pytest.mark.parametrize(
    ("pm", "pre", "pf", "post", "method"),
    [(0.8, 1.8, 0.0, 1.5, "closed form"), (0.8, 1.8, 0.5, 1.5, "ode"), (0.9, 2.0, 0.3, 1.4, "ode")],
)
def test_equal_area_matches_bisection_on_swing_ode(pm, pre, pf, post, method):
    ea = smib_equal_area_cct(pm, pre, pf, post, H, FN)
    assert ea.method == method
    assert ea.delta0_rad < ea.delta_cr_rad < ea.delta_max_rad
    res = critical_clearing_time(
        lambda tc: smib_is_stable(tc, pm, pre, pf, post), 0.01, 1.0, tol=1e-4
    )
    # the brief asks for 1 ms; measured |midpoint - EAC| is below 5e-5 s
    assert abs(res.midpoint - ea.cct_s) < 1e-3
    assert res.bracket[0] - 1e-6 <= ea.cct_s <= res.bracket[1] + 1e-6


def test_equal_area_closed_form_value():
    """pm=0.8, P_pre=1.8, P_f=0, P_post=1.5: check the angles and t_c from the formulas."""
    ea = smib_equal_area_cct(0.8, 1.8, 0.0, 1.5, H, FN)
    d0, dmax = math.asin(0.8 / 1.8), math.pi - math.asin(0.8 / 1.5)
    dc = math.acos((0.8 * (dmax - d0) + 1.5 * math.cos(dmax)) / 1.5)
    assert ea.delta0_rad == pytest.approx(d0, rel=1e-15)
    assert ea.delta_max_rad == pytest.approx(dmax, rel=1e-15)
    assert ea.delta_cr_rad == pytest.approx(dc, rel=1e-15)
    assert ea.cct_s == pytest.approx(math.sqrt(4 * H * (dc - d0) / (2 * math.pi * FN * 0.8)))


def test_equal_area_stable_for_any_clearing():
    # a strong fault-on transfer (P_f = 1.2): the fault-on swing turns back before delta_c
    ea = smib_equal_area_cct(0.8, 1.8, 1.2, 1.5, H, FN)
    assert ea.cct_s == math.inf and ea.method == "never reaches delta_cr"
    assert all(smib_is_stable(tc, 0.8, 1.8, 1.2, 1.5) for tc in (0.1, 0.4, 0.8, 1.5, 3.0))
    with pytest.raises(CCTBracketError, match="still stable"):
        critical_clearing_time(lambda tc: smib_is_stable(tc, 0.8, 1.8, 1.2, 1.5), 0.1, 3.0)


def test_equal_area_input_errors():
    with pytest.raises(CCTError, match="pm=1.6 >= pmax_post=1.5"):
        smib_equal_area_cct(1.6, 1.8, 0.0, 1.5, H, FN)
    with pytest.raises(CCTError, match="pm=2.0 >= pmax_pre=1.8"):
        smib_equal_area_cct(2.0, 1.8, 0.0, 2.5, H, FN)
    with pytest.raises(CCTError, match="pmax_fault=1.6 >= pmax_post=1.5"):
        smib_equal_area_cct(0.8, 1.8, 1.6, 1.5, H, FN)
    with pytest.raises(CCTError, match="H=0"):
        smib_equal_area_cct(0.8, 1.8, 0.0, 1.5, 0, FN)
    with pytest.raises(CCTError, match="pmax_fault=-0.1"):
        smib_equal_area_cct(0.8, 1.8, -0.1, 1.5, H, FN)
    # weak post-fault network: even instantaneous clearing cannot be saved
    with pytest.raises(CCTError, match="unstable even for instantaneous clearing"):
        smib_equal_area_cct(0.95, 3.0, 0.0, 1.0, H, FN)
