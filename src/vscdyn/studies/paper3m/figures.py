"""The reproduction's figures, from the scenarios' series (never from solver internals).

``fig5``: G1 active power, ``no_upfc`` vs ``ef``; ``fig6``: G2, same; ``fig7``: L4 active power,
same; ``fig8``/``fig9``: G1/G2, ``no_upfc`` vs ``r0`` (the paper's figures 5-9), and the UPFC's
DC voltage, series injection, currents and energy function for ``ef``, ``ef_base``, ``r0``,
``pi`` (``fig_upfc_*.png``). Drawn with :mod:`vscdyn.plot` (one style, units from
:mod:`vscdyn.units`); the reference run without the UPFC is dashed and drawn beneath, the
controlled runs in distinct line styles so that coinciding curves stay visible; a figure with
several panels has one legend.
"""

from __future__ import annotations

import os

import numpy as np

from vscdyn.plot import batch, plot_compare, style
from vscdyn.units import axis_label

from .case import UPFC_NAME

U = f"upfc.{UPFC_NAME}."
LABELS = {"no_upfc": "without UPFC", "ef": "UPFC, energy function (E4 branch)",
          "ef_base": "UPFC, energy function (E4 base)", "r0": "UPFC, r = 0 (PI loops only)",
          "pi": "UPFC, conventional PI"}
#: line styles of the controlled runs (coinciding curves stay visible)
STYLES = {"ef": "-", "ef_base": (0, (5, 2)), "r0": "-.", "pi": ":"}


def _save(fig, path: str) -> None:
    """Write a figure as it is laid out (:func:`vscdyn.plot.style.fixed_layout`; the other
    paper figures use this)."""
    style.save(fig, path, tight=False)


def _compare(ax, series: dict[str, dict[str, np.ndarray]], key: str, names: tuple[str, ...],
             ylabel: str | None = None, legend: bool = True) -> int:
    runs = {n: series[n] for n in names if n in series}
    n = plot_compare(ax, runs, key, LABELS, reference="no_upfc")
    for line, name in zip(ax.get_lines()[-n:] if n else [],
                          [m for m in runs if key in runs[m]], strict=True):
        if name in STYLES:
            line.set_linestyle(STYLES[name])
    style.finish(ax, xlabel=None, ylabel=ylabel or axis_label([key]), legend=legend)
    return n


#: the paper's figures: (file, series, runs compared, y label, title)
PAPER_FIGURES = (
    ("fig5.png", "gen.G1.p", ("no_upfc", "ef"), "G1 active power (MW)",
     "Fig. 5: G1 active power, with and without the UPFC (added dissipation)"),
    ("fig6.png", "gen.G2.p", ("no_upfc", "ef"), "G2 active power (MW)",
     "Fig. 6: G2 active power, with and without the UPFC (added dissipation)"),
    ("fig7.png", "line.L4.p", ("no_upfc", "ef"), "L4 active power (MW)",
     "Fig. 7: active power of line L4"),
    ("fig8.png", "gen.G1.p", ("no_upfc", "r0"), "G1 active power (MW)",
     "Fig. 8: G1 active power, with and without the UPFC (no added dissipation)"),
    ("fig9.png", "gen.G2.p", ("no_upfc", "r0"), "G2 active power (MW)",
     "Fig. 9: G2 active power, with and without the UPFC (no added dissipation)"),
)
#: the UPFC's figures of the controlled runs: (file, quantities, what)
UPFC_FIGURES = (
    ("fig_upfc_vdc.png", ("vdc",), "DC voltage"),
    ("fig_upfc_injection.png", ("v_inj",), "series injection |V_dc u_s|"),
    ("fig_upfc_currents.png", ("i_dsh", "i_qsh", "i_ds", "i_qs"),
     "converter currents (shunt d, q; series d, q)"),
    ("fig_upfc_energy.png", ("w", "w_err"), "energy function W and error energy"),
)
#: the runs the UPFC's figures show, in their order
UPFC_RUNS = ("ef", "ef_base", "r0", "pi")


def figure_runs(series: dict[str, dict[str, np.ndarray]]) -> list[tuple[str, tuple[str, ...]]]:
    """The figures :func:`make_figures` writes for the runs of ``series``, in its order, each
    with the runs it shows."""
    out = [(fname, names) for fname, _k, names, _y, _t in PAPER_FIGURES
           if all(n in series for n in names)]  # a comparison needs both of its scenarios
    upfc_names = tuple(n for n in UPFC_RUNS if n in series)
    if upfc_names:
        out += [(fname, upfc_names) for fname, _q, _w in UPFC_FIGURES]
    return out


def draw_figure(out_dir: str, fname: str, series: dict[str, dict[str, np.ndarray]]) -> None:
    """Write one figure of :func:`figure_runs` from the series of the runs it shows."""
    paper = {f[0]: f for f in PAPER_FIGURES}
    if fname in paper:
        _f, key, names, ylabel, title = paper[fname]
        fig, axes = batch.figure(1)
        ax = axes[0, 0]
        _compare(ax, series, key, names, ylabel)
        style.finish(ax, xlabel="time (s)", title=title, legend=False)
    else:
        keys, what = next((q, w) for f, q, w in UPFC_FIGURES if f == fname)
        upfc_names = tuple(n for n in UPFC_RUNS if n in series)
        fig, axes = batch.figure(len(keys))
        for k, (ax, q) in enumerate(zip(axes[:, 0], keys, strict=True)):
            _compare(ax, series, U + q, upfc_names, f"{q} ({axis_label([U + q]).split('(')[-1]}",
                     legend=k == 0)
            if q == "w_err":
                ax.set_yscale("symlog", linthresh=1e-6)
                style.plain_log_labels(ax.yaxis)
        axes[-1, 0].set_xlabel("time (s)")
        axes[0, 0].set_title(f"UPFC {UPFC_NAME}: {what}", fontsize=style.TITLE_FONTSIZE)
    style.fixed_layout(fig)
    _save(fig, os.path.join(out_dir, fname))
    batch.release(fig)


def make_figures(out_dir: str, series: dict[str, dict[str, np.ndarray]]) -> list[str]:
    """Write the figures; returns their file names."""
    written: list[str] = []
    for fname, names in figure_runs(series):
        draw_figure(out_dir, fname, {n: series[n] for n in names if n in series})
        written.append(fname)
    return written
