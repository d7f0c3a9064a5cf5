"""Reused figures (vscdyn.plot.batch) write the same files as new ones, in either order.

The reference is the figure drawn on a new Figure (the pool emptied before it): a reused
figure must leave nothing of the figure drawn on it before (lines, legend, titles, labels,
scales, limits, colour cycle, grid, the figure's title).
"""

from __future__ import annotations

import numpy as np
import pytest

from vscdyn.plot import batch, style
from vscdyn.studies.paper3m import figures
from vscdyn.studies.paper3m.damping_figures import trace_figure, tuning_figure


def _series() -> dict[str, dict[str, np.ndarray]]:
    t = np.linspace(0.0, 20.0, 401)
    u = figures.U
    out = {}
    for k, name in enumerate(("no_upfc", "ef", "ef_base", "r0", "pi")):
        s = {"t": t, "gen.G1.p": 700 + 50 * np.exp(-t / (3 + k)) * np.sin(4 * t),
             "gen.G2.p": 650 - 3e3 * k * np.exp(-t) * np.cos(3 * t), "line.L4.p": 2 * t - k}
        if name != "no_upfc":
            s.update({u + q: (k + j) * np.exp(-t / 4) * np.cos((j + 1) * t)
                      for j, q in enumerate(("vdc", "v_inj", "i_dsh", "i_qsh", "i_ds", "i_qs",
                                             "w", "w_err"))})
        out[name] = s
    return out


def _draw(tmp_path, tag, draw_one, names):
    """The files of ``draw_one(dir, name)`` for ``names`` in that order, as bytes."""
    d = tmp_path / tag
    d.mkdir()
    for n in names:
        draw_one(str(d), n)
    return {n: (d / n).read_bytes() for n in names}


def _fresh(tmp_path, tag, draw_one, names):
    out = {}
    for n in names:
        batch.clear()
        out.update(_draw(tmp_path, f"{tag}_{n}", draw_one, [n]))
    return out


def _check_orders(tmp_path, draw_one, names):
    fresh = _fresh(tmp_path, "fresh", draw_one, names)
    assert len(set(fresh.values())) == len(names)  # the figures differ from each other
    for k, order in enumerate((names, names[::-1], names + names)):
        batch.clear()
        before = batch.made
        got = _draw(tmp_path, f"order{k}", draw_one, list(dict.fromkeys(order)))
        if k == 2:  # drawn again on the figures kept from the first pass
            got = _draw(tmp_path, "order2b", draw_one, names)
        assert batch.made - before <= 1 if k < 2 else batch.made - before == 1  # reused
        for n in names:
            assert got[n] == fresh[n], (order, n)


def test_paper_figures_reused_in_either_order(tmp_path):
    series = _series()
    names = ["fig5.png", "fig_upfc_vdc.png", "fig8.png"]  # one layout: fig5's one panel
    _check_orders(tmp_path, lambda d, n: figures.draw_figure(d, n, series), names)


def test_figures_of_other_sizes_reused_in_either_order(tmp_path):
    """Figures of the same panels at other sizes: the paper's energy figure (two panels,
    symlog) and the damping study's powers; a one-panel figure and the damping study's
    energy (log)."""
    series = _series()
    for s in series.values():
        s["system.w_state"] = 1e-3 + np.abs(s["gen.G1.p"] - 700) / 10

    def draw_one(d, n):
        if n.startswith("fig_damping"):
            trace_figure(d, n, series)
        else:
            figures.draw_figure(d, n, {k: v for k, v in series.items() if k != "no_upfc"}
                                if n.startswith("fig_upfc") else series)

    for k, names in enumerate((["fig_upfc_energy.png", "fig_damping_p.png"],
                               ["fig_damping_energy.png", "fig7.png"])):
        (tmp_path / str(k)).mkdir()
        _check_orders(tmp_path / str(k), draw_one, names)


def test_tuning_figures_reused_in_either_order(tmp_path):
    def tun(shunt, scale):
        return {"eigen": [{"gain": g, "modes": {"G1": {"damping_ratio": 0.1 * g * scale},
                                                "G2": {"damping_ratio": -0.02 * g}}}
                          for g in (0, 1, 2, 4)],
                "swing": [{"gain": g, "first_negative_swing_mw": {"G1": 160.0 - 5 * g * scale,
                                                                   "G2": 80.0 + g}}
                          for g in (0, 1, 2, 4)],
                "no_upfc_swing": {"G1": 160.5, "G2": 89.0}, "chosen": 2.0 * scale,
                "machines": "detailed", **({"controller": "TEFSH"} if shunt else {})}

    data = {"a.png": tun(False, 1.0), "b.png": tun(True, 3.0)}
    _check_orders(tmp_path, lambda d, n: tuning_figure(data[n], f"{d}/{n}"), list(data))


@pytest.mark.parametrize("first_log", [True, False])
def test_scale_title_legend_do_not_leak(tmp_path, first_log):
    """A symlog panel with a legend, titles and a figure title, then a plain one on the same
    figure (and the other way round): each as on a new figure."""
    t = np.linspace(0, 1, 50)

    def draw_one(d, n):
        fig, axes = batch.figure(2, 1)
        a, b = axes[:, 0]
        if n == "log.png":
            a.plot(t, 1e-3 * np.exp(-9 * t), label="decay")
            a.set_yscale("symlog", linthresh=1e-6)
            style.plain_log_labels(a.yaxis)
            a.set_title("left", loc="left")
            a.legend()
            b.plot(t, -t)
            b.set_xlim(-5, 5)
            b.grid(True, alpha=0.3)
            fig.suptitle("suptitle")
        else:
            a.plot(t, t ** 2)
            b.plot(t, t)
            b.set_ylabel("y")
        style.save(fig, f"{d}/{n}", tight=False)
        batch.release(fig)

    names = ["log.png", "lin.png"] if first_log else ["lin.png", "log.png"]
    _check_orders(tmp_path, draw_one, names)


def test_a_kept_figure_that_cannot_be_emptied_is_replaced(monkeypatch):
    """With matplotlib internals the reset relies on missing (another version), the next
    figure of the layout is a new one, not an error."""
    from vscdyn.plot import batch

    batch.clear()
    fig, _ = batch.figure(1)
    batch.release(fig)

    def broken(*_a):
        raise AttributeError("no _children here")

    monkeypatch.setattr(batch, "_reset", broken)
    made = batch.made
    fig2, axes = batch.figure(1)
    assert fig2 is not fig and batch.made == made + 1 and axes.shape == (1, 1)
    batch.clear()
