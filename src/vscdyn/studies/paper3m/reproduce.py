"""The reproduction of the paper's 3-machine study: :func:`run_paper` (``vscdyn paper``).

For each scenario (:mod:`.scenarios`): build ``paper3m`` with its UPFC, simulate the bus-5 fault
for 20 s, write ``NAME.csv`` (every engine series, ``line.L4.p``/``line.L4.q`` in MW/Mvar, and
the UPFC's outputs), compute the swing metrics of G1 and G2 (docs/design/paper_case.md
"Metrics") and the electromechanical modes of the linearised (post-fault = pre-fault) system.
Then ``metrics.json``, the figures (``fig5.png`` ... ``fig9.png`` and the UPFC's) and
``report.md``. The scenarios run in parallel processes (one per core); the time step is checked
by re-running one scenario at half the step (``dt_check`` in ``metrics.json``).

The damping study's scenarios and every computation of its tuning (eigen sweeps, short fault
runs, mode residues) are jobs of the same worker pool, queued at once; each group of figures
is queued as jobs of the pool, one per file, as soon as the runs it shows are in
(:class:`_Figures`, :mod:`.figure_jobs`). Before the pool, this process loads the cached
kernels once for the workers it forks (:mod:`._warm`); on a first run after an install the
kernels the cache does not hold go to background compilers for later runs, and their models
run on the numpy path in this job. ``metrics.json`` records the kernel compilation the run
caused and the kernels it deferred (``compile``).
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
import time
from typing import Any

from vscdyn._gc import paused
from vscdyn._io import final_path
from vscdyn.compile import kernels
from vscdyn.errors import CaseError
from vscdyn.sim.results import atomic_write_text
from vscdyn.validate import check_run

from .damping import run_damping
from .damping_scenarios import DAMPING_SCENARIOS
from .figure_jobs import figure_jobs
from .figures import make_figures
from .metrics import clean, dt_check, reductions
from .report import write_report
from .robustness import run_robustness
from .runs import RunSpec, run_many
from .scenarios import SCENARIOS
from .settings import DT, INTEGRATOR, T_OFF, T_ON, TF, default_machines, paper_claims
from .tuning import tuning_entries, tuning_tasks

#: the runs the damping study's trace figures show, in their order
DAMPING_RUNS = ("no_upfc", "ef", *DAMPING_SCENARIOS)


class _Figures:
    """Queues each group of figures as jobs of the pool once its runs are in (called from
    :func:`.runs.run_many` as each job finishes; :mod:`.figure_jobs`): the paper's figures
    (``names`` at step ``dt``), the damping traces and, once every tuning job is done, the
    tuning figures. ``paper_written``: the paper's figures, once drawn."""

    def __init__(self, out: str, machines: str, dt: float, names: list[str], paper: bool,
                 damping: bool, n_tasks: int, values: dict):
        self.out, self.machines, self.dt = out, machines, dt
        self.names = names if paper else []
        self.damping = damping
        self.n_tasks = n_tasks
        self.values = values
        self.series: dict[str, Any] = {}
        self.queued: dict[str, list[str]] = {}  # group: its files
        self.drawn: set[str] = set()

    def add(self, key: Any, value: Any) -> list:
        if isinstance(key, tuple) and key[:1] == ("figure",):
            self.drawn.add(key[1])
            return []
        if isinstance(key, RunSpec) and key.dt == self.dt:
            self.series[key.name] = value["series"]
        have = self.series
        jobs: list = []
        if "paper" not in self.queued and self.names and all(n in have for n in self.names):
            jobs += self._queue("paper", {n: have[n] for n in self.names})
        if self.damping and "damping" not in self.queued and \
                all(n in have for n in DAMPING_RUNS):
            jobs += self._queue("damping", {n: have[n] for n in DAMPING_RUNS})
        if self.damping and "tuning" not in self.queued and len(self.values) == self.n_tasks:
            jobs += self._queue("tuning", tuning_entries(self.machines, self.values))
        return jobs

    def _queue(self, group: str, data: dict[str, Any]) -> list:
        jobs = figure_jobs(group, self.out, data)
        self.queued[group] = [k[1] for k, _ in jobs]
        return jobs

    def done(self, group: str) -> bool:
        return group in self.queued and all(f in self.drawn for f in self.queued[group])

    @property
    def paper_written(self) -> list[str] | None:
        return self.queued["paper"] if self.done("paper") else None


