r"""Shunt channel of the energy-function damping control of a UPFC (model ``TEFSH``).

:mod:`vscdyn.models.damping.tef` writes the rate of the system's transient energy with a UPFC
between bus ``i`` and its output node ``j`` as (its eq. 2)::

    dW/dt = -dP_L w_ij + dQ_L nu_j + dQ_i nu_i                                          (2)

``TEF`` uses the first two terms (the series branch). This model uses the third: ``dQ_i`` is
the UPFC's reactive injection at bus ``i`` less its pre-disturbance value, ``nu_i = d(ln V_i)/dt``.

**Derivation.** The shunt converter's voltage loop holds ``V_i`` at its reference plus the
auxiliary input ``v_aux`` (an integral loop of 100 /s, fast beside the swings), so
``nu_i ~ (d v_aux/dt) / V_i`` and the term reads ``dQ_i (d v_aux/dt) / V_i``. Choosing the
*rate* of the voltage reference against the reactive deviation::

    d v_aux/dt = -K_v dQ_i        =>   dQ_i nu_i = -K_v dQ_i^2 / V_i <= 0              (3)

(a proportional law ``v_aux = -K dQ_i`` would only add the exact derivative
``-K/(2 V_i) d(dQ_i^2)/dt``: a change of the energy's definition, not dissipation). The
realisation, with a leak that brings the reference back to ``V_ref`` whatever ``dQ_i`` is left
after the disturbance, and a limit::

    dx_v/dt = -K_v (Q_i - Q_i0) - x_v / T_r        v_aux = clip(x_v, -dv_max, dv_max)

``Q_i = Im(V_i conj(I_i))`` with ``I_i = -(i_sh + i_s)`` the UPFC's current into bus ``i``
(both from the device's own measurements), ``Q_i0`` its value at the initial point (so the
operating point is unchanged: ``x_v = 0`` there).

**Assumptions.** (3) is exact if the voltage loop tracks its reference instantly; its lag,
the leak (it adds ``-dQ_i x_v / (T_r V_i)``, of either sign, small for ``T_r`` well above the
swing period), the limits and the converters' own dynamics make it approximate. Measured in
``paper3m`` (``ef_tef``, 1.3-8 s, ``tests/damping/test_tef_shunt.py``): the shunt term's integral
is -0.027 pu with this channel against +0.017 without it (the voltage control alone adds
energy), where (3) would give -0.12: the loop's lag is the weak assumption. What it buys: the
bus-9 voltage reaches the mode of G2, which the series branch's active-power modulation does
not (:func:`vscdyn.paper.damping.mode_residues`).

Attributes (strings) of an instance: ``bus`` (i) and ``target`` (the UPFC, as ``"upfc.U1"``,
whose ``v_aux`` it drives and whose branch currents it reads).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from ..base import InitContext, Model, Param, VarView, register


@register
class TEFSH(Model):
    """Shunt (bus-voltage) channel of the energy-function damping; see the module docstring."""

    name = "TEFSH"
    kind = "tefsh"
    family = "damping"
    init_order = 91
    states = ("x_v",)
    links = ("vr", "vi", "ishr", "ishi", "isr", "isi", "v_aux")
    link_addresses: ClassVar[dict[str, str]] = {
        "vr": "bus.{bus}.vr", "vi": "bus.{bus}.vi",
        "ishr": "{target}.ishr", "ishi": "{target}.ishi",
        "isr": "{target}.isr", "isi": "{target}.isi", "v_aux": "{target}.v_aux"}
    params = (
        Param("K_v", 2.0, unit="1/s", description="rate of the voltage-reference offset per pu "
              "of reactive-injection deviation (pu voltage / (pu power s))", nonnegative=True),
        Param("T_r", 2.0, unit="s", description="leak time constant of the offset",
              positive=True),
        Param("dv_max", 0.1, description="limit of the voltage-reference offset |v_aux|",
              positive=True),
        Param("q0", np.nan, description="reactive injection at the initial point (set at "
              "initialisation)"),
    )
    output_names = ("q_inj", "dq", "v_out", "dw_pred")

    @staticmethod
    def _q(v: VarView) -> np.ndarray:
        """The UPFC's reactive injection into bus i (pu): Im(V_i conj(-(i_sh + i_s)))."""
        ir = v.ishr + v.isr
        ii = v.ishi + v.isi
        return -(v.vi * ir - v.vr * ii)

    def residual(self, v: VarView, t: float) -> dict[str, np.ndarray]:
        p = self.p
        dq = self._q(v) - p.q0
        return {"x_v": -p.K_v * dq - v.x_v / p.T_r,
                "v_aux": np.clip(v.x_v, -p.dv_max, p.dv_max)}

    def init(self, v: VarView, ctx: InitContext) -> None:
        self.p.q0[:] = self._q(v)
        v.x_v = np.zeros(self.n)

    def outputs(self, v: VarView) -> dict[str, np.ndarray]:
        p = self.p
        dq = self._q(v) - p.q0
        vm = np.maximum(np.hypot(v.vr, v.vi), 1e-6)
        x_dot = -p.K_v * dq - v.x_v / p.T_r
        inside = np.abs(v.x_v) < p.dv_max
        # eq. (3): the rate this channel gives the energy if V_i tracked V_ref + v_aux
        return {"q_inj": self._q(v), "dq": dq, "v_out": np.clip(v.x_v, -p.dv_max, p.dv_max),
                "dw_pred": np.where(inside, dq * x_dot / vm, 0.0)}
