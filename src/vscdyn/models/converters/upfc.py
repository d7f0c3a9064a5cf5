r"""Unified power flow controller (paper section 5, eq. 16; docs/design/models.md sections 5 and 6).

Two converters share one DC link. The shunt converter hangs on bus ``i`` (``bus``) through its
coupling transformer ``R_sh + jX_sh``; the series converter sits between bus ``i`` and the
UPFC's output node ``j`` (``node``) through ``R_s + jX_s``; the line runs on from ``j``.
Rectifier convention: a branch current flows from the AC side into its converter.

**Branches and DC link** (network frame, currents stored there, ``w = 1``)::

    (X_sh/w_b) di_sh/dt = V_i - (R_sh + j X_sh) i_sh - V_dc u_sh e^{j theta}
    (X_s/w_b)  di_s/dt  = V_i - V_j - (R_s + j X_s) i_s - V_dc u_s e^{j theta}
    2 H_dc dV_dc/dt     = Re(u_sh conj(i_sh')) + Re(u_s conj(i_s')) - V_dc/R_dc

``x' = x e^{-j theta}`` is the local d-q view; ``theta`` is the angle of the *measured* bus-``i``
voltage. The network sees the injections ``-(i_sh + i_s)`` at bus ``i`` and ``+i_s`` at ``j``.

**Measurement** (docs/design/models.md section 1): the controller sees ``V_i`` and ``V_j`` through
``T_m dVm/dt = V - Vm`` (complex, network frame); ``theta = angle(Vm_i)``, ``E_i = |Vm_i|``,
``e_j = Vm_j e^{-j theta}``. ``T_m = 0`` makes the measurement ideal (the filter states become
algebraic), which destabilises the converter for ``r = 0`` (a test shows it).

**Outer loops** (Fig. 3, docs/design/models.md section 6, erratum E3), PI blocks (the law of
:func:`~vscdyn.control.blocks.pi_aw`, with limits on complex magnitudes)::

    P_L + j Q_L = e_j conj(i_s')                        (power into the line at node j)
    P_ref, Q_ref, V_ref here include the auxiliary inputs p_aux, q_aux, v_aux (algebraic
    variables, 0 unless a damping controller adds to their equations ``0 = -p_aux + ...``)
    i_ds*  =  Kp_p (P_ref - P_L) + xi_p
    i_qs*  = -(Kp_q (Q_ref - Q_L) + xi_q)               (Q_L falls as i_qs rises)
    i_dsh* =  Kp_dc (V_dc* - V_dc) + xi_dc - ff P_s/E_i (P_s: series converter's DC power)
    i_qsh* =  Kp_v (V_ref - E_i) + xi_v

Current references are limited in magnitude, ``|i_sh*| <= ish_max`` (shunt-current limit,
1.0 pu) and ``|i_s*| <= is_max``.

**Inner control** (the controller slot): the energy-function law, eq. (16), per branch::

    u_dsh = (1/x5*) [ E_i - R_sh i_dsh* + X_sh i_qsh* + r1 (i_dsh - i_dsh*) ]
    u_qsh = (1/x5*) [     - R_sh i_qsh* - X_sh i_dsh* + r2 (i_qsh - i_qsh*) ]
    u_ds  = (1/x5*) [ E_i - e_dj - R_s i_ds* + X_s i_qs* + r3 (i_ds - i_ds*) ]
    u_qs  = (1/x5*) [     - e_qj - R_s i_qs* - X_s i_ds* + r4 (i_qs - i_qs*) ]

(:class:`~vscdyn.control.inner.EnergyFunctionController` with ``e = E_i`` for the shunt branch
and ``e = E_i - e_j`` for the series branch; ``x5* = V_dc*`` or the measured ``V_dc``, erratum
E5; ``r1..r4`` from the paper's ratios by :func:`added_resistance_of`, erratum E4), or the
conventional PI current control (:class:`~vscdyn.control.inner.PICurrentController`,
docs/design/models.md section 7) with internal-model gains of bandwidth ``a_pi``.

**Limits**: ``|u_sh| <= u_max``, ``|u_s| <= min(u_max, vs_max/V_dc)`` (so ``|V_dc u_s| <= 0.2``),
with a smooth knee from ``knee*limit`` (default 0.9) so that the Newton iteration tolerates a
limit switching on within a time step (:func:`_limit`; ``knee = 1``: hard limit).
**Anti-windup** by back-calculation, continuous in the state (no switching): each outer
integrator is driven, besides ``Ki*err``, by ``k_aw`` times the current shortfall
``(i* - i*_unlimited) + V_dc (u_cmd - u)/(R + jX)`` of its branch (the second term is the
current the voltage limit keeps from flowing); the inner PI integrators get
``a_pi V_dc (u_cmd - u)``.

**Ratings and protection.** Limiting the references does not limit the currents: a fault
or a collapsing DC link can drive them far past the ratings. So (a) the shunt converter's
voltage is saturated so that its *actual* current stays below ``ish_max``
(:func:`~vscdyn.control.blocks.current_limit`, applied after the inner law and before the
modulation limit; the current keeps its direction, no d/q priority); (b) a series converter
cannot limit the line's current, so, as in real UPFCs, a protection bypasses it (``u_s = 0``:
the line current flows through the series transformer's leakage impedance) when ``V_dc``
leaves a band or ``|i_s|`` exceeds its rating, and restarts it when the link is back in a
narrower band and the current is below a margin of the rating for ``t_restart``; (c) the
shunt converter is blocked (its current decays with ``T_blk``, no DC power) when ``V_dc``
leaves a wider band or its current exceeds ``ish_trip`` (the limiter lacked the voltage), and
restarts when ``|V_i|`` is back for ``t_restart``. While a converter is out, its outer
integrators hold. The protection is discrete logic checked after each time step (contract rule
11: :meth:`discrete`); each action is an event in the results' log (``stats["events"]``); the
outputs ``bypass``, ``block_sh`` (0/1), ``cl_sh`` (limiter engagement 0..1), ``i_sh`` and
``i_s`` (current magnitudes, pu) show how long each acted. ``protection = 0`` turns (b) and (c)
off.

**Energy function** (section 5, eqs. 7-11): ``w = 0.5 x^T D x`` with
``D = diag(X_sh/w_b, X_sh/w_b, X_s/w_b, X_s/w_b, 2 H_dc)``::

    dw/dt = Re(V_i conj(i_sh)) + Re((V_i - V_j) conj(i_s))
            - R_sh |i_sh|^2 - R_s |i_s|^2 - V_dc^2/R_dc

(the frame-free form of docs/design/models.md's ``e_i (i_dsh + i_ds) - (e_dj i_ds + e_qj i_qs) -
...``).
``w_err = 0.5 (x - x*)^T D (x - x*)`` with ``x* = [i_sh*, i_s*, V_dc*]``.

**Outputs** (``upfc.<name>.<q>``): ``i_dsh, i_qsh, i_ds, i_qs`` (pu, in the controller's local
frame), ``vdc`` (pu), ``v_inj = |V_dc u_s|`` (pu), ``p_line, q_line`` (MW, Mvar into the line at
node j), ``p_sh, q_sh`` (MW, Mvar drawn by the shunt branch from bus i), ``p_dc_sh, p_dc_s`` (pu,
power each converter delivers to the DC link), ``w, dw, w_err`` (pu s, pu), and the saturation
flags ``sat_vs`` (series voltage), ``sat_ush`` (shunt modulation), ``sat_ish`` (shunt current
reference), 1.0 where the command exceeds the limit.

Initialisation from the UPFC power flow (:mod:`vscdyn.models.converters.upfc_pf`), which sets
``p_ref``, ``q_ref``, ``v_ref`` and ``q_sh0``: ``i_s = conj((P_ref + jQ_ref)/V_j)``, the series
voltage ``V_i - V_j - (R_s + jX_s) i_s``; the shunt current has reactive power ``q_sh0`` and the
active power that closes the DC link's balance exactly (a quadratic); references equal the currents,
integrators hold the references: every residual is zero.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any, ClassVar

import numpy as np

from ...control.blocks import current_limit, limit_magnitude
from ...control.inner import (
    EnergyFunctionController,
    PICurrentController,
    added_resistance_of,
    imc_gains,
)
from ...errors import InitializationError
from ..base import NP_OPS, PY_OPS, InitContext, Model, Param, VarView, register
from .base import group_records, normalise_options
from .upfc_pf import upfc_power_flow
from .upfc_protection import idle, protect

PI_STATES = ("xi_dsh", "xi_qsh", "xi_ds", "xi_qs")


@register
class UPFC(Model):
    """The UPFC; see the module docstring. Options (per model object, all instances):
    ``controller`` ("ef" energy function, or "pi"), ``dc_voltage`` ("reference" = the paper's
    ``x5*``, or "measured", erratum E5), ``r_basis`` ("branch" or "base", erratum E4)."""

    name = "UPFC"
    kind = "upfc"
    family = "converter"
    #: the options (checked by the converters' shared :func:`.base.normalise_options`)
    default_options: ClassVar[dict[str, str]] = {"controller": "ef", "dc_voltage": "reference",
                                                 "r_basis": "branch"}
    init_order = 80
    scalar_constants: ClassVar[tuple[str, ...]] = ("r_branch",)
    states = (
        "ishr", "ishi",  # shunt branch current, network frame
        "isr", "isi",  # series branch current, network frame
        "vdc",  # DC-link voltage
        "vmir", "vmii", "vmjr", "vmji",  # measured (filtered) V_i and V_j, network frame
        "xi_p", "xi_q", "xi_dc", "xi_v",  # outer PI integrators (line P, line Q, V_dc, |V_i|)
        *PI_STATES,  # inner PI integrators (controller "pi"; otherwise algebraic, = 0)
    )
    #: auxiliary inputs added to P_ref, Q_ref and V_ref: ``0 = -p_aux + sum of contributions``
    #: (damping controllers, vscdyn.models.damping, add their outputs to these equations); and
    #: ``q_inj``, the reactive power the UPFC injects into bus i (what the shunt damping channel
    #: measures)
    algebs = ("p_aux", "q_aux", "v_aux", "q_inj")
    links = ("vr", "vi", "vrj", "vij")
    link_addresses: ClassVar[dict[str, str]] = {
        "vr": "bus.{bus}.vr", "vi": "bus.{bus}.vi",
        "vrj": "bus.{node}.vr", "vij": "bus.{node}.vi"}
    params = (
        Param("R_sh", 0.005, description="shunt transformer resistance", nonnegative=True),
        Param("X_sh", 0.15, description="shunt transformer reactance", positive=True),
        Param("R_s", 0.0033, description="series transformer resistance", nonnegative=True),
        Param("X_s", 0.10, description="series transformer reactance", positive=True),
        Param("H_dc", 0.005, unit="s", description="DC-link stored energy / S_b", positive=True),
        Param("R_dc", 100.0, description="DC loss resistance", positive=True),
        Param("vdc_ref", 1.0, description="DC voltage reference V_dc* (the paper's x5*)",
              positive=True),
        Param("T_m", 0.002, unit="s", description="measurement filter time constant",
              nonnegative=True),
        Param("u_max", 1.0, unit="-", description="modulation limit |u|", positive=True),
        Param("vs_max", 0.2, description="series injection limit |V_dc u_s|", positive=True),
        Param("ish_max", 1.0, description="shunt current limit |i_sh*|", positive=True),
        Param("is_max", 2.0, description="series current reference limit |i_s*| (not in the "
              "paper: it bounds the line-power loops; L4 carries 1.25 pu in paper3m)",
              positive=True),
        Param("kp_p", 0.5, description="line-P PI proportional gain (pu current / pu power)"),
        Param("ki_p", 20.0, unit="1/s", description="line-P PI integral gain"),
        Param("kp_q", 0.5, description="line-Q PI proportional gain"),
        Param("ki_q", 20.0, unit="1/s", description="line-Q PI integral gain"),
        Param("kp_dc", 1.0, description="DC-voltage PI proportional gain"),
        Param("ki_dc", 20.0, unit="1/s", description="DC-voltage PI integral gain"),
        Param("kp_v", 0.0, description="bus-voltage PI proportional gain"),
        Param("ki_v", 100.0, unit="1/s", description="bus-voltage PI integral gain"),
        Param("knee", 0.9, unit="-", description="limiters bend smoothly from knee*limit to "
              "the limit (1: hard limit)", positive=True),
        Param("k_aw", 50.0, unit="1/s", description="anti-windup back-calculation gain",
              nonnegative=True),
        Param("ff", 0.0, unit="-", description="1: feed the series converter's power forward "
              "into i_dsh*", nonnegative=True),
        Param("r1", 0.0, unit="-", description="added resistance ratio, shunt d (E4)",
              nonnegative=True),
        Param("r2", 0.0, unit="-", description="added resistance ratio, shunt q (E4)",
              nonnegative=True),
        Param("r3", 0.0, unit="-", description="added resistance ratio, series d (E4)",
              nonnegative=True),
        Param("r4", 0.0, unit="-", description="added resistance ratio, series q (E4)",
              nonnegative=True),
        Param("a_pi", 200.0, unit="1/s", description="PI current-loop bandwidth (controller pi)",
              positive=True),
        Param("p_ref", np.nan, description="line active power reference at node j (set by the "
              "UPFC power flow)"),
        Param("q_ref", np.nan, description="line reactive power reference at node j (set by "
              "the UPFC power flow)"),
        Param("v_ref", np.nan, description="bus-i voltage reference (set by the UPFC power "
              "flow; |V_i| if absent)"),
        Param("q_sh0", np.nan, description="reactive power drawn by the shunt branch at the "
              "initial point (set by the UPFC power flow)"),
        # ratings and protection (see "Ratings and protection" in the module docstring)
        Param("k_cl", 2000.0, unit="1/s", description="shunt current limiter: rate at which "
              "the current is pushed back below ish_max", nonnegative=True),
        Param("cl_band", 0.95, unit="-", description="the current limiter fades in from "
              "cl_band*ish_max to ish_max", positive=True),
        Param("protection", 1.0, unit="-", description="1: DC-link and over-current "
              "protection active; 0: off", nonnegative=True),
        Param("is_trip", 2.0, description="series converter over-current: bypass above this "
              "|i_s| (its rating)", positive=True),
        Param("ish_trip", 1.1, description="shunt converter over-current: block above this "
              "|i_sh| (the limiter keeps it below ish_max while the voltage allows)",
              positive=True),
        Param("vdc_byp_lo", 0.8, description="series bypass below this V_dc", positive=True),
        Param("vdc_byp_hi", 1.2, description="series bypass above this V_dc", positive=True),
        Param("vdc_ok_lo", 0.9, description="series restart needs V_dc above this",
              positive=True),
        Param("vdc_ok_hi", 1.1, description="series restart needs V_dc below this",
              positive=True),
        Param("restart_margin", 0.9, unit="-", description="series restart needs |i_s| "
              "below restart_margin*is_trip", positive=True),
        Param("vdc_blk_lo", 0.5, description="shunt block below this V_dc", positive=True),
        Param("vdc_blk_hi", 1.4, description="shunt block above this V_dc", positive=True),
        Param("e_ok_lo", 0.8, description="shunt restart needs |V_i| above this",
              positive=True),
        Param("t_restart", 0.1, unit="s", description="restart conditions must hold this "
              "long", nonnegative=True),
        Param("T_blk", 0.002, unit="s", description="current decay time constant of a blocked "
              "shunt converter", positive=True),
        Param("bypass", 0.0, unit="-", description="1 while the series converter is "
              "bypassed (set by the protection)"),
        Param("block_sh", 0.0, unit="-", description="1 while the shunt converter is "
              "blocked (set by the protection)"),
        Param("t_ok_s", np.nan, unit="s", description="protection timer: since when the "
              "series restart conditions hold"),
        Param("t_ok_sh", np.nan, unit="s", description="protection timer: since when the "
              "shunt restart conditions hold"),
    )
    output_names = ("i_dsh", "i_qsh", "i_ds", "i_qs", "vdc", "v_inj", "p_line", "q_line",
                    "p_sh", "q_sh", "p_dc_sh", "p_dc_s", "w", "dw", "w_err", "sat_vs",
                    "sat_ush", "sat_ish", "i_sh", "i_s", "cl_sh", "bypass", "block_sh")

    def __init__(self, names: list[str], values: list[dict[str, Any]],
                 attrs: list[dict[str, str]] | None = None, source: str | None = None, *,
                 controller: str = "ef", dc_voltage: str = "reference",
                 r_basis: str = "branch"):
        opts = normalise_options(
            self.default_options, {"controller": controller, "dc_voltage": dc_voltage,
                                   "r_basis": r_basis}, f"UPFC {', '.join(names)}", self.name)
        controller, dc_voltage, r_basis = (opts["controller"], opts["dc_voltage"],
                                           opts["r_basis"])
        self.controller = controller
        self.dc_voltage = dc_voltage
        super().__init__(names, values, attrs, source)
        #: erratum E4's reading as a constant per instance (1: branch, 0: base), so that both
        #: readings share one compiled kernel
        self.r_branch = np.full(self.n, 1.0 if r_basis == "branch" else 0.0)
        self._ff = bool(np.any(self.p.ff != 0))
        self._ctrl_cache: dict[tuple[float, ...], tuple[Any, Any]] = {}

    @property
    def r_basis(self) -> str:
        """Erratum E4's reading of the added resistance: "branch" or "base"."""
        return "branch" if self.r_branch.size and self.r_branch[0] == 1.0 else "base"

    # ------------------------------------------------------------------ masses
    def mass(self) -> dict[str, np.ndarray]:
        p = self.p
        m = {"ishr": p.X_sh / self.w_b, "ishi": p.X_sh / self.w_b,
             "isr": p.X_s / self.w_b, "isi": p.X_s / self.w_b, "vdc": 2.0 * p.H_dc,
             "vmir": p.T_m, "vmii": p.T_m, "vmjr": p.T_m, "vmji": p.T_m}
        if self.controller != "pi":  # the PI integrators are unused: algebraic, held at 0
            m.update({k: np.zeros(self.n) for k in PI_STATES})
        return m

    # --------------------------------------------------------------- controllers
    def _controllers(self, p: Any, ops: Any):
        """The controller-slot objects for parameters ``p`` (arrays, or one instance's floats;
        the latter are cached by their parameter values)."""
        if ops is _PY:
            key = (p.r1, p.r2, p.r3, p.r4, p.R_sh, p.R_s, p.X_sh, p.X_s, p.a_pi, p.r_branch)
            ctrl = self._ctrl_cache.get(key)
            if ctrl is None:
                ctrl = self._ctrl_cache[key] = self._make_controllers(p, ops)
            return ctrl
        return self._make_controllers(p, ops)

    def _make_controllers(self, p: Any, ops: Any):
        if self.controller == "ef":
            r = [ops.num(added_resistance_of(ratio, R, p.r_branch))
                 for ratio, R in ((p.r1, p.R_sh), (p.r2, p.R_sh), (p.r3, p.R_s), (p.r4, p.R_s))]
            return (EnergyFunctionController(r[0], r[1], self.dc_voltage),
                    EnergyFunctionController(r[2], r[3], self.dc_voltage))
        kp_sh, ki_sh = imc_gains(p.R_sh, p.X_sh, self.w_b, p.a_pi)
        kp_s, ki_s = imc_gains(p.R_s, p.X_s, self.w_b, p.a_pi)
        return (PICurrentController(ops.num(kp_sh), ops.num(ki_sh)),
                PICurrentController(ops.num(kp_s), ops.num(ki_s)))

    def _signals(self, v: Any, p: Any, ops: Any = None, full: bool = True) -> Any:
        """Every quantity of the equations (module docstring), for the residual and outputs.

        ``v`` and ``p`` give the variables and parameters by name, either as numpy arrays
        (``ops = _NP``) or as one instance's Python numbers (``ops = _PY``): the same code
        serves both, and the scalar form is what the residual uses (numpy's per-call overhead
        dominates for a handful of instances). The outer PI blocks are written out rather
        than through :func:`~vscdyn.control.blocks.pi_aw` because their limits act on complex
        magnitudes (``|i*| <= limit``), not per axis; the law is the same (``y = Kp err + xi``,
        ``xi' = Ki err + k_aw (y - y_un)``). Returns a namespace with the right-hand sides in
        ``f`` and the signals the outputs use, or with ``full = False`` only the dict ``f``
        (the residual; intermediate values stay local variables).
        """
        ops = ops or _NP
        Vi = v.vr + 1j * v.vi
        Vj = v.vrj + 1j * v.vij
        Vmi = v.vmir + 1j * v.vmii
        E = abs(Vmi)
        Es = ops.maximum(E, 1e-6)
        rot = Vmi.conjugate() / Es  # e^{-j theta}
        ish_n = v.ishr + 1j * v.ishi
        is_n = v.isr + 1j * v.isi
        ish = ish_n * rot
        is_ = is_n * rot
        is_c = is_.conjugate()
        ej = (v.vmjr + 1j * v.vmji) * rot
        vdc = v.vdc
        z_sh = p.R_sh + 1j * p.X_sh
        z_s = p.R_s + 1j * p.X_s
        # --- outer loops (Fig. 3)
        s_line = ej * is_c
        err_p = p.p_ref + v.p_aux - s_line.real
        err_q = p.q_ref + v.q_aux - s_line.imag
        is_ref_un = (p.kp_p * err_p + v.xi_p) - 1j * (p.kp_q * err_q + v.xi_q)
        is_ref, sat_is = _limit(is_ref_un, p.is_max, 1.0, ops)
        err_dc = p.vdc_ref - vdc
        err_v = p.v_ref + v.v_aux - E
        ish_ref_un = (p.kp_dc * err_dc + v.xi_dc) + 1j * (p.kp_v * err_v + v.xi_v)
        if self._ff:
            # the series converter's DC power, estimated as Re((E - e_j) conj(i_s)) - R_s|i_s|^2
            ps_ff = ((E - ej) * is_c).real - p.R_s * (is_.real ** 2 + is_.imag ** 2)
            ish_ref_un = ish_ref_un - p.ff * ps_ff / Es
        ish_ref, sat_ish = _limit(ish_ref_un, p.ish_max, 1.0, ops)
        # --- inner control (the controller slot)
        c_sh, c_s = self._controllers(p, ops)
        u_sh_cmd, d_sh = c_sh.modulation(E + 0j, ish, ish_ref, vdc, p.vdc_ref, p.R_sh,
                                         p.X_sh, 1.0, {"xi_d": v.xi_dsh, "xi_q": v.xi_qsh})
        u_s_cmd, d_s = c_s.modulation(E - ej, is_, is_ref, vdc, p.vdc_ref, p.R_s, p.X_s, 1.0,
                                      {"xi_d": v.xi_ds, "xi_q": v.xi_qs})
        u_sh_cl, cl_sh = current_limit(u_sh_cmd, E + 0j, ish, vdc, z_sh, p.X_sh / self.w_b,
                                       p.ish_max, p.k_cl, p.cl_band, ops)
        u_sh, sat_ush = _limit(u_sh_cl, p.u_max, p.knee, ops)
        umax_s = ops.minimum(p.u_max, p.vs_max / ops.maximum(abs(vdc), 1e-3))
        u_s, sat_vs = _limit(u_s_cmd, umax_s, p.knee, ops)
        dv_sh = vdc * (u_sh_cmd - u_sh)  # voltage the limits withhold (local frame)
        dv_s = vdc * (u_s_cmd - u_s)
        # --- protection state: a bypassed series converter injects nothing, a blocked shunt
        # converter lets its current decay (T_blk); neither exchanges DC power then
        run_s = 1.0 - p.bypass
        run_sh = 1.0 - p.block_sh
        u_s = u_s * run_s
        u_sh = u_sh * run_sh
        # --- anti-windup (back-calculation on the current shortfall)
        short_s = (is_ref - is_ref_un) + dv_s / z_s
        short_sh = (ish_ref - ish_ref_un) + dv_sh / z_sh
        k_aw = p.k_aw
        # --- branch and DC-link equations (network frame)
        back = rot.conjugate()  # e^{j theta}
        f_sh = (run_sh * (Vi - z_sh * ish_n - vdc * u_sh * back)
                - p.block_sh * (p.X_sh / (self.w_b * p.T_blk)) * ish_n)
        f_s = Vi - Vj - z_s * is_n - vdc * u_s * back
        f_dc = (u_sh * ish.conjugate()).real + (u_s * is_c).real - vdc / p.R_dc
        inj_i = -(ish_n + is_n)
        f = {
            "ishr": f_sh.real, "ishi": f_sh.imag, "isr": f_s.real, "isi": f_s.imag,
            "vdc": f_dc,
            "vmir": v.vr - v.vmir, "vmii": v.vi - v.vmii,
            "vmjr": v.vrj - v.vmjr, "vmji": v.vij - v.vmji,
            "vr": inj_i.real, "vi": inj_i.imag, "vrj": is_n.real, "vij": is_n.imag,
            "p_aux": -v.p_aux, "q_aux": -v.q_aux, "v_aux": -v.v_aux,
            "q_inj": (Vi * inj_i.conjugate()).imag - v.q_inj,
            # the outer integrators hold while their converter is out of service
            "xi_p": run_s * (p.ki_p * err_p + k_aw * short_s.real),
            "xi_q": run_s * (p.ki_q * err_q - k_aw * short_s.imag),
            "xi_dc": run_sh * (p.ki_dc * err_dc + k_aw * short_sh.real),
            "xi_v": run_sh * (p.ki_v * err_v + k_aw * short_sh.imag),
        }
        if self.controller != "pi":  # 0 = -xi (unused)
            f["xi_dsh"], f["xi_qsh"] = -v.xi_dsh, -v.xi_qsh
            f["xi_ds"], f["xi_qs"] = -v.xi_ds, -v.xi_qs
        else:
            f["xi_dsh"] = d_sh["xi_d"] + p.a_pi * dv_sh.real
            f["xi_qsh"] = d_sh["xi_q"] + p.a_pi * dv_sh.imag
            f["xi_ds"] = d_s["xi_d"] + p.a_pi * dv_s.real
            f["xi_qs"] = d_s["xi_q"] + p.a_pi * dv_s.imag
        if not full:
            return f
        return SimpleNamespace(
            Vi=Vi, Vj=Vj, E=E, rot=rot, ish_n=ish_n, is_n=is_n, ish=ish, is_=is_, vdc=vdc,
            is_ref=is_ref, sat_is=sat_is, ish_ref=ish_ref, sat_ish=sat_ish, u_sh=u_sh,
            sat_ush=sat_ush, u_s=u_s, sat_vs=sat_vs, cl_sh=cl_sh, f=f,
            dxi={k: f[k] for k in ("xi_p", "xi_q", "xi_dc", "xi_v") + PI_STATES})

    # ---------------------------------------------------------------- equations
    def equations(self, v: Any, p: Any, ops: Any, t: float) -> dict[str, Any]:
        """Contract rule 10: the residual of :meth:`_signals` (module docstring)."""
        return self._signals(v, p, ops, full=False)

    # ------------------------------------------------------------------ outputs
    def energy(self, v: VarView) -> tuple[np.ndarray, np.ndarray]:
        """``w`` and the analytic ``dw/dt`` (module docstring, section 5)."""
        p = self.p
        ish = v.ishr + 1j * v.ishi
        is_ = v.isr + 1j * v.isi
        Vi = v.vr + 1j * v.vi
        Vj = v.vrj + 1j * v.vij
        w = (0.5 * p.X_sh / self.w_b * np.abs(ish) ** 2 + 0.5 * p.X_s / self.w_b * np.abs(is_) ** 2
             + p.H_dc * v.vdc ** 2)
        dw = ((Vi * np.conj(ish)).real + ((Vi - Vj) * np.conj(is_)).real
              - p.R_sh * np.abs(ish) ** 2 - p.R_s * np.abs(is_) ** 2 - v.vdc ** 2 / p.R_dc)
        return w, dw

    def outputs(self, v: VarView) -> dict[str, np.ndarray]:
        p = self.array_params()
        s = self._signals(v, p, _NP)
        w, dw = self.energy(v)
        w_err = (0.5 * p.X_sh / self.w_b * np.abs(s.ish - s.ish_ref) ** 2
                 + 0.5 * p.X_s / self.w_b * np.abs(s.is_ - s.is_ref) ** 2
                 + p.H_dc * (s.vdc - p.vdc_ref) ** 2)
        s_line = s.Vj * np.conj(s.is_n) * self.sbase
        s_sh = s.Vi * np.conj(s.ish_n) * self.sbase
        one = np.ones_like(w)
        return {
            "i_dsh": s.ish.real, "i_qsh": s.ish.imag, "i_ds": s.is_.real, "i_qs": s.is_.imag,
            "vdc": s.vdc, "v_inj": np.abs(s.vdc * s.u_s),
            "p_line": s_line.real, "q_line": s_line.imag, "p_sh": s_sh.real, "q_sh": s_sh.imag,
            # power each converter delivers into the DC link (pu): V_dc Re(u conj(i))
            "p_dc_sh": s.vdc * (s.u_sh * s.ish.conjugate()).real,
            "p_dc_s": s.vdc * (s.u_s * s.is_.conjugate()).real,
            "w": w, "dw": dw, "w_err": w_err,
            "sat_vs": s.sat_vs * one, "sat_ush": s.sat_ush * one, "sat_ish": s.sat_ish * one,
            "i_sh": np.abs(s.ish), "i_s": np.abs(s.is_), "cl_sh": s.cl_sh * one,
            "bypass": p.bypass * one, "block_sh": p.block_sh * one,
        }

    # ------------------------------------------------------------------- init
    def init(self, v: VarView, ctx: InitContext) -> None:
        p = self.p
        for par in ("p_ref", "q_ref", "q_sh0"):
            bad = ~np.isfinite(getattr(p, par))
            if bad.any():
                raise InitializationError(
                    f"UPFC {', '.join(np.array(self.names)[bad])}: {par} is not set; solve the "
                    "power flow with vscdyn.models.converters.upfc_pf.upfc_power_flow, which "
                    "sets the UPFC's references and initial point")
        Vi = v.vr + 1j * v.vi
        Vj = v.vrj + 1j * v.vij
        E = np.abs(Vi)
        p.v_ref[:] = np.where(np.isfinite(p.v_ref), p.v_ref, E)
        is_n = np.conj((p.p_ref + 1j * p.q_ref) / Vj)
        vs_n = Vi - Vj - (p.R_s + 1j * p.X_s) * is_n
        vdc = p.vdc_ref.copy()
        ps = (vs_n * np.conj(is_n)).real  # series converter's power into the DC link
        a = p.R_sh / E ** 2
        d = vdc ** 2 / p.R_dc - ps  # active power the shunt converter must deliver to DC
        c = d + a * p.q_sh0 ** 2
        disc = 1.0 - 4.0 * a * c
        if (disc < 0).any():
            raise self.fail(disc < 0, "the shunt converter cannot supply the DC link's power "
                            "at this operating point")
        psh = np.where(a > 0, (1.0 - np.sqrt(np.maximum(disc, 0.0))) / (2.0 * np.where(
            a > 0, a, 1.0)), c)
        ish_n = np.conj((psh + 1j * p.q_sh0) / Vi)
        vsh_n = Vi - (p.R_sh + 1j * p.X_sh) * ish_n
        rot = np.conj(Vi) / E
        self._check_limits(vs_n, ish_n, is_n, vsh_n / vdc, vs_n / vdc)
        v.ishr, v.ishi = ish_n.real, ish_n.imag
        v.isr, v.isi = is_n.real, is_n.imag
        v.vdc = vdc
        v.p_aux = np.zeros(self.n)
        v.q_aux = np.zeros(self.n)
        v.v_aux = np.zeros(self.n)
        v.q_inj = (Vi * np.conj(-(ish_n + is_n))).imag
        v.vmir, v.vmii, v.vmjr, v.vmji = Vi.real, Vi.imag, Vj.real, Vj.imag
        ish, is_ = ish_n * rot, is_n * rot
        v.xi_p = is_.real
        v.xi_q = -is_.imag
        ps_ff = ((E - Vj * rot) * np.conj(is_)).real - p.R_s * np.abs(is_) ** 2
        v.xi_dc = ish.real + p.ff * ps_ff / E
        v.xi_v = ish.imag
        if self.controller == "pi":
            c_sh, c_s = self._controllers(p, _NP)
            one = np.ones_like(E)
            x_sh = c_sh.init_states(E + 0j, ish, vdc, p.R_sh, p.X_sh, one)
            x_s = c_s.init_states(E - Vj * rot, is_, vdc, p.R_s, p.X_s, one)
            v.xi_dsh, v.xi_qsh = x_sh["xi_d"], x_sh["xi_q"]
            v.xi_ds, v.xi_qs = x_s["xi_d"], x_s["xi_q"]
        else:
            for k in ("xi_dsh", "xi_qsh", "xi_ds", "xi_qs"):
                setattr(v, k, np.zeros(self.n))

    def _check_limits(self, vs, ish, is_, u_sh, u_s) -> None:
        p = self.p
        tol = 1e-9
        checks = (
            (np.abs(vs) > p.vs_max + tol, "series injection |V_dc u_s| = {:.4g} pu exceeds "
             "vs_max = {:.4g} pu", np.abs(vs), p.vs_max),
            (np.abs(ish) > p.ish_max + tol, "shunt current |i_sh| = {:.4g} pu exceeds ish_max "
             "= {:.4g} pu", np.abs(ish), p.ish_max),
            (np.abs(is_) > p.is_max + tol, "series current |i_s| = {:.4g} pu exceeds is_max = "
             "{:.4g} pu", np.abs(is_), p.is_max),
            (np.abs(u_sh) > p.u_max + tol, "shunt modulation |u_sh| = {:.4g} exceeds u_max = "
             "{:.4g}", np.abs(u_sh), p.u_max),
            (np.abs(u_s) > p.u_max + tol, "series modulation |u_s| = {:.4g} exceeds u_max = "
             "{:.4g}", np.abs(u_s), p.u_max),
        )
        for bad, msg, val, lim in checks:
            if bad.any():
                k = int(np.flatnonzero(bad)[0])
                raise InitializationError(
                    f"UPFC {self.names[k]}: at the initial point the " + msg.format(val[k], lim[k])
                    + "; the targets (p_ref, q_ref, v_ref) are not reachable")

    # ----------------------------------------------------------- steady state
    @classmethod
    def steady_state(cls, case: Any) -> tuple[Any, Any]:
        """Contract rule 13: the UPFC power flow (:func:`.upfc_pf.upfc_power_flow`); the case
        returned holds the UPFCs' references and ``q_sh0`` in their device records."""
        upf = upfc_power_flow(case)
        return upf.case, upf

    # -------------------------------------------------------------- protection
    def discrete(self, v: VarView, t: float) -> list[str]:
        """Contract rule 11: the DC-link and over-current protection, after each step
        (:func:`.upfc_protection.protect`). Returns one line per action."""
        return protect(self, v, t)

    def discrete_idle(self, z: np.ndarray, gidx: np.ndarray, pos: dict[str, int]) -> bool:
        """Rule 11: no protection threshold reached and no restart timer running
        (:func:`.upfc_protection.idle`): :meth:`discrete` would do nothing. Only for the
        protection as defined here: a class whose :meth:`discrete` is another (a subclass,
        a test's replacement) is never idle."""
        if type(self).discrete is not _PROTECTION:
            return False
        return idle(self, z, gidx, pos)

    # ----------------------------------------------------------- construction
    @classmethod
    def from_devices(cls, case: Any, devices: list[dict[str, Any]] | None = None
                     ) -> list[UPFC]:
        """Model objects for the UPFC device dicts (``model = "UPFC"``) of ``case`` (or the
        given ``devices``), one per combination of options (the protocol of
        :func:`vscdyn.models.converters.device_models`). A device dict holds ``name``,
        ``bus`` (i), ``node`` (j), ``line``, the options ``controller``, ``dc_voltage``,
        ``r_basis`` and numeric parameters (the table of :attr:`params`)."""
        if devices is None:
            devices = list(getattr(case, "devices", None) or [])
        mine = [d for d in devices if str(d.get("model", "")).upper() == cls.name]
        return [cls(names, values, attrs, getattr(case, "source", None), **opts)
                for opts, names, values, attrs in group_records(
                    cls.name, mine, ("bus", "node"), cls.default_options, drop=("line",))]


#: the protection :meth:`UPFC.discrete_idle` tests for
_PROTECTION = UPFC.discrete


def _limit(u: Any, umax: Any, knee: Any, ops: Any) -> tuple[Any, Any]:
    """The UPFC's magnitude limiter with a smooth knee: ``u_lim, saturated`` from
    :func:`~vscdyn.control.blocks.limit_magnitude` (``knee = 1``: the hard limit)."""
    return limit_magnitude(u, umax, knee, ops)


#: numpy operations (arrays of instances, or trajectories), and the same on Python numbers (one
#: instance; the residual's fast path)
_NP = NP_OPS
_PY = PY_OPS
