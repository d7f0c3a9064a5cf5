"""PNG plots of a sweep metric: a line over one parameter, a heatmap over two.

Figures are drawn on the Agg canvas directly (no pyplot, no global backend change).
``results`` may be a :class:`~vscdyn.analysis.sweep.runner.SweepResult`, a list of row
dicts, a pandas DataFrame, or the path of a ``results.csv`` (its ``spec.json`` gives the
parameter names).  Only rows with ``status == "ok"`` are plotted; missing cells of a
heatmap are left blank.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import SweepError
from ._io import STATUS_OK, read_csv_rows

__all__ = ["PlotResult", "plot_metric_line", "plot_metric_heatmap"]


@dataclass
class PlotResult:
    """The written file, the figure, and the plotted numbers."""

    path: Path
    figure: Any
    data: dict[str, NDArray[np.float64]]


def _rows(results: Any) -> tuple[list[dict[str, Any]], list[str] | None]:
    if hasattr(results, "rows") and hasattr(results, "parameters"):
        return list(results.rows), list(results.parameters)
    if isinstance(results, str | Path):
        path = Path(results)
        marker = path.parent / "spec.json"
        names = json.loads(marker.read_text())["parameters"] if marker.exists() else []
        rows = read_csv_rows(path, [])  # parameters parsed as numbers too
        return rows, names or None
    if hasattr(results, "to_dict") and hasattr(results, "columns"):
        return list(results.to_dict("records")), None
    if isinstance(results, Sequence):
        return [dict(r) for r in results], None
    raise SweepError(f"cannot plot results of type {type(results).__name__}.")


def _select(
    rows: list[dict[str, Any]], metric: str, where: Mapping[str, Any] | None
) -> list[dict[str, Any]]:
    if rows and not any(metric in r for r in rows):
        cols = sorted({k for r in rows for k in r})
        raise SweepError(f"metric {metric!r} is not in the results; columns: {', '.join(cols)}.")
    ok = [r for r in rows if r.get("status", STATUS_OK) == STATUS_OK]
    for k, v in (where or {}).items():
        ok = [r for r in ok if r.get(k) == v]
    if not ok:
        raise SweepError(f"no successful rows to plot for {metric!r} (filter where={where}).")
    return ok


def _value(r: Mapping[str, Any], key: str) -> float:
    v = r.get(key)
    return float(v) if isinstance(v, int | float) else math.nan


def _figure(figsize: tuple[float, float]) -> tuple[Any, Any]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=100)
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot(1, 1, 1)


def plot_metric_line(
    results: Any,
    parameter: str,
    metric: str,
    path: str | Path,
    *,
    group_by: Sequence[str] | None = None,
    where: Mapping[str, Any] | None = None,
    logx: bool = False,
    title: str | None = None,
) -> PlotResult:
    """``metric`` against ``parameter``, one line per combination of ``group_by`` values.

    By default ``group_by`` is every other swept parameter (known for a SweepResult or a
    results.csv with spec.json); ``where`` keeps only rows with the given values.
    """
    rows, names = _rows(results)
    ok = _select(rows, metric, where)
    if group_by is None:
        group_by = [n for n in (names or []) if n != parameter and n not in (where or {})]
    groups: dict[tuple[Any, ...], list[tuple[float, float]]] = {}
    for r in ok:
        if parameter not in r:
            raise SweepError(f"parameter {parameter!r} is not a column of the results.")
        groups.setdefault(tuple(r.get(g) for g in group_by), []).append(
            (float(r[parameter]), _value(r, metric))
        )
    fig, ax = _figure((6.4, 4.0))
    data: dict[str, NDArray[np.float64]] = {}
    for key, pts in groups.items():
        xs = [x for x, _ in pts]
        if len(set(xs)) != len(xs):
            raise SweepError(
                f"several rows share a value of {parameter!r}; add the other swept parameters "
                "to group_by or fix them with where={...}."
            )
        arr = np.array(sorted(pts))
        label = ", ".join(f"{g}={v}" for g, v in zip(group_by, key, strict=True)) or metric
        ax.plot(arr[:, 0], arr[:, 1], marker="o", label=label)
        data[label] = arr
    ax.set_xlabel(parameter)
    ax.set_ylabel(metric)
    if logx:
        ax.set_xscale("log")
    if len(groups) > 1:
        ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    ax.set_title(title or f"{metric} vs {parameter}")
    out = Path(path)
    fig.savefig(out, format="png")
    return PlotResult(out, fig, data)


def plot_metric_heatmap(
    results: Any,
    x: str,
    y: str,
    metric: str,
    path: str | Path,
    *,
    where: Mapping[str, Any] | None = None,
    annotate: bool | None = None,
    title: str | None = None,
) -> PlotResult:
    """Heatmap of ``metric`` over the grid of ``x`` (columns) and ``y`` (rows).

    Cells are placed by index (so log-spaced or uneven values display evenly) and
    labelled with the values; ``data["z"][i, j]`` is the metric at ``y[i]``, ``x[j]``.
    """
    rows, _ = _rows(results)
    ok = _select(rows, metric, where)
    xs = sorted({float(r[x]) for r in ok})
    ys = sorted({float(r[y]) for r in ok})
    z = np.full((len(ys), len(xs)), np.nan)
    seen = np.zeros(z.shape, dtype=bool)
    for r in ok:
        i, j = ys.index(float(r[y])), xs.index(float(r[x]))
        if seen[i, j]:
            raise SweepError(
                f"several rows at {x}={r[x]}, {y}={r[y]}: other parameters vary; fix them with "
                "where={name: value}."
            )
        seen[i, j] = True
        z[i, j] = _value(r, metric)
    fig, ax = _figure((6.4, 4.8))
    mesh = ax.pcolormesh(np.ma.masked_invalid(z), cmap="viridis", shading="flat")
    fig.colorbar(mesh, ax=ax, label=metric)
    ax.set_xticks(np.arange(len(xs)) + 0.5, [f"{v:.3g}" for v in xs], rotation=45)
    ax.set_yticks(np.arange(len(ys)) + 0.5, [f"{v:.3g}" for v in ys])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    if annotate if annotate is not None else z.size <= 100:
        for (i, j), v in np.ndenumerate(z):
            if math.isfinite(v):
                ax.text(
                    j + 0.5, i + 0.5, f"{v:.3g}", ha="center", va="center", fontsize=7, color="w"
                )
    ax.set_title(title or metric)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, format="png")
    return PlotResult(out, fig, {"x": np.array(xs), "y": np.array(ys), "z": z})
