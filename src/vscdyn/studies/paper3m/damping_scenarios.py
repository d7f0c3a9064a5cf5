"""Damping control of the UPFC in ``paper3m``: the scenario definitions and how each is built.

Scenarios (:data:`DAMPING_SCENARIOS`), each a scenario of :mod:`.scenarios` plus one damping
controller (:mod:`vscdyn.models.damping`) driving the UPFC's auxiliary inputs ``p_aux`` /
``q_aux`` (added to its line-power references):

- ``ef_tef``: energy-function converter control (eq. 16, scenario ``ef``) + the energy-function
  (Lyapunov) damping controller ``TEF`` (the paper's ref. [14] idea): ``dP_L = K_p w``, with
  ``w`` the washout-filtered rate of the angle across the UPFC and line L4 (bus 9 to bus 6).
- ``ef_pod``: ``ef`` + a conventional POD (washout, two lead-lags) on the active power of L6
  measured at bus 9 (the UPFC's own substation; L4's power is what the UPFC holds, so it is no
  input for it), phase-compensated from the open-loop residue (:func:`.tuning.pod_phase_design`).
- ``pi_tef``: the conventional cascaded PI current control (scenario ``pi``) + ``TEF``.

Why the angle to bus 6 and not to the UPFC's output node 10 (``TEF`` option ``far``): the exact
rate is ``dW/dt = -dP_L (w_9 - w_10)``, but node 10's angle moves with ``P_L`` itself (L4's
angle ``theta_10 - theta_6`` grows with its power), so ``w_9 - w_10`` contains the controller's
own output and the useful gain is small. Writing ``w_9 - w_10 = w_96 - f' dP_L'`` (``f'`` =
d(L4 angle)/d(P_L)), ``dW/dt = -dP_L w_96 + d/dt(f' dP_L^2 / 2)``: with ``W~ = W - f' dP_L^2/2``
(the energy with L4's share counted at the UPFC) ``dW~/dt = -dP_L w_96``, and the law
``dP_L = K w_96`` makes that rate ``-K w_96^2``. Bus 6's voltage is that of L4's far end,
which a UPFC computes from its own measurements (``V_10`` and the line current) and L4's
impedance; in the phasor model that estimate equals ``V_6`` exactly, and the model reads it.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any

import vscdyn
from vscdyn.case.data import Case, DynRecord
from vscdyn.errors import CaseError
from vscdyn.sim.build import Built
from vscdyn.sim.simulate import steady_state

from .case import UPFC_BUS, UPFC_NAME, UPFC_NODE
from .scenarios import scenario_case

UPFC_FAR = "6"  # L4's far end
#: the branch the POD measures: L6 at bus 9 (towards bus 8), with its series impedance
POD_LINE = {"bus": UPFC_BUS, "node": "8", "r": 0.0119, "x": 0.1008}
TARGET = f"upfc.{UPFC_NAME}"

#: TEF: the gain :func:`.tuning.tune_tef` chooses (detailed machines): the knee of the G1 mode's
#: damping ratio against the gain; past it the damping hardly rises while the first swing of G1
#: deepens (the modulation adds to the machine's electrical power). Limits well inside the
#: UPFC's rating.
TEF_PARAMS: dict[str, float] = {"K_p": 0.5, "K_q": 0.0, "T_w": 0.05, "T_v": 0.05,
                                "dp_max": 0.5, "dq_max": 0.3}
#: TEFSH, the shunt (bus-9 voltage) channel of the same energy law: the gain
#: :func:`.tuning.tune_tefsh` chooses (the knee of the G2 mode's damping ratio, with TEF at
#: the K_p above); the offset of the voltage reference limited to 0.1 pu, its leak 2 s (well
#: above the swing periods)
TEFSH_PARAMS: dict[str, float] = {"K_v": 1.0, "T_r": 2.0, "dv_max": 0.1}
#: the tuning rule: the smallest gain that buys at least this share of the sweep's largest
#: damping-ratio gain over the zero gain
KNEE = 0.9
#: POD: lead-lags from :func:`.tuning.pod_phase_design` (detailed machines, G1 mode), gain
#: from the eigenvalue sweep
POD_PARAMS: dict[str, float] = {"K": 0.2, "T_w": 5.0, "T1": 0.773, "T2": 0.125, "T3": 0.773,
                                "T4": 0.125, "dp_max": 0.5}


@dataclass(frozen=True)
class DampingScenario:
    """A damping scenario: UPFC scenario ``base`` of :mod:`.scenarios` plus ``controller``."""

    name: str
    title: str
    base: str
    controller: str  # "TEF" or "POD"
    params: dict[str, float] = field(default_factory=dict)
    #: parameters of the shunt channel TEFSH acting beside the controller (None: without)
    shunt: dict[str, float] | None = None


DAMPING_SCENARIOS: dict[str, DampingScenario] = {s.name: s for s in (
    DampingScenario("ef_tef", "UPFC, energy-function control (eq. 16) + energy-function "
                    "damping of both branches (TEF on L4's power, TEFSH on bus 9's voltage)",
                    "ef", "TEF", TEF_PARAMS, TEFSH_PARAMS),
    DampingScenario("ef_tef_series", "UPFC, energy-function control + energy-function damping "
                    "of the series branch only (TEF)", "ef", "TEF", TEF_PARAMS),
    DampingScenario("ef_pod", "UPFC, energy-function control + conventional POD on L6's power",
                    "ef", "POD", POD_PARAMS),
    DampingScenario("pi_tef", "UPFC, conventional PI current control + energy-function "
                    "damping of both branches (TEF + TEFSH)", "pi", "TEF", TEF_PARAMS,
                    TEFSH_PARAMS),
)}


def get(name: str) -> DampingScenario:
    try:
        return DAMPING_SCENARIOS[name]
    except KeyError:
        raise CaseError(f"unknown damping scenario {name!r}; damping scenarios: "
                        f"{', '.join(DAMPING_SCENARIOS)}") from None


# ---------------------------------------------------------------------- building
def damping_record(controller: str, params: dict[str, float], name: str = "D1") -> DynRecord:
    """The dynamic record of a damping controller acting on the paper's UPFC."""
    if controller == "TEF":
        attrs = {"bus": UPFC_BUS, "node": UPFC_NODE, "far": UPFC_FAR, "target": TARGET}
        return DynRecord("TEF", name, {**params, "_attrs": attrs})
    if controller == "POD":
        prm = {"r": POD_LINE["r"], "x": POD_LINE["x"], **params}
        attrs = {"bus": POD_LINE["bus"], "node": POD_LINE["node"], "target": TARGET}
        return DynRecord("POD", name, {**prm, "_attrs": attrs})
    if controller == "TEFSH":
        attrs = {"bus": UPFC_BUS, "target": TARGET}
        return DynRecord("TEFSH", name, {**params, "_attrs": attrs})
    raise CaseError(f"unknown damping controller {controller!r}; use 'TEF', 'TEFSH' or 'POD'")


