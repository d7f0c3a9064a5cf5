"""The time grid lands exactly on events and on tf, whatever the step's roundoff."""

from __future__ import annotations

import numpy as np
import pytest

import vscdyn
from vscdyn.analysis.metrics import fault_dip, p0


@pytest.mark.parametrize("dt", [0.0025, 0.003, 0.01 / 3])
def test_events_and_tf_are_hit_exactly(dt):
    """t += 0.0025 reaches 0.99999999999999 after 400 steps: the fault must still act at
    1.0 s, with one sample before it (the pre-fault state) and one after, both at 1.0 s, so
    that the metrics' pre-fault value is not read after the fault (a 0.0025 s run once gave
    p0 = the faulted power and a first negative swing of 0)."""
    case = vscdyn.load_case("smib")
    res = vscdyn.simulate(case, tf=1.3, dt=dt,
                          events=[vscdyn.Fault(bus="1", t_on=1.0, t_off=1.1)])
    t = res.t
    for te in (1.0, 1.1):
        assert np.count_nonzero(t == te) == 2, te
        assert not np.any((t > te - 1e-6) & (t < te)), te  # no sliver step just before
    assert t[-1] == 1.3
    gen = next(n[: -len(".p")] for n in res.names if n.startswith("gen.") and n.endswith(".p")
               and not n.startswith("gen.INF"))
    p = res[f"{gen}.p"]
    assert p0(t, p, 1.0) == pytest.approx(p[0], rel=1e-9)
    assert fault_dip(t, p, 1.0, 1.1) > 0.1 * p[0]  # the fault acted
