"""The inverter study's report: ``report.md``, ``metrics.json``, one CSV per control, figures."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .controls import CONTROLS, INNER, OUTER
from .settings import GRID_FAULT, SCR_GRID, T_FAULT


def _fmt(x: Any, nd: int = 2) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{x:.{nd}f}" if isinstance(x, float) else str(x)


def _scr(d: dict[str, Any]) -> str:
    if d["scr_min"] is None:
        return f"none (>{SCR_GRID[-1]:g})"
    s = f"{d['scr_min']:.2f}"
    if d.get("scr_fail_below") is None:
        return f"<= {s} (the lowest tried)"
    return s + (f" ({d['note']})" if d.get("note") else "")


def _csv(path: Path, series: dict[str, np.ndarray], control: str) -> None:
    """One control's ride-through series as a results file with its sidecar (``.json``:
    the unit of every column, the study, the control and the fault), written atomically."""
    from vscdyn._version import __version__
    from vscdyn.sim.results import write_columns
    from vscdyn.units import units

    cols = {n: np.asarray(v, dtype=float) for n, v in series.items()}
    meta = {"vscdyn_version": __version__, "study": "ibr", "control": control,
            "fault": {"bus": "8", "t_on": T_FAULT[0], "t_off": T_FAULT[1]}}
    write_columns(path, cols, {n: units(n) for n in cols}, meta)


def _figures(out: Path, results: dict[str, dict[str, Any]]) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for name, r in results.items():
        s = r["series"]
        style = "-" if CONTROLS[name].inner == "ef" else "--"
        axes[0].plot(s["t"], s["ibr.4_1.p"], style, label=name)
        axes[1].plot(s["t"], s["ibr.4_1.i"], style, label=name)
        axes[2].plot(s["t"], s["bus.4.v"], style, label=name)
    axes[1].axhline(1.2, color="k", lw=0.8, ls=":", label="rating")
    for ax, lab in zip(axes, ("plant P (MW)", "plant current |i| (pu on 900 MVA)",
                              "bus 4 voltage (pu)"), strict=True):
        ax.set_ylabel(lab)
        ax.axvspan(*T_FAULT, color="0.9")
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=3, fontsize=8)
    axes[2].set_xlabel("time (s)")
    axes[2].set_xlim(0.0, 5.0)
    axes[0].set_title("Kundur two-area, G4 replaced by an inverter plant: 0.1-s fault at bus 8")
    fig.tight_layout()
    fig.savefig(out / "fig_frt.png", dpi=110)
    plt.close(fig)
    files.append("fig_frt.png")

    fig, ax = plt.subplots(figsize=(8, 4))
    names = list(results)
    x = np.arange(len(names))
    for off, key, lab in ((-0.2, "scr_small_signal", "small-signal stable"),
                          (0.2, "scr_fault", "survives a terminal fault")):
        vals = [results[n][key]["scr_min"] or np.nan for n in names]
        ax.bar(x + off, vals, 0.4, label=lab)
    ax.set_xticks(x, names)
    ax.set_ylabel("lowest SCR that holds")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, axis="y")
    ax.legend()
    ax.set_title("Weakest grid each control holds (lower is better)")
    fig.tight_layout()
    fig.savefig(out / "fig_scr.png", dpi=110)
    plt.close(fig)
    files.append("fig_scr.png")
    return files


def _wins(results: dict[str, dict[str, Any]]) -> list[str]:
    """Who is ahead on what, from the numbers."""
    lines = []

    def best(key, f, low=True, what=""):
        vals = {n: f(r) for n, r in results.items() if f(r) is not None}
        if not vals:
            return
        b = (min if low else max)(vals, key=vals.get)
        lines.append(f"- {what}: **{b}** ({_fmt(vals[b])}; range "
                     f"{_fmt(min(vals.values()))} to {_fmt(max(vals.values()))})")

    best("ss", lambda r: r["scr_small_signal"]["scr_min"], True,
         "weakest grid, small-signal (SCR)")
    best("fault", lambda r: r["scr_fault"]["scr_min"], True,
         "weakest grid that survives a terminal fault (SCR)")
    best("rec", lambda r: r["frt"]["recovery_time_s"], True,
         "fastest power recovery after the bus-8 fault (s)")
    best("peak", lambda r: r["frt"]["i_max_pu"], True, "lowest peak current in that fault (pu)")
    best("vmin", lambda r: r["frt"]["v_min_post_pu"], False,
         "highest bus-4 voltage in the second after clearing (pu)")
    best("damp", lambda r: r["frt"]["min_em_damping"], False,
         "best-damped electromechanical mode of the two-area system (damping ratio)")
    for outer in OUTER:
        pi, ef = results.get(f"{outer}_pi"), results.get(f"{outer}_ef")
        if pi and ef:
            a, b = ef["scr_small_signal"]["scr_min"], pi["scr_small_signal"]["scr_min"]
            if a is not None and b is not None and abs(a - b) > 0.05 * max(a, b):
                lines.append(f"- {outer}: the {'energy-function' if a < b else 'PI'} inner "
                             f"loop holds a weaker grid (SCR {_fmt(min(a, b))} against "
                             f"{_fmt(max(a, b))})")
            elif a is not None and b is not None:
                lines.append(f"- {outer}: the inner loop hardly changes the small-signal SCR "
                             f"limit ({_fmt(a)} with the energy function, {_fmt(b)} with PI)")
    return lines


def write_report(out: Path, results: dict[str, dict[str, Any]], wall_s: float
                 ) -> dict[str, Any]:
    for name, r in results.items():
        _csv(out / f"frt_{name}.csv", r["series"], name)
    figs = _figures(out, results)
    metrics = {
        "controls": {n: {k: v for k, v in r.items() if k != "series"}
                     for n, r in results.items()},
        "settings": {"frt_fault": {"bus": "8", "t_on": T_FAULT[0], "t_off": T_FAULT[1]},
                     "grid_fault": {"bus": "terminal", "t_on": GRID_FAULT[0],
                                    "t_off": GRID_FAULT[1]},
                     "scr_grid": list(SCR_GRID), "inner_loops": INNER},
        "wall_s": wall_s,
    }
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, default=float))
    rows = ["| control | FRT status | peak current (pu, rating 1.2) | recovery (s) | "
            "V bus 4, min / 1 s after clearing (pu) | SCR limit, small-signal | "
            "SCR limit, terminal fault |", "|---|---|---|---|---|---|---|"]
    for n, r in results.items():
        f = r["frt"]
        rows.append(f"| {n} | {f['status']} | {_fmt(f['i_max_pu'], 3)} | "
                    f"{_fmt(f['recovery_time_s'])} | {_fmt(f['v_min_post_pu'], 3)} / "
                    f"{_fmt(f['v_post_1s_pu'], 3)} | {_scr(r['scr_small_signal'])} | "
                    f"{_scr(r['scr_fault'])} |")
    text = "\n".join([
        "# Inverter study: grid-following and grid-forming control, PI or energy function",
        "",
        "Controls (`vscdyn.models.converters`: VSCGFL, VSCDROOP, VSCVSM on the averaged VSC "
        "with its current dynamics, DC link and modulation limit), each with the cascaded PI "
        "or the energy-function inner loop (eq. 15):",
        "",
        *[f"- `{n}`: {c.title}" for n, c in CONTROLS.items() if n in results],
        "",
        "**Ride-through**: Kundur's two-area system with G4 replaced by an inverter plant of "
        f"the same rating (900 MVA, 700 MW), a bolted fault at bus 8 from {T_FAULT[0]:g} to "
        f"{T_FAULT[1]:g} s. Recovery: the time after clearing until the plant's power stays "
        "within 5 % of its pre-fault value. **Weakest grid**: the inverter (100 MVA, 90 MW) on "
        "an infinite bus through Z = (0.1 + j)/SCR pu; the lowest SCR at which it is small-"
        "signal stable (eigenvalues), and at which it survives a bolted fault at its terminal "
        f"({GRID_FAULT[1] - GRID_FAULT[0]:g} s) and returns to its operating point within its "
        "current rating (simulation). SCR points tried: "
        + ", ".join(f"{s:g}" for s in SCR_GRID) + ", then a bisection. At 90 MW the static "
        "transfer limit of that grid is near SCR 0.9 (below it there is no operating point).",
        "",
        *rows,
        "",
        "## Who is ahead on what",
        "",
        *_wins(results),
        "",
        "Figures: " + ", ".join(f"`{f}`" for f in figs) + f". Run time {wall_s:.0f} s.",
        "",
    ])
    (out / "report.md").write_text(text)
    return metrics
