"""The one entry point: :func:`simulate`."""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Sequence

import numpy as np

from ..case.data import Case
from ..compile import stepstatus
from ..compile.stepper import make as make_stepper
from ..errors import CaseError, SimulationError
from ..models.converters import device_class
from ..models.families import family_of
from ..network.powerflow import power_flow
from ..validate import check_run
from .build import Built, build, make_models
from .events import Event, EventContext
from .integrator import INTEGRATORS, solve_algebraic
from .results import Results


class LossOfSynchronism(UserWarning):
    """Warned when a run stops because a machine lost synchronism."""


def prepare(case: Case, *, pf=None, default_machine: str | None = None) -> Built:
    """Power flow (unless given), models and an initialised system."""
    if pf is None:
        case, pf = steady_state(case)
    models = make_models(case, default_machine=default_machine)
    return build(case, pf, models)


def steady_state(case: Case):
    """The power flow that matches the case's devices (contract rule 13): the plain power flow
    without devices, else the steady state of the devices' models (which may return a case
    completed with the devices' set-points, or with nodes of their own)."""
    classes = {device_class(d.get("model", ""), case) for d in case.devices
               if isinstance(d, dict)}
    if not classes:
        return case, power_flow(case)
    groups = {c.steady_state_group or c.name for c in classes}
    if len(groups) > 1:
        raise CaseError(f"devices of {sorted(c.name for c in classes)} have no combined steady "
                        "state yet (their models solve the power flow separately); solve it "
                        "yourself and pass pf= to prepare()", case.source)
    return min(classes, key=lambda c: c.name).steady_state(case)


def _check_events(events: Sequence[Event], case: Case, tf: float) -> None:
    for ev in events:
        ev.check(case)
        for t in ev.times():
            if t < 0 or t > tf:
                raise CaseError(f"event {ev} acts at t = {t}, outside [0, {tf}]")


def simulate(case: Case | Built, tf: float, events: Sequence[Event] = (), *, dt: float = 0.01,
             integrator: str = "trbdf2", tol: float = 1e-5, sync_limit_deg: float = 180.0,
             default_machine: str | None = None, progress: Callable[[float], None] | None = None,
             save_every: int = 1, adaptive: bool = False, rtol: float = 1e-3,
             atol: float = 1e-4, dt_max: float | None = None) -> Results:
    """Simulate ``case`` from its power-flow equilibrium to ``tf`` seconds.

    ``events``: :class:`Fault`, :class:`LineTrip`, :class:`GeneratorTrip`, :class:`SetpointStep`.
    ``dt``: the step (s); the integrator lands exactly on every event time.
    ``sync_limit_deg``: loss of synchronism is declared when the spread of the machines' rotor
    angles exceeds this; the run then stops and returns the results so far with
    ``res.status == "loss_of_synchronism"`` and a message naming the machine and the time.
    ``progress``: called with the simulated time after each step.
    ``adaptive``: vary the step with the integrator's error estimate (``rtol``, ``atol`` on
    every variable; ``dt`` is then the first step and the step after each event, ``dt_max``
    the largest). Fixed steps (the default) are what the peer comparisons use.
    A step whose Newton iteration fails is retried with half the step (up to 5 times).
    """
    tf, dt = check_run(tf, dt, events, adaptive=adaptive, dt_max=dt_max, case=case)
    if integrator not in INTEGRATORS:
        raise SimulationError(f"unknown integrator {integrator!r}; use one of {list(INTEGRATORS)}")
    built = case if isinstance(case, Built) else prepare(case, default_machine=default_machine)
    _check_events(events, built.case, tf)
    sysm = built.system
    net = EventContext(sysm, built.case, built.y_load, v0=built.pf.V)
    for ev in events:  # targets that only the assembled system can check
        if hasattr(ev, "resolve"):
            ev.resolve(net)
    # a Built is reusable: events change the network and device parameters of this run only
    saved = [(b.model.p, {k: v.copy() for k, v in b.model.p.as_dict().items()})
             for b in sysm.blocks]
    ybus0 = net.ybus()  # the network before any event, restored after the run
    sysm.set_ybus(ybus0)
    try:
        ctl = _StepControl(dt, adaptive, rtol, atol, dt_max or max(dt, tf / 50))
        res = _run(built, sysm, net, events, tf, ctl, integrator, tol, sync_limit_deg,
                   progress, save_every)
        res.case = built.case  # for Results.branch_power
        res.run = {"case": {"name": built.case.name, "source": built.case.source}, "tf": tf,
                   "dt": dt, "integrator": integrator, "adaptive": adaptive,
                   "events": list(events)}
        return res
    finally:
        for pv, vals in saved:
            for k, v in vals.items():
                getattr(pv, k)[:] = v
        sysm.set_ybus(ybus0)