def run_paper(out_dir: str | os.PathLike = "paper_out", progress: bool = True, *,
              machines: str | None = None, dt: float = DT, tf: float = TF,
              scenarios: list[str] | None = None, workers: int | None = None,
              check_dt: bool = True, figures: bool = True, damping: bool = True,
              analysis: bool = False, timeline: list | None = None) -> dict[str, Any]:
    """Run the reproduction and write ``metrics.json``, ``NAME.csv``, figures, ``report.md``.

    ``machines``: ``"detailed"`` (default when available) or ``"classical"``; ``dt``: time
    step (s); ``check_dt``: also run ``ef`` at ``dt/2`` and report the metric differences;
    ``workers``: processes (default: the number of cores, at most the number of runs).
    ``damping``: also run the damping-control scenarios (in the same worker pool as the five;
    then :func:`.damping.run_damping` tunes the controllers, writes ``damping_metrics.json``
    and the figures, and appends its section to ``report.md``). ``analysis``: also run the
    robustness study (:func:`.robustness.run_robustness`: damping against the added
    resistance and the outer-loop gains, critical clearing times) and append its
    ``robustness.md`` to ``report.md``. With ``progress``, a line per finished run and a
    closing summary. Returns the metrics dictionary (as written to ``metrics.json``).
    ``timeline`` (for the benchmark) gets ``(label, pid, start, end)`` of each job and of
    this process's figures and reports (``time.time()``).
    """
    out = os.fspath(out_dir)
    os.makedirs(out, exist_ok=True)
    machines = machines or default_machines()
    names = list(scenarios or SCENARIOS)
    for n in names:
        if n not in SCENARIOS:
            raise CaseError(f"unknown scenario {n!r}; scenarios: {', '.join(SCENARIOS)}")
    check_run(tf, dt)  # finite, positive, dt <= tf, a bounded number of steps
    # the half-step run first (the longest), then the paper's scenarios, those of another
    # UPFC kernel variant than ``ef`` early (on an empty kernel cache the two workers then
    # compile different kernels at the same time), the plain network last; then the damping
    # scenarios and the tuning: the paper's figures are queued behind those
    early = {"pi": 0, "ef_base": 1}
    specs = [RunSpec(n, machines, dt, tf, out) for n in
             sorted(names, key=lambda n: (n == "no_upfc", early.get(n, 2)))]
    if damping:
        specs += [RunSpec(n, machines, dt, tf, out) for n in DAMPING_SCENARIOS]
    check_name = "ef" if "ef" in names else names[0]
    if check_dt:
        specs.insert(0, RunSpec(check_name, machines, dt / 2, tf, None,
                                label=f"half-step check, dt = {dt / 2 * 1e3:g} ms"))
    t0 = time.perf_counter()
    stats0 = dict(kernels.STATS)
    # the damping study's traces and tuning are drawn here only when its whole set is run
    full = damping and all(n in names for n in ("no_upfc", "ef"))
    tasks = tuning_tasks(machines) if full else []
    values: dict[Any, Any] = {}
    compiled: dict[str, float] = {}
    figs = _Figures(out, machines, dt, names, figures, full, len(tasks), values)
    # the kernels the cache holds loaded here once for the workers (forked from this process)
    # and those it does not hold handed to background compilers: this job runs their models
    # on the numpy path (the first run after an install; see _warm)
    bg = None
    deferred0 = set(kernels.DEFERRED)
    try:
        # one BLAS thread, as in the workers (this process runs the jobs itself with one)
        with _one_blas_thread():
            bg = _warm_up(machines, workers, len(specs) + len(tasks))
            done = run_many(specs, workers, progress, tasks=tasks, on_done=figs.add,
                            values=values, compiled=compiled, timeline=timeline)
        metrics = _finish(out, done, names, machines, dt, tf, check_dt, check_name, figures,
                          damping, analysis, workers, progress, figs, values, full,
                          _compile_entry(stats0, compiled, bg),
                          time.perf_counter() - t0, timeline)
    except BaseException:
        if bg is not None:  # interrupted or failed: nothing of the job outlives it
            bg.stop()
        raise
    finally:
        # the deferral holds for this job only: a later simulation in this process (a
        # notebook, a test session) compiles or loads those kernels as any other
        for k in set(kernels.DEFERRED) - deferred0:
            del kernels.DEFERRED[k]
    if bg is not None:
        bg.detach()
    if progress:
        print(summary(out, metrics, time.perf_counter() - t0), file=sys.stderr, flush=True)
    return metrics


