"""Tuning of the damping controllers of :mod:`.damping_scenarios` on ``paper3m``.

:func:`eigen_sweep`: the damping ratio of the electromechanical modes (eigenvalues of the
linearised case with the controller) against a gain; :func:`tune_tef` / :func:`tune_tefsh`:
that sweep and the first negative swings of G1 and G2 (short simulations of the fault, in
parallel through :func:`vscdyn.jobs.run_jobs`), and the gain chosen by :func:`choose_gain`;
:func:`mode_residues`: how far each damping channel reaches each mode; :func:`pod_phase_design`:
the POD's lead-lags from the open-loop residue.
"""

from __future__ import annotations

import cmath
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import vscdyn
from vscdyn.analysis.metrics import first_negative_swing
from vscdyn.errors import SimulationError
from vscdyn.jobs import JobResult, run_jobs
from vscdyn.sim.build import Built

from .damping_scenarios import KNEE, POD_PARAMS, TEF_PARAMS, TEFSH_PARAMS, build_case_with
from .metrics import em_modes
from .scenarios import fault
from .settings import DT, GENERATORS, T_OFF, T_ON, sim_options


def _em(built: Built) -> dict[str, dict[str, float]]:
    """Per generator the electromechanical mode its rotor participates in most."""
    return em_modes(built)["per_generator"]


def _raise(r: JobResult) -> Any:
    raise SimulationError(f"tuning run {r.key}: {r.error}")


def _first_swings_job(args: tuple) -> dict[str, float]:
    return _first_swings(*args)


def _sweep_case(base: str, machines: str, controller: str, k: float,
                params: dict[str, float] | None) -> Built:
    """``base`` with ``controller``'s gain set to ``k``; ``TEFSH`` sweeps act beside ``TEF``
    at :data:`TEF_PARAMS`."""
    if controller == "TEFSH":
        return build_case_with(base, machines, "TEF", TEF_PARAMS,
                               {**(params or TEFSH_PARAMS), "K_v": float(k)})
    key = "K_p" if controller == "TEF" else "K"
    prm = dict(params or (TEF_PARAMS if controller == "TEF" else POD_PARAMS))
    return build_case_with(base, machines, controller, {**prm, key: float(k)})


def eigen_point(k: float, machines: str = "classical", base: str = "ef",
                controller: str = "TEF", params: dict[str, float] | None = None
                ) -> dict[str, Any]:
    """One point of :func:`eigen_sweep`: the electromechanical modes at gain ``k``."""
    return {"gain": float(k), "modes": _em(_sweep_case(base, machines, controller, k, params))}


def eigen_sweep(gains: Sequence[float], machines: str = "classical", base: str = "ef",
                controller: str = "TEF", params: dict[str, float] | None = None
                ) -> list[dict[str, Any]]:
    """Electromechanical modes (per generator) against the gain of ``controller`` (``TEF``:
    ``K_p``; ``TEFSH``: ``K_v``, beside TEF; ``POD``: ``K``)."""
    return [eigen_point(k, machines, base, controller, params) for k in gains]


def _first_swings(base: str, machines: str, controller: str | None, params: dict[str, float],
                  tf: float, dt: float, shunt: dict[str, float] | None = None
                  ) -> dict[str, float]:
    built = build_case_with(base, machines, controller, params, shunt)
    res = vscdyn.simulate(built, tf, [fault()], dt=dt, **sim_options())
    return {g: first_negative_swing(res.t, res[f"gen.{g}.p"], T_ON, T_OFF).depth_mw
            for g in GENERATORS}


def choose_gain(gains: Sequence[float], zeta: Sequence[float], knee: float = KNEE) -> int:
    """Index of the smallest gain that buys at least ``knee`` of the largest damping-ratio gain
    over the smallest gain of the sweep (zero: without the controller). Beyond this knee more
    gain buys little damping and costs first swing, since the modulation itself enters the
    machines' electrical power."""
    g = np.asarray(gains, dtype=float)
    z = np.asarray(zeta, dtype=float)
    order = np.argsort(g)
    gain_z = z - z[order[0]]
    top = float(np.max(gain_z))
    if top <= 0:  # no gain helps: the smallest
        return int(order[0])
    return int(next(i for i in order if gain_z[i] >= knee * top))


def _swing_jobs(controller: str, gains: Sequence[float], machines: str
                ) -> list[tuple[str, tuple]]:
    """The short fault simulations of a tuning sweep (arguments of :func:`_first_swings`),
    one per gain, then the one without the UPFC."""
    def job(kk: float) -> tuple:
        if controller == "TEFSH":
            return ("ef", machines, "TEF", TEF_PARAMS, 3.0, DT,
                    {**TEFSH_PARAMS, "K_v": float(kk)})
        return ("ef", machines, "TEF", {**TEF_PARAMS, "K_p": float(kk)}, 3.0, DT)

    jobs = [(f"{controller} {kk:g}", job(kk)) for kk in gains]
    jobs.append(("no_upfc", ("no_upfc", machines, None, {}, 3.0, DT)))
    return jobs


