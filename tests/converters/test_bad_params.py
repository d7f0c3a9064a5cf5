"""Bad data gives a clear error naming the device; an unreachable reference gives reported
saturation, never NaN."""

from __future__ import annotations

import numpy as np
import pytest

from vscdyn.benches import statcom_smib, vsc_rectifier
from vscdyn.errors import CaseError, InitializationError
from vscdyn.sim import SetpointStep, simulate


@pytest.mark.parametrize("param, value, words", [
    ("X", 0.0, "X must be positive"), ("X", -0.1, "X must be positive"),
    ("H_dc", 0.0, "H_dc must be positive"), ("R_dc", -1.0, "R_dc must be positive"),
    ("u_max", 0.0, "u_max"), ("u_max", -1.0, "u_max"), ("T_m", -0.001, "T_m"),
    ("vdc_ref", 0.0, "vdc_ref"), ("a_i", 0.0, "a_i"), ("kaw", -1.0, "kaw"),
])
def test_nonphysical_parameters_are_rejected(param, value, words):
    with pytest.raises(CaseError, match=words) as exc:
        vsc_rectifier(**{param: value}).build()
    assert "R1" in str(exc.value)


@pytest.mark.parametrize("opts, words", [
    (dict(controller="lqr"), "controller"),
    (dict(dc_voltage="nominal"), "dc_voltage"),
    (dict(r_basis="nominal"), "r_basis"),
    (dict(measurement="ideal"), "measurement"),
    (dict(d_loop="vac"), "cannot use the 'vac' loop on its d axis"),
    (dict(q_loop="speed"), "unknown outer loop"),
    (dict(bus="9"), "unknown bus"),
    (dict(colour=1.0), "unknown parameter"),
])
def test_bad_options_are_rejected(opts, words):
    with pytest.raises(CaseError, match=words):
        vsc_rectifier(**opts).build()


def test_unknown_device_model():
    b = vsc_rectifier()
    b.case.devices[0]["model"] = "HVDC"
    with pytest.raises(CaseError, match="device model 'HVDC' is not supported"):
        b.build()


def test_unreachable_operating_point_is_an_initialisation_error():
    # V_dc* = 0.9 cannot produce the 1 pu bus voltage with |u| <= 1
    with pytest.raises(InitializationError, match=r"needs \|u\| = .* > u_max"):
        vsc_rectifier(vdc_ref=0.9).build()
    # a DC load the coupling transformer cannot supply: E^2 < 4 R P
    with pytest.raises(InitializationError, match="no steady state"):
        vsc_rectifier(i_ext=-100.0).build()
    with pytest.raises(InitializationError, match="i_max"):
        vsc_rectifier(i_ext=-2.0, i_max=1.0).build()


@pytest.mark.parametrize("opts", [dict(controller="pi"), dict(r1=0.0, r2=0.0)], ids=["pi", "ef"])
def test_unreachable_reference_saturates_without_nan(opts):
    """V_dc* stepped to 0.9 pu (the converter would need |u| > 1) for 0.1 s, then back: the limit
    is reported (``sat``), |u| never exceeds u_max, nothing is NaN, the run recovers (the
    anti-windup keeps the integrators from winding up)."""
    b = vsc_rectifier(**opts)
    ev = [SetpointStep("vsc.R1.vdc_ref", 0.05, value=0.9),
          SetpointStep("vsc.R1.vdc_ref", 0.15, value=1.25)]
    res = simulate(b.build(), 0.5, ev, dt=1e-3)
    assert res.status == "completed"
    assert all(np.all(np.isfinite(res[n])) for n in res.names)
    sat = res["vsc.R1.sat"]
    assert sat.max() == 1.0 and sat[-1] == 0.0
    assert res["vsc.R1.u_mag"].max() <= 1.0 + 1e-12
    assert res["vsc.R1.u_ratio"].max() > 1.0
    assert res["vsc.R1.vdc"][-1] == pytest.approx(1.25, abs=0.06)


def test_current_reference_beyond_i_max_is_limited():
    b = vsc_rectifier(controller="pi")
    res = simulate(b.build(), 0.2, [SetpointStep("vsc.R1.iq_ref", 0.05, value=5.0)], dt=1e-3)
    assert res["vsc.R1.iq_ref"].max() == pytest.approx(1.5)  # i_max
    assert res["vsc.R1.i_q"][-1] == pytest.approx(1.5, abs=1e-3)
    assert all(np.all(np.isfinite(res[n])) for n in res.names)


def test_deep_sag_stays_finite():
    b = statcom_smib()
    ev = [SetpointStep("gen.INF.v0", 0.05, value=0.3), SetpointStep("gen.INF.v0", 0.15, value=1.0)]
    res = simulate(b.build(), 0.3, ev, dt=1e-3)
    assert res.status == "completed"
    assert all(np.all(np.isfinite(res[n])) for n in res.names)
    assert res["statcom.S1.iq_ref"].max() == pytest.approx(1.5)  # the V loop hits i_max
