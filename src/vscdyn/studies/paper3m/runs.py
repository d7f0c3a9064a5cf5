"""Running the study's scenarios: one scenario (:func:`run_scenario`), one job of the worker
pool (:func:`work`: CSV, metrics, modes, the series for the figures) and many of them in
parallel (:func:`run_many`, through :func:`vscdyn.jobs.run_jobs`), with the tuning's jobs
(:func:`.tuning.tuning_tasks`) in the same pool when given.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

import vscdyn
from vscdyn.analysis.energy import system_energy
from vscdyn.compile import kernels
from vscdyn.errors import SimulationError
from vscdyn.jobs import JobResult, run_jobs
from vscdyn.sim.build import Built
from vscdyn.sim.results import write_columns
from vscdyn.units import units

from .case import UPFC_LINE, UPFC_NAME
from .damping_scenarios import DAMPING_SCENARIOS, build_case_with, build_damping_scenario
from .metrics import (
    em_modes,
    energy_metrics,
    generator_metrics,
    scenario_series,
    upfc_summary,
)
from .scenarios import fault
from .settings import DT, T_OFF, TF, sim_options

UPFC_SERIES = ("i_dsh", "i_qsh", "i_ds", "i_qs", "vdc", "v_inj", "w", "dw", "w_err")
FIG_SERIES = ("gen.G1.p", "gen.G2.p", f"line.{UPFC_LINE}.p") + tuple(
    f"upfc.{UPFC_NAME}.{q}" for q in UPFC_SERIES + ("sat_vs",))


#: what the workers' fork server imports once for them (besides this module)
PRELOAD = ("vscdyn.studies.paper3m._preload",)


def build_any(name: str, machines: str) -> Built:
    """The built system of a scenario of :data:`.scenarios.SCENARIOS` or of the damping
    scenarios; the steady state of each solved once per process (the same numbers as
    :func:`.scenarios.build_scenario` solving it each time: the half-step check, the damping
    scenarios and the tuning's runs share those of ``ef``, ``pi`` and ``no_upfc``)."""
    if name in DAMPING_SCENARIOS:
        return build_damping_scenario(name, machines)
    return build_case_with(name, machines, None, {})


def run_scenario(name: str, machines: str, dt: float = DT, tf: float = TF,
                 progress: Callable[[float], None] | None = None
                 ) -> tuple[vscdyn.Results, Built]:
    """Build and simulate one scenario (of :data:`.scenarios.SCENARIOS` or of the damping
    scenarios) with the paper's fault; returns the results and the built system."""
    built = build_any(name, machines)
    res = vscdyn.simulate(built, tf, [fault()], dt=dt, progress=progress, **sim_options())
    return res, built


@dataclass(frozen=True)
class RunSpec:
    """One job: scenario ``name`` at step ``dt`` for ``tf`` s; its CSV into ``out`` (None:
    no CSV)."""

    name: str
    machines: str
    dt: float
    tf: float
    out: str | None = None
    label: str = ""


def write_csv(path: str, series: dict[str, np.ndarray], res: vscdyn.Results,
              spec: RunSpec) -> None:
    """The scenario's series as a results file (:func:`vscdyn.sim.results.write_columns`: the
    time exact, the series to 10 significant digits) with its sidecar ``NAME.json``: the unit
    of every column, the run (case, step, integrator, the fault and its log, status) and the
    scenario, so that ``vscdyn plot`` and :func:`vscdyn.read_results` read it as any
    ``vscdyn sim`` output."""
    cols = {n: np.asarray(v, dtype=float) for n, v in series.items()}
    meta = dict(res.metadata(), study="paper3m", scenario=spec.name, machines=spec.machines)
    write_columns(path, cols, {n: units(n) for n in cols}, meta)


def work(spec: RunSpec) -> dict[str, Any]:
    """One scenario, in a worker process: CSV, metrics, modes, series for the figures."""
    t0 = time.perf_counter()
    res, built = run_scenario(spec.name, spec.machines, spec.dt, spec.tf)
    wall = time.perf_counter() - t0
    series = scenario_series(res)
    energy = system_energy(res)
    series.update(energy.series())  # system.w_kin, w_pot, w, w_path, w_state
    if spec.out is not None:
        write_csv(os.path.join(spec.out, f"{spec.name}.csv"), series, res, spec)
    lp = series[f"line.{UPFC_LINE}.p"]
    t = series["t"]
    early = (t > T_OFF + 1e-9) & (t <= T_OFF + 4.0)
    late = t > T_OFF + 4.0
    line = {"p0_mw": float(lp[0]),
            "p_range_mw_first_4s_after_clearing": float(np.ptp(lp[early])) if early.any()
            else None,
            "p_range_mw_later": float(np.ptp(lp[late])) if late.any() else None}
    stats = {k: v for k, v in res.stats.items() if k != "events"}
    stats["wall_s"] = wall
    fig = {k: series[k] for k in ("t", "system.w_state") + FIG_SERIES if k in series}
    return {"name": spec.name, "status": res.status, "message": res.message,
            "metrics": generator_metrics(res), "eig": em_modes(built), "line_L4": line,
            "upfc": upfc_summary(res), "energy": energy_metrics(res, energy=energy),
            "stats": stats, "series": fig}


def job(arg: tuple[str, tuple]) -> tuple[Any, dict[str, float]]:
    """One job of :func:`run_many` in a worker: ``("run", (spec,))`` (:func:`work`), a figure
    ``("figure", args)`` (:func:`.figure_jobs.draw`) or a tuning job ``(kind, args)``
    (:func:`.tuning.run_task`); returns its value and the kernel
    compilation it caused in this process (``compile_s``, ``compile_cpu_s``, ``compiled``), its
    CPU time (``cpu_s``) and the ``pid``."""
    kind, args = arg
    before = dict(kernels.STATS)
    start, c0 = time.time(), time.process_time()
    if kind == "run":
        value = work(*args)
    elif kind == "figure":
        from .figure_jobs import draw

        value = draw(*args)
    else:
        from .tuning import run_task

        value = run_task(kind, args)
    comp = {k: kernels.STATS[k] - before[k] for k in ("compile_s", "compile_cpu_s", "compiled")}
    return value, {**comp, "cpu_s": time.process_time() - c0, "pid": os.getpid(),
                   "span": (start, time.time())}


def _is_figure(key: Any) -> bool:
    return isinstance(key, tuple) and len(key) == 2 and key[0] == "figure"


def _label(key: Any) -> str:
    if isinstance(key, RunSpec):
        return f"run {key.name}" + (" dt/2" if key.label else "")
    return " ".join(map(str, key))


def run_many(specs: list[RunSpec], workers: int | None = None, progress: bool = True,
             tasks: list[tuple[Any, tuple[str, tuple]]] = (),
             on_done: Callable[[Any, Any], Any] | None = None,
             values: dict[Any, Any] | None = None,
             compiled: dict[str, float] | None = None,
             timeline: list[tuple[str, int, float, float]] | None = None
             ) -> dict[tuple[str, float], dict[str, Any]]:
    """Run ``specs`` in worker processes; results by ``(name, dt)``. With ``progress`` one
    line per finished run (its label, status, wall time and steps). A run that raises stops
    the study with its one-line error. ``tasks``: further jobs ``(key, (kind, args))`` of
    :func:`.tuning.run_task` in the same pool after the runs, their values into ``values`` by
    key. ``on_done(key, value)`` is called in this process as each job finishes (a spec is
    the key of a run) and may return further jobs (figures: :func:`.figure_jobs.figure_jobs`,
    keys ``("figure", file)``), run in the same pool; ``compiled`` adds up the kernel
    compilation and the CPU time of the jobs run by worker processes (not those run in this
    one); ``timeline`` gets each job's
    ``(label, pid, start, end)`` (``time.time()`` in the process that ran it)."""
    t0 = time.perf_counter()
    done: dict[tuple[str, float], dict[str, Any]] = {}

    def finished(r: JobResult) -> None:
        if r.error is not None:
            return
        v, comp = r.value
        span, pid = comp.pop("span"), comp.pop("pid")
        if timeline is not None:
            timeline.append((_label(r.key), pid, *span))
        if compiled is not None and pid != os.getpid():  # a worker's
            for k, x in comp.items():
                compiled[k] = compiled.get(k, 0) + x
        if isinstance(r.key, RunSpec):
            spec = r.key
            done[(spec.name, spec.dt)] = v
            if progress:
                name = spec.name + (f" ({spec.label})" if spec.label else "")
                print(f"[{time.perf_counter() - t0:6.1f} s] {name}: {v['status']} in "
                      f"{v['stats']['wall_s']:.1f} s ({v['stats'].get('steps', '?')} steps)",
                      file=sys.stderr, flush=True)
        elif values is not None and not _is_figure(r.key):
            values[r.key] = v
        if on_done is not None:
            return on_done(r.key, v)
        return None

    items = [(s, ("run", (s,))) for s in specs] + list(tasks)
    # every job queued at once: the workers never wait for this process (it draws figures
    # in on_done meanwhile)
    for r in run_jobs(job, items, workers=workers, on_result=finished,
                      max_in_flight=len(items), preload=PRELOAD):
        if r.error is None:
            continue
        if isinstance(r.key, RunSpec):
            raise SimulationError(f"scenario {r.key.name} (dt = {r.key.dt:g} s): {r.error}")
        if _is_figure(r.key):
            raise SimulationError(f"figure {r.key[1]}: {r.error}")
        raise SimulationError(f"tuning job {' '.join(map(str, r.key))}: {r.error}")
    return done