#: the steady state of each UPFC scenario, by (scenario, machines), in this process
_STEADY: dict[tuple[str, str], tuple[Case, Any]] = {}


def scenario_steady_state(base: str, machines: str) -> tuple[Case, Any]:
    """A copy of UPFC scenario ``base``'s case after its steady state (contract rule 13) and
    of its power flow. Solved once per process: the damping controllers are dynamic records,
    which the steady state (the network, the generators and the UPFC's device record) does not
    read, so every gain of a sweep has the same operating point."""
    key = (base, machines)
    if key not in _STEADY:
        _STEADY[key] = steady_state(scenario_case(base, machines))
    return copy.deepcopy(_STEADY[key])  # one deepcopy: the case and pf.case stay one object


def build_case_with(base: str, machines: str, controller: str | None,
                    params: dict[str, float], shunt: dict[str, float] | None = None) -> Built:
    """Build UPFC scenario ``base`` with a damping ``controller`` (None: without) and, with
    ``shunt`` (TEFSH parameters), the shunt channel beside it (neither: the scenario as
    :func:`.scenarios.build_scenario` builds it, from the steady state solved once)."""
    case, pf = scenario_steady_state(base, machines)
    if controller is not None:
        case.dynamics.append(damping_record(controller, params))
    if shunt is not None:
        case.dynamics.append(damping_record("TEFSH", shunt, name="D2"))
    return vscdyn.prepare(case, pf=pf)


def build_damping_scenario(name: str, machines: str = "classical", **params: float) -> Built:
    """Power flow with the UPFC, models and an initialised system (as ``build_scenario``)."""
    sc = get(name)
    return build_case_with(sc.base, machines, sc.controller, {**sc.params, **params}, sc.shunt)