def _tuning_result(controller: str, mode: str, gains: Sequence[float], machines: str,
                   eig: list[dict[str, Any]], swings: list[dict[str, float]] | None
                   ) -> dict[str, Any]:
    """A tuning's entry of ``damping_metrics.json`` from its eigen sweep and (when not None)
    the first swings of :func:`_swing_jobs`, in their order."""
    z = [e["modes"][mode]["damping_ratio"] for e in eig]
    k = choose_gain(gains, z)
    out: dict[str, Any] = {"machines": machines, "controller": controller, "mode": mode,
                           "eigen": eig, "chosen": eig[k]["gain"], "zeta_chosen": z[k],
                           "zeta_max": float(max(z)),
                           "gain_at_zeta_max": eig[int(np.argmax(z))]["gain"],
                           "rule": f"smallest gain that buys >= {KNEE:g} of the sweep's largest "
                                   f"gain in the {mode}-mode damping ratio"}
    if swings is not None:
        out["swing"] = [{"gain": float(kk), "first_negative_swing_mw": r}
                        for kk, r in zip(gains, swings[:-1], strict=True)]
        out["no_upfc_swing"] = swings[-1]
    return out


def _tuning(controller: str, mode: str, gains: Sequence[float], machines: str,
            workers: int | None, swings: bool) -> dict[str, Any]:
    eig = eigen_sweep(gains, machines, controller=controller)
    res = None
    if swings:
        res = [r.value if r.error is None else _raise(r) for r in
               run_jobs(_first_swings_job, _swing_jobs(controller, gains, machines),
                        workers=workers)]
    return _tuning_result(controller, mode, gains, machines, eig, res)


#: the gains of the sweeps of the damping study: TEF's ``K_p``, TEFSH's ``K_v``, the POD's ``K``
TEF_GAINS = (0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 4.0)
TEFSH_GAINS = (0.0, 0.5, 1.0, 2.0, 4.0, 8.0)
POD_GAINS = (0.05, 0.1, 0.2, 0.4, 0.8)
#: the tunings of the damping study: (entry of damping_metrics.json, controller, mode, gains)
TUNINGS = (("tuning", "TEF", "G1", TEF_GAINS), ("tuning_shunt", "TEFSH", "G2", TEFSH_GAINS))


def _swing_key(controller: str, label: str) -> tuple:
    """The key of a swing job of :func:`tuning_tasks`: the run without the UPFC (the same in
    every tuning) is one job."""
    return ("swing", label) if label == "no_upfc" else ("swing", controller, label)


def tuning_tasks(machines: str) -> list[tuple[tuple, tuple[str, tuple]]]:
    """Every computation of the damping study's tuning as independent jobs ``(key, (kind,
    args))`` for :func:`run_task`, so that one worker pool runs them beside the scenarios
    (:func:`tuning_entries` assembles the results)."""
    out: list[tuple[tuple, tuple[str, tuple]]] = [
        (("residues",), ("residues", (machines,))),
        (("pod_design",), ("pod_design", (machines,)))]
    for _entry, ctrl, _mode, gains in TUNINGS:
        out += [(_swing_key(ctrl, key), ("swing", args))
                for key, args in _swing_jobs(ctrl, gains, machines)
                if key != "no_upfc" or ctrl == TUNINGS[0][1]]  # that run once for all
        out += [(("eigen", ctrl, float(k)), ("eigen", (k, machines, "ef", ctrl)))
                for k in gains]
    out += [(("eigen", "POD", float(k)), ("eigen", (k, machines, "ef", "POD")))
            for k in POD_GAINS]
    return out


def tuning_entries(machines: str, values: dict[tuple, Any]) -> dict[str, Any]:
    """The ``mode_residues``, ``tuning``, ``tuning_shunt`` and ``tuning_pod`` entries of
    ``damping_metrics.json`` from the results of :func:`tuning_tasks` (by key); the same as
    :func:`mode_residues`, :func:`tune_tef`, :func:`tune_tefsh`, :func:`pod_phase_design` and
    :func:`eigen_sweep` give."""
    out: dict[str, Any] = {"mode_residues": values[("residues",)]}
    for entry, ctrl, mode, gains in TUNINGS:
        eig = [values[("eigen", ctrl, float(k))] for k in gains]
        sw = [values[_swing_key(ctrl, key)] for key, _ in _swing_jobs(ctrl, gains, machines)]
        out[entry] = _tuning_result(ctrl, mode, gains, machines, eig, sw)
    out["tuning_pod"] = {"design": values[("pod_design",)],
                         "eigen": [values[("eigen", "POD", float(k))] for k in POD_GAINS]}
    return out


def run_task(kind: str, args: tuple) -> Any:
    """One job of :func:`tuning_tasks` (in a worker process)."""
    fn = {"residues": mode_residues, "pod_design": pod_phase_design, "swing": _first_swings,
          "eigen": eigen_point}[kind]
    return fn(*args)


