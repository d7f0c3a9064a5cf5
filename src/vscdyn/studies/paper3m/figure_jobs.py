"""The job's figures as jobs of its worker pool: :func:`figure_jobs` makes one job per figure
file from the results it shows, :func:`draw` (in a worker, through :func:`.runs.job`) writes
it. The drawing is that of :mod:`.figures` and :mod:`.damping_figures`; only where it runs
changes (the workers draw while the others compute, and the last figures of the job are
drawn two at a time instead of one after the other in the process that waits for them).
"""

from __future__ import annotations

import os
from typing import Any

from .damping_figures import TRACE_FIGURES, TUNING_FIGURES, trace_figure, tuning_figure
from .figures import draw_figure, figure_runs

#: the groups of figures: the paper's (from the five scenarios), the damping study's traces,
#: its tuning sweeps
GROUPS = ("paper", "damping", "tuning")


def figure_jobs(group: str, out: str, data: dict[str, Any]
                ) -> list[tuple[tuple[str, str], tuple[str, tuple]]]:
    """The jobs ``(("figure", file), ("figure", args))`` of a group of figures: ``data`` is
    the series by run (``paper``, ``damping``) or the tuning's entries (``tuning``); each job
    gets only what its figure shows."""
    if group == "paper":
        items = [(f, {n: data[n] for n in names}) for f, names in figure_runs(data)]
    elif group == "damping":
        items = [(f, data) for f in TRACE_FIGURES]
    else:
        items = [(f, data[entry]) for entry, f in TUNING_FIGURES]
    return [(("figure", f), ("figure", (group, out, f, d))) for f, d in items]


def draw(group: str, out: str, fname: str, data: Any) -> str:
    """Write one figure of :func:`figure_jobs`; returns its file name."""
    if group == "paper":
        draw_figure(out, fname, data)
    elif group == "damping":
        trace_figure(out, fname, data)
    elif group == "tuning":
        tuning_figure(data, os.path.join(out, fname))
    else:
        raise ValueError(f"unknown group of figures {group!r}; groups: {', '.join(GROUPS)}")
    return fname
