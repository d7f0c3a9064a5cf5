"""The damping study's figures: the tuning sweeps and the scenarios' traces."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from vscdyn.plot import batch, style

from .figures import _save
from .settings import GENERATORS


def tuning_figure(tun: dict[str, Any], path: str) -> str:
    """Damping ratio of the G1 and G2 modes (eigenvalues) and the first negative swings of
    G1 and G2 (simulation) against the TEF gain; the chosen gain marked."""
    g = [e["gain"] for e in tun["eigen"]]
    shunt = tun.get("controller") == "TEFSH"
    xlabel = "K_v (1/s), TEF beside it" if shunt else "K_p (pu power per rad/s)"
    fig, axes = batch.figure(1, 2, figsize=(10, 3.8))
    ax = axes[0]
    for gen, st in (("G1", "o-"), ("G2", "s--")):
        ax[0].plot(g, [e["modes"][gen]["damping_ratio"] for e in tun["eigen"]], st,
                   label=f"{gen} mode")
    ax[0].set_xlabel(xlabel)
    ax[0].set_ylabel("damping ratio (eigenvalues)")
    if "swing" in tun:
        gs = [s["gain"] for s in tun["swing"]]
        for gen, st, c in (("G1", "o-", "C0"), ("G2", "s--", "C1")):
            ax[1].plot(gs, [s["first_negative_swing_mw"][gen] for s in tun["swing"]], st,
                       color=c, label=gen)
            if tun.get("no_upfc_swing"):
                ax[1].axhline(tun["no_upfc_swing"][gen], color=c, lw=0.8,
                              label=f"{gen} without UPFC")
    ax[1].set_xlabel(xlabel)
    ax[1].set_ylabel("first negative swing (MW)")
    for a in ax:
        a.axvline(tun["chosen"], color="k", lw=0.8, ls=":")
        a.grid(alpha=0.3)
        a.legend()
    fig.suptitle(f"{'TEFSH' if shunt else 'TEF'} tuning on paper3m ({tun['machines']} "
                 f"machines), chosen {'K_v' if shunt else 'K_p'} = {tun['chosen']:.3g}")
    style.fixed_layout(fig, top=0.45)
    _save(fig, path)
    batch.release(fig)
    return path


#: the damping study's figures of the tuning sweeps: (entry of the metrics, file)
TUNING_FIGURES = (("tuning", "fig_tuning.png"), ("tuning_shunt", "fig_tuning_shunt.png"))
#: the damping study's trace figures
TRACE_FIGURES = ("fig_damping_p.png", "fig_damping_energy.png")


def trace_figures(out: str, series: dict[str, dict[str, np.ndarray]]) -> None:
    """``fig_damping_p.png`` (G1 and G2 power) and ``fig_damping_energy.png`` (the system
    energy's state-function part) of the damping scenarios."""
    for fname in TRACE_FIGURES:
        trace_figure(out, fname, series)


def trace_figure(out: str, fname: str, series: dict[str, dict[str, np.ndarray]]) -> None:
    """One figure of :data:`TRACE_FIGURES` (see :func:`trace_figures`)."""
    if fname == "fig_damping_p.png":
        fig, axes = batch.figure(2, 1, figsize=(9, 6), sharex=True)
        ax = axes[:, 0]
        for n, s in series.items():
            for a, g in zip(ax, GENERATORS, strict=True):
                if f"gen.{g}.p" in s:
                    a.plot(s["t"], s[f"gen.{g}.p"], lw=0.9, label=n)
        for a, g in zip(ax, GENERATORS, strict=True):
            a.set_ylabel(f"{g} P (MW)")
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
        ax[1].set_xlabel("t (s)")
        style.fixed_layout(fig, top=0.15, hspace=0.2)
    else:
        fig, axes = batch.figure(1, 1, figsize=(9, 3.5))
        a = axes[0, 0]
        for n, s in series.items():
            if "system.w_state" in s:
                a.semilogy(s["t"], np.maximum(np.abs(s["system.w_state"]), 1e-6), lw=0.9,
                           label=n)
        if a.get_yscale() == "log":
            style.plain_log_labels(a.yaxis)
        a.set_xlabel("t (s)")
        a.set_ylabel("|W - W_path| (pu rad)")
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
        style.fixed_layout(fig, top=0.15)
    _save(fig, os.path.join(out, fname))
    batch.release(fig)