def _warm_up(machines: str, workers: int | None, n_jobs: int) -> Any:
    """:func:`._warm.warm` in this process when the jobs run here or in processes forked from
    it (with deferral of the kernels not cached, unless switched off); its background
    compilers, or None."""
    from vscdyn.compile import background
    from vscdyn.jobs import default_workers, start_method

    from . import _warm

    inline = min(workers or default_workers(), n_jobs) <= 1
    if not (inline or start_method() == "fork"):
        return None  # the fork server warms up for its workers
    try:
        with paused():  # (long-lived objects only: see vscdyn._gc)
            return _warm.warm(machines, defer=background.enabled())
    except Exception:  # noqa: BLE001 - a warm-up only: the jobs do the work themselves
        return None


def _finish(out: str, done: dict, names: list[str], machines: str, dt: float, tf: float,
            check_dt: bool, check_name: str, figures: bool, damping: bool, analysis: bool,
            workers: int | None, progress: bool, figs: _Figures, values: dict, full: bool,
            compile_entry: dict[str, Any], wall: float, timeline: list | None
            ) -> dict[str, Any]:
    """``metrics.json``, the figures not drawn yet, ``report.md``, the damping and
    robustness studies' files, from the pool's results."""
    t_pool = time.time()
    results = {n: done[(n, dt)] for n in names}
    metrics: dict[str, Any] = {
        "case": "paper3m", "machines": machines,
        "settings": {"dt_s": dt, "tf_s": tf, "integrator": INTEGRATOR,
                     "fault": {"bus": "5", "t_on": T_ON, "t_off": T_OFF}},
        "scenarios": {n: {**r["metrics"], "status": r["status"], "message": r["message"],
                          "line_L4": r["line_L4"], "upfc": r["upfc"], "energy": r["energy"],
                          "stats": r["stats"]}
                      for n, r in results.items()},
        "eigen": {n: r["eig"] for n, r in results.items()},
        "reductions_pct": reductions({n: r["metrics"] for n, r in results.items()}),
        "paper": paper_claims(),
        "notes": {
            "null": "a non-finite value: settling_time_s null = never settled within its 2 % "
                    "band in the record (infinite); a reduction null = undefined",
            "units": "powers in MW, times in s; eigen real parts in 1/s; upfc w_err in pu s",
            "reductions_pct": "100 (no_upfc - scenario) / no_upfc; negative = worse",
        },
        "wall_s": wall,
        "compile": compile_entry,
    }
    if check_dt:
        metrics["dt_check"] = dt_check(done[(check_name, dt / 2)], done[(check_name, dt)], dt)
    metrics = clean(metrics)
    atomic_write_text(os.path.join(out, "metrics.json"),
                      lambda fh: fh.write(json.dumps(metrics, indent=2) + "\n"))
    if figures:
        metrics["figures"] = (figs.paper_written if figs.paper_written is not None else
                              make_figures(out, {n: r["series"] for n, r in results.items()}))
    write_report(out, metrics)
    if damping:
        have = {n: done[(n, dt)] for n in DAMPING_RUNS if (n, dt) in done}
        metrics["damping"] = run_damping(
            out, machines, dt=dt, tf=tf, workers=workers, runs=have,
            tuned=tuning_entries(machines, values) if full else None,
            drawn=figs.done("damping") and figs.done("tuning"))
    if analysis:
        metrics["robustness"] = run_robustness(out, machines=machines, workers=workers,
                                               progress=progress)
        rep = os.path.join(out, "report.md")
        with open(rep, encoding="utf-8") as fh:
            text = fh.read()
        with open(os.path.join(out, "robustness.md"), encoding="utf-8") as fh:
            section = fh.read()
        atomic_write_text(rep, lambda f: f.write(text.rstrip() + "\n\n" + section))
    if timeline is not None:
        timeline.append(("after the pool", os.getpid(), t_pool, time.time()))
    return metrics


