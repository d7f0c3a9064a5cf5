"""The damping study of ``paper3m``: the damping scenarios (:mod:`.damping_scenarios`), their
tuning (:mod:`.tuning`) and their report (:mod:`.damping_report`), run by :func:`run_damping`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from typing import Any

from vscdyn.sim.results import atomic_write_text

from .damping_figures import TUNING_FIGURES, trace_figures, tuning_figure
from .damping_report import append_report
from .damping_scenarios import DAMPING_SCENARIOS
from .metrics import clean, reductions
from .runs import RunSpec, run_many
from .settings import DT, TF, default_machines
from .tuning import (
    POD_GAINS,
    eigen_sweep,
    mode_residues,
    pod_phase_design,
    tune_tef,
    tune_tefsh,
)


def draw_tuning_figures(out: str, entries: dict[str, Any]) -> None:
    """``fig_tuning.png`` and ``fig_tuning_shunt.png`` from the tuning entries."""
    for entry, fname in TUNING_FIGURES:
        tuning_figure(entries[entry], os.path.join(out, fname))


def run_damping(out_dir: str | os.PathLike, machines: str | None = None, *, dt: float = DT,
                tf: float = TF, workers: int | None = None, tuning: bool = True,
                names: Sequence[str] | None = None,
                runs: dict[str, dict[str, Any]] | None = None,
                tuned: dict[str, Any] | None = None, drawn: bool = False) -> dict[str, Any]:
    """Run ``no_upfc``, ``ef`` and the damping scenarios; write ``damping_metrics.json``,
    ``fig_damping_p.png``, ``fig_damping_energy.png``, (with ``tuning``) ``fig_tuning.png`` and
    ``fig_tuning_shunt.png``, and append the damping section to ``report.md`` (created if
    absent). ``runs``: results already computed (by :func:`.reproduce.run_paper`, which runs
    the damping scenarios in its own pool), by name; only the missing ones are run here.
    ``tuned``: the tuning's entries already computed (:func:`.tuning.tuning_entries`, from
    the same pool); ``drawn``: the figures are written already."""
    out = os.fspath(out_dir)
    os.makedirs(out, exist_ok=True)
    machines = machines or default_machines()
    names = list(names or ["no_upfc", "ef", *DAMPING_SCENARIOS])
    runs = {n: r for n, r in (runs or {}).items() if n in names}
    todo = [n for n in names if n not in runs]
    if todo:  # the reproduction's worker: same metrics, energy and series as in run_paper
        done = run_many([RunSpec(n, machines, dt, tf) for n in todo], workers, progress=False)
        runs.update({n: done[(n, dt)] for n in todo})
    runs = {n: runs[n] for n in names}
    m: dict[str, Any] = {"machines": machines, "dt_s": dt, "tf_s": tf,
                         "params": {k: {"controller": s.controller, "base": s.base, **s.params,
                                        **({"shunt": s.shunt} if s.shunt else {})}
                                    for k, s in DAMPING_SCENARIOS.items()},
                         "scenarios": {n: {**r["metrics"], "energy": r["energy"],
                                           "status": r["status"], "upfc": r["upfc"]}
                                       for n, r in runs.items()},
                         "eigen": {n: r["eig"] for n, r in runs.items()}}
    m["reductions_pct"] = reductions(m["scenarios"])
    if tuned is not None:
        m["mode_residues"] = tuned["mode_residues"]
        if tuning:
            m.update({k: tuned[k] for k in ("tuning", "tuning_shunt", "tuning_pod")})
    else:
        m["mode_residues"] = mode_residues(machines)
        if tuning:
            m["tuning"] = tune_tef(machines, workers=workers)
            m["tuning_shunt"] = tune_tefsh(machines, workers=workers)
            m["tuning_pod"] = {"design": pod_phase_design(machines),
                               "eigen": eigen_sweep(POD_GAINS, machines, controller="POD")}
    if not drawn:
        if tuning:
            draw_tuning_figures(out, m)
        trace_figures(out, {n: r["series"] for n, r in runs.items()})
    m = clean(m)
    atomic_write_text(os.path.join(out, "damping_metrics.json"),
                      lambda fh: fh.write(json.dumps(m, indent=2) + "\n"))
    append_report(out, m)
    return m