class _StepControl:
    """Step-size selection: fixed, or from the error estimate (``h *= 0.9 err^(-1/3)``)."""

    def __init__(self, dt: float, adaptive: bool, rtol: float, atol: float, dt_max: float):
        self.dt0, self.adaptive, self.rtol, self.atol = dt, adaptive, rtol, atol
        self.dt_max = dt_max
        self.h = dt

    def after_event(self) -> None:
        self.h = self.dt0

    def error_norm(self, err: np.ndarray, z: np.ndarray) -> float:
        return float(np.max(np.abs(err) / (self.atol + self.rtol * np.abs(z))))

    def update(self, en: float) -> None:
        fac = 0.9 * max(en, 1e-10) ** (-1.0 / 3.0)
        self.h = min(self.h * min(4.0, max(0.2, fac)), self.dt_max)


_MAX_HALVINGS = 10


def _attempt(integ, sysm, t: float, z: np.ndarray, h: float, ctl: _StepControl):
    """One step of length ``h`` (substeps of h/2, h/4 ... h/1024 if Newton fails: right
    after a discontinuity a converter's millisecond loops may need a few tiny steps)."""
    for k in range(_MAX_HALVINGS + 1):
        hh = h / 2**k
        try:
            if k == 0:
                return _step(integ, sysm, t, z, hh, ctl.adaptive), hh
            zz, tt = z, t
            for _ in range(2**k):
                zz = _step(integ, sysm, tt, zz, hh, False)
                tt += hh
            return zz, h
        except SimulationError:
            if k == _MAX_HALVINGS:
                raise
            integ.reset()
            integ.counters.rejected += 1
    raise AssertionError("unreachable")


def _step(integ, sysm, t: float, z: np.ndarray, h: float, estimate: bool) -> np.ndarray:
    """One integrator step with the limiters' status held fixed (see System.freeze_limits).

    A state that goes beyond its limit during the step is held at the limit from the start of
    the step and the step is redone (System.pin_crossings): otherwise the states it drives
    would integrate its overshoot (a regulator with a 20 ms lag and a large error overshoots
    its ceiling by several pu within one step)."""
    z0 = sysm.freeze_limits(z, t)
    try:
        if z0 is not z:
            integ.forget_derivative()
        z1 = integ.step(sysm, t, z0, h, estimate=estimate)
        for _ in range(3):
            zp = sysm.pin_crossings(z0, z1)
            if zp is None:
                break
            z0 = zp
            integ.forget_derivative()
            z1 = integ.step(sysm, t, z0, h, estimate=estimate)
        return z1
    finally:
        sysm.release_limits()