def _one_blas_thread() -> contextlib.AbstractContextManager:
    """BLAS limited to one thread in this process for a ``with`` block (restored after it)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - a dependency; tolerate its absence
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def _compile_entry(before: dict[str, float], workers: dict[str, float], bg: Any = None
                   ) -> dict[str, Any]:
    """The kernels this run compiled and the time it took (seconds in the compiler and CPU
    seconds, added up over this process and the workers; zero once the kernel cache holds
    them), the CPU time of the jobs the worker processes ran, and the kernels left to the
    background compilers (their models ran on the numpy path in this job) with their
    process ids."""
    keys = ("compile_s", "compile_cpu_s", "compiled")
    tot = {k: kernels.STATS[k] - before[k] + workers.get(k, 0) for k in keys}
    return {"kernels_compiled": int(tot["compiled"]), "compile_s": float(tot["compile_s"]),
            "compile_cpu_s": float(tot["compile_cpu_s"]),
            "workers_job_cpu_s": float(workers.get("cpu_s", 0.0)),
            "kernels_deferred": bg.n_kernels if bg is not None else 0,
            "numpy_path_models": sorted({k.split(".")[0][len("vscdyn_vk_"):].rsplit("_", 1)[0]
                                         for k in kernels.DEFERRED}),
            "background_pids": bg.pids if bg is not None else []}


def summary(out: str, m: dict[str, Any], wall: float) -> str:
    """The closing lines of ``vscdyn paper``: where the report is, how many figures and CSVs,
    the headline numbers."""
    files = os.listdir(out)
    n_png = sum(f.endswith(".png") for f in files)
    n_csv = sum(f.endswith(".csv") for f in files)
    report = final_path(os.path.join(out, "report.md"))  # where it is once swapped in
    lines = [f"paper3m ({m['machines']} machines) done in {wall:.1f} s: "
             f"{report}, {n_png} figures, {n_csv} CSV files, "
             "metrics.json" + (", damping_metrics.json" if "damping" in m else "")]
    comp = m.get("compile") or {}
    if comp.get("kernels_compiled"):
        lines.append(f"  compiled {comp['kernels_compiled']} kernel(s) in "
                     f"{comp['compile_cpu_s']:.1f} CPU-s (cached for later runs)")
    if comp.get("kernels_deferred"):
        pids = comp.get("background_pids") or []
        lines.append(f"  {comp['kernels_deferred']} kernel(s) not in the cache: their models "
                     f"({', '.join(comp.get('numpy_path_models') or [])}) ran on the numpy "
                     f"path; compiling them for later runs in {len(pids)} low-priority "
                     f"background process(es) (pid {', '.join(map(str, pids))}), which exit "
                     "when done (VSCDYN_BACKGROUND_COMPILE=0: compile in the run instead)")
    goals = m["paper"]["first_negative_swing_reduction_pct"]
    for n, label in (("ef", "energy-function control"), ("ef_tef", "with damping control")):
        red = (m.get("damping", {}) if n == "ef_tef" else m).get("reductions_pct", {}).get(n)
        if not red:
            continue
        parts = []
        for g, goal in goals.items():
            r = red.get(g, {}).get("first_negative_swing")
            parts.append(f"{g} {'n/a' if r is None else format(r, '.1f')} % (paper {goal:.0f} %)")
        lines.append(f"  first negative swing reduction, {label} (`{n}`): " + ", ".join(parts))
    dtc = m.get("dt_check")
    if dtc:
        d = [dtc.get(g, {}).get("first_negative_swing_mw") for g in goals]
        lines.append("  half-step check (`" + dtc["scenario"] + "`): first negative swing "
                     "changes by " + ", ".join("n/a" if x is None else f"{x:.3g} MW" for x in d))
    return "\n".join(lines)