def tune_tef(machines: str, gains: Sequence[float] = TEF_GAINS,
             workers: int | None = None, swings: bool = True) -> dict[str, Any]:
    """Eigen and swing sweeps of the TEF gain ``K_p`` (series branch alone); the chosen gain
    is the knee of the G1 mode's damping ratio (:func:`choose_gain`; the series branch has no
    hold on the G2 mode, see :func:`mode_residues`)."""
    return _tuning("TEF", "G1", gains, machines, workers, swings)


def tune_tefsh(machines: str, gains: Sequence[float] = TEFSH_GAINS,
               workers: int | None = None, swings: bool = True) -> dict[str, Any]:
    """Eigen and swing sweeps of the shunt channel's gain ``K_v`` (TEF at :data:`TEF_PARAMS`
    beside it); the chosen gain is the knee of the G2 mode's damping ratio."""
    return _tuning("TEFSH", "G2", gains, machines, workers, swings)


def _sensitivity(mk: Callable[[float], Built], eps: float
                 ) -> tuple[dict[str, complex], dict[str, dict[str, float]]]:
    """Per generator's mode ``R = (lambda(eps) - lambda(0)) / eps`` for the case ``mk(gain)``,
    and the modes at zero gain."""
    l0, l1 = _em(mk(0.0)), _em(mk(eps))
    return ({g: (complex(l1[g]["real"], l1[g]["imag"])
                 - complex(l0[g]["real"], l0[g]["imag"])) / eps for g in GENERATORS}, l0)


#: the POD with neutral lead-lags (a pure gain behind the washout), for its residue
_POD_NEUTRAL = {**POD_PARAMS, "T1": 0.1, "T2": 0.1, "T3": 0.1, "T4": 0.1}


def mode_residues(machines: str = "detailed", base: str = "ef", eps: float = 0.02
                  ) -> dict[str, dict[str, Any]]:
    """How far each damping channel reaches each generator's mode: the mode's sensitivity to a
    small gain, ``R = (lambda(eps) - lambda(0)) / eps`` (1/s per unit gain; the open-loop
    residue of the loop up to the controller's own transfer function), for ``TEF`` (L4's
    power from the angle rate), ``TEFSH`` (bus 9's voltage from the reactive injection, TEF
    absent) and ``POD`` (L4's power from L6's power, lead-lags neutral)."""
    makers: dict[str, Callable[[float], Built]] = {
        "TEF": lambda k: build_case_with(base, machines, "TEF", {**TEF_PARAMS, "K_p": k}),
        "TEFSH": lambda k: build_case_with(base, machines, None, {},
                                           {**TEFSH_PARAMS, "K_v": k}),
        "POD": lambda k: build_case_with(base, machines, "POD", {**_POD_NEUTRAL, "K": k}),
    }
    out: dict[str, dict[str, Any]] = {}
    for ctrl, mk in makers.items():
        R, l0 = _sensitivity(mk, eps)
        out[ctrl] = {g: {"abs": abs(r), "real": r.real, "imag": r.imag,
                         "freq_hz": l0[g]["freq_hz"]} for g, r in R.items()}
    return out


def lead_lag_design(residue: complex, omega: float, max_stage_deg: float = 60.0
                    ) -> dict[str, float]:
    """Two equal lead-lag stages that rotate the open-loop residue onto the negative real axis
    at ``omega`` (rad/s): ``phi = pi - arg R`` (wrapped to ``(-pi, pi]``; when
    ``|phi| > 2 max_stage`` the gain's sign is flipped and ``phi - pi`` compensated instead),
    ``alpha = (1 - sin(phi/2)) / (1 + sin(phi/2))``, ``T1 = T3 = 1/(omega sqrt(alpha))``,
    ``T2 = T4 = alpha T1`` (each stage gives ``phi/2`` at ``omega``)."""
    phi = math.pi - cmath.phase(residue)
    phi = (phi + math.pi) % (2 * math.pi) - math.pi
    sign = 1.0
    if abs(phi) > math.radians(2 * max_stage_deg):
        phi -= math.copysign(math.pi, phi)
        sign = -1.0
    s = math.sin(phi / 2)
    alpha = (1 - s) / (1 + s)
    T1 = 1.0 / (omega * math.sqrt(alpha))
    return {"T1": T1, "T2": alpha * T1, "T3": T1, "T4": alpha * T1, "sign": sign,
            "phase_deg": math.degrees(phi)}


def pod_phase_design(machines: str = "classical", base: str = "ef", gen: str = "G1",
                     eps: float = 0.02, T_w: float = 5.0) -> dict[str, float]:
    """Lead-lag time constants of the POD from the open-loop residue of ``gen``'s mode: the
    mode's sensitivity to a small pure gain ``eps`` (washout only, lead-lags neutral),
    ``R = (lambda(eps) - lambda(0)) / eps``, compensated by :func:`lead_lag_design`."""
    R, l0 = _sensitivity(lambda k: build_case_with(base, machines, "POD",
                                                   {**_POD_NEUTRAL, "T_w": T_w, "K": k}), eps)
    return {**lead_lag_design(R[gen], l0[gen]["imag"]), "residue_abs": abs(R[gen]),
            "freq_hz": l0[gen]["freq_hz"]}