def _run(built, sysm, net, events, tf, ctl, integrator, tol, sync_limit_deg, progress,
         save_every) -> Results:
    integ = INTEGRATORS[integrator](tol=tol)
    integ.error = None
    acts: dict[float, list[Event]] = {}
    for ev in events:
        for t in ev.times():
            acts.setdefault(float(t), []).append(ev)
    stops = sorted(acts)
    z = built.z0.copy()
    t = 0.0
    ts = [t]
    # rows to reserve: the fixed-step count (at most 256 MB ahead; the buffer grows)
    est = int(min(tf / max(ctl.h, 1e-9) / max(save_every, 1), 2**28 / (8 * z.size)))
    zs = _Rows(z, est + 4 * len(stops) + 8)
    log: list[str] = []
    segments = [(0, _snapshot(sysm))]
    status, message = "completed", ""
    delta_idx, names_sync, fixed_angles = _sync_indices(sysm)
    discrete = any(type(b.model).has_discrete() for b in sysm.blocks)
    lim = np.deg2rad(sync_limit_deg)
    check_sync = len(delta_idx) > 0 and len(delta_idx) + len(fixed_angles) > 1
    # the spread of the rotor angles with the fixed ones' extremes taken once (no delta: -inf)
    fa_max = float(fixed_angles.max()) if len(fixed_angles) else -np.inf
    fa_min = float(fixed_angles.min()) if len(fixed_angles) else np.inf
    # the compiled step (compile/stepper.py) when it applies; py_owns: the Python integrator
    # holds the Newton/LU state and the predictor (else the stepper does)
    stp = make_stepper(sysm, integ, ctl.adaptive, z) if sysm.evaluator is not None else None
    if stp is not None and check_sync:
        stp.sync = np.asarray(delta_idx, dtype=np.int64)
    py_owns = True
    wall = time.perf_counter()
    k_step = 0
    try:
        while t < tf - 1e-12:
            while stops and stops[0] <= t + 1e-12:
                if not py_owns:  # the Python integrator is reset below: give it the state
                    stp.push(integ)
                    py_owns = True
                te = stops.pop(0)
                for ev in acts[te]:
                    log.append(f"t={te:.4f}s: " + ev.apply(te, net))
                sysm.set_ybus(net.ybus())
                z = solve_algebraic(sysm, z, t)
                # discrete logic sees the post-event point at once (not a step later)
                acted = sysm.discrete_update(z, t) if discrete else []
                if acted:
                    log += [f"t={te:.4f}s: {line}" for line in acted]
                    z = solve_algebraic(sysm, z, t)
                integ.reset()
                ctl.after_event()
                if acted or any(ev.changes_parameters for ev in acts[te]):
                    segments.append((len(ts), _snapshot(sysm)))  # parameters change here
                if stp is not None:  # the network and parameters may have changed
                    stp.rebuild()
                ts.append(t)
                zs.append(z)
            t_next = min(t + ctl.h, tf)
            # land exactly on the next event (and on tf): a grid accumulated as t += h drifts by
            # roundoff, and an event met at 0.99999999999999 s would put the post-event sample
            # before t_on
            if stops and stops[0] < t_next + 1e-9 * max(1.0, abs(t_next)):
                t_next = stops[0]
            elif tf - t_next < 1e-9 * max(1.0, tf):
                t_next = tf
            if t_next - t < 1e-9 and t_next < tf:  # a sliver before an event
                t = t_next
                continue
            h_try = t_next - t
            code = -1
            if stp is not None:  # the compiled step (freeze, stages, pin test, clip, finite)
                if py_owns:
                    py_owns = not stp.pull(integ)
                    if py_owns:  # an LU the stepper cannot take over: the Python path
                        stp.flush(integ.counters)
                        stp = None
                if stp is not None:
                    code, z_new = stp.step(z, t, h_try)
                    if code == stepstatus.NONFINITE:
                        t = t_next
                        raise SimulationError(f"the solution became non-finite at t = {t:.6g} s")
                    if code != stepstatus.OK:  # given back, state unchanged: the Python way
                        stp.push(integ)
                        py_owns = True
            if code == stepstatus.OK:
                z = z_new
                t = t_next
                k_step += 1
            else:
                z_new, h_done = _attempt(integ, sysm, t, z, h_try, ctl)
                if ctl.adaptive and h_done == h_try and integ.error is not None:
                    en = ctl.error_norm(integ.error, z_new)
                    if en > 1.0 and h_try > 1e-6:
                        integ.counters.rejected += 1
                        ctl.h = h_try * max(0.2, 0.9 * en ** (-1.0 / 3.0))
                        integ.reset()
                        continue
                    ctl.update(en)
                z = z_new
                if sysm.clip_limits(z):
                    integ.forget_derivative()
                t = t_next
                k_step += 1
                if not np.isfinite(z).all():
                    raise SimulationError(f"the solution became non-finite at t = {t:.6g} s")
            acted = sysm.discrete_update(z, t) if discrete else []
            if discrete and not acted and stp is not None:
                stp.after_discrete()  # (parameters it changed in place without an action)
            if acted:  # a device switched mode: like an event (contract rule 11)
                ts.append(t)
                zs.append(z)
                log += [f"t={t:.4f}s: {line}" for line in acted]
                z = solve_algebraic(sysm, z, t)
                if not py_owns:
                    stp.push(integ)
                    py_owns = True
                integ.reset()
                ctl.after_event()
                if stp is not None:
                    stp.rebuild()
                segments.append((len(ts), _snapshot(sysm)))
                ts.append(t)
                zs.append(z)
            elif k_step % save_every == 0 or t >= tf - 1e-12:
                ts.append(t)
                zs.append(z)
            if check_sync:
                if code == stepstatus.OK and not acted:  # the extremes from the compiled step
                    aux = stp.aux
                    spread = max(float(aux[0]), fa_max) - min(float(aux[1]), fa_min)
                else:
                    d = z[delta_idx]
                    spread = max(d.max(), fa_max) - min(d.min(), fa_min)
                if spread > lim:  # a machine tripped since leaves the criterion
                    delta_idx, names_sync = _in_service(sysm, delta_idx, names_sync)
                    if stp is not None:
                        stp.sync = np.asarray(delta_idx, dtype=np.int64)
                    d = z[delta_idx]
                    spread = (max(d.max(), fa_max) - min(d.min(), fa_min)) if d.size else 0.0
                    if not d.size:  # every machine tripped: none is left to lose synchronism
                        check_sync = False
                if spread > lim:
                    ref = np.mean(fixed_angles) if len(fixed_angles) else np.mean(d)
                    worst = names_sync[int(np.argmax(np.abs(d - ref)))]
                    status = "loss_of_synchronism"
                    message = (f"loss of synchronism at t = {t:.4f} s: machine {worst} "
                               f"(rotor angle spread {np.rad2deg(spread):.1f} deg > "
                               f"{sync_limit_deg:.0f} deg)")
                    warnings.warn(message, LossOfSynchronism, stacklevel=2)
                    if ts[-1] != t:
                        ts.append(t)
                        zs.append(z)
                    break
            if progress is not None:
                progress(t)
    except SimulationError as exc:
        if stp is not None:
            stp.flush(integ.counters)
        status, message = "failed", str(exc)
        res = Results(np.array(ts), zs.array(), sysm, status, message, segments=segments)
        _ = res.names  # outputs are computed now, with this run's parameters
        exc.results = res  # type: ignore[attr-defined]
        raise
    if stp is not None:
        stp.flush(integ.counters)
    stats = integ.counters.as_dict()
    stats["wall_s"] = time.perf_counter() - wall
    stats["events"] = log
    # the output series are computed on first access, each segment with the parameters it
    # ran with (the snapshots), so a later run on the same system does not change them
    return Results(np.array(ts), zs.array(), sysm, status, message, stats, segments=segments)


class _Rows:
    """The saved points, copied into rows of one array as they come (``list.append(z.copy())``
    then ``np.array`` copied each point twice and allocated twice the trajectory's memory);
    the capacity doubles when the estimate (fixed steps) is exceeded."""

    def __init__(self, z: np.ndarray, cap: int):
        self._a = np.empty((max(cap, 2), z.size))
        self._n = 0
        self.append(z)

    def append(self, z: np.ndarray) -> None:
        if self._n == self._a.shape[0]:
            a = np.empty((2 * self._n, self._a.shape[1]))
            a[: self._n] = self._a
            self._a = a
        self._a[self._n] = z
        self._n += 1

    def array(self) -> np.ndarray:
        """The rows saved so far (``(n, nz)``; untouched rows of the buffer take no memory)."""
        return self._a[: self._n]


def _snapshot(sysm) -> list[dict[str, np.ndarray]]:
    """Copies of every model's parameters (outputs are evaluated with the values in force)."""
    return [{k: v.copy() for k, v in b.model.p.as_dict().items()} for b in sysm.blocks]


def _in_service(sysm, idx: np.ndarray, names: list[str]) -> tuple[np.ndarray, list[str]]:
    """The rotor-angle indices and names of the machines still in service (their family's
    ``trip`` parameter), so that a tripped machine is not reported as out of step."""
    keep = set()
    for b in sysm.blocks:
        fam = family_of(b.model)
        if fam.rotor_angle is None:
            continue
        on = np.asarray(getattr(b.model.p, fam.trip)) if fam.trip else np.ones(b.model.n)
        keep.update(int(g) for g, u in zip(b.gidx[b.pos[fam.rotor_angle]], on, strict=True)
                    if u > 0.5)
    sel = [k for k, g in enumerate(idx) if int(g) in keep]
    return idx[sel], [names[k] for k in sel]


def _sync_indices(sysm) -> tuple[np.ndarray, list[str], np.ndarray]:
    """Rotor-angle indices of the machines, and the fixed angles of the sources (from their
    families' declarations)."""
    idx, names, fixed = [], [], []
    for b in sysm.blocks:
        m = b.model
        fam = family_of(m)
        if fam.rotor_angle is not None:
            idx += list(b.gidx[b.pos[fam.rotor_angle]])
            names += list(m.names)
        elif fam.fixed_angle is not None:
            fixed += list(getattr(m.p, fam.fixed_angle))
    return np.array(idx, dtype=int), names, np.array(fixed)
