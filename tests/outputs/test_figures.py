"""Figures: inspected as matplotlib objects (axes, labels, units, lines, event markers)."""

from __future__ import annotations

import numpy as np
import pytest

import vscdyn
import vscdyn.plot
from vscdyn.analysis.sweep.plots import plot_metric_heatmap, plot_metric_line


def _data_lines(ax):
    return [ln for ln in ax.get_lines() if ln.get_gid() != "event"]


def test_series_plot_labels_units_events(kundur_fault):
    _, res = kundur_fault
    fig = res.plot("gen.*.omega", "bus.8.v", "bus.7.v")
    assert len(fig.axes) == 2  # speed and voltage: one panel per quantity
    ax_w, ax_v = fig.axes
    assert ax_w.get_ylabel() == "speed (pu)" and ax_v.get_ylabel() == "voltage magnitude (pu)"
    assert ax_v.get_xlabel() == "time (s)"
    assert len(_data_lines(ax_w)) == 4 and len(_data_lines(ax_v)) == 2
    for ax in fig.axes:
        ev = [ln.get_xdata()[0] for ln in ax.get_lines() if ln.get_gid() == "event"]
        assert ev == [1.0, 1.1]
    assert "fault on at bus 8" in ax_w.get_title()
    assert [t.get_text() for t in ax_w.get_legend().get_texts()] == [
        "gen 1_1", "gen 2_1", "gen 3_1", "gen 4_1", "event"]
    np.testing.assert_array_equal(_data_lines(ax_v)[1].get_ydata(), res["bus.7.v"])


def test_degrees(kundur_fault):
    _, res = kundur_fault
    fig = res.plot("gen.1_1.delta", degrees=True)
    ax = fig.axes[0]
    assert ax.get_ylabel() == "rotor angle (deg)"
    np.testing.assert_allclose(_data_lines(ax)[0].get_ydata(), np.rad2deg(res["gen.1_1.delta"]))
    assert res.plot("gen.1_1.delta").axes[0].get_ylabel() == "rotor angle (rad)"


def test_plot_from_file(tmp_path, kundur_fault):
    _, res = kundur_fault
    res.save(tmp_path / "r.npz", vars=["gen.*"], degrees=True)
    fig = vscdyn.plot.plot_results(vscdyn.read_results(tmp_path / "r.npz"), "gen.*.delta")
    ax = fig.axes[0]
    assert ax.get_ylabel() == "rotor angle (deg)"  # the file's unit, from the sidecar
    assert sum(ln.get_gid() == "event" for ln in ax.get_lines()) == 2


def test_splane_and_participation():
    case = vscdyn.load_case("kundur_full")
    eig = vscdyn.eigenanalysis(case)
    fig = vscdyn.plot.plot_splane(eig, zetas=(0.05, 0.1))
    ax = fig.axes[0]
    assert ax.get_xlabel() == "real part σ (1/s)" and ax.get_ylabel() == "frequency (Hz)"
    zeta = [ln for ln in ax.get_lines() if ln.get_gid() == "zeta"]
    assert len(zeta) == 4
    for ln, z in zip(zeta[::2], (0.05, 0.1), strict=True):  # the ray sigma = -zeta |lambda|
        (x0, x1), (y0, y1) = ln.get_xdata(), ln.get_ydata()
        assert x0 == 0 and y0 == 0  # from the origin
        w = 2 * np.pi * y1
        assert -x1 / np.hypot(x1, w) == pytest.approx(z)
    pts = sum(len(ln.get_xdata()) for ln in ax.get_lines()
              if ln.get_gid() in ("modes", "electromechanical", "zero"))
    assert pts == len(eig.eigenvalues)
    em = [ln for ln in ax.get_lines() if ln.get_gid() == "electromechanical"][0]
    assert len(em.get_xdata()) == 2 * len(eig.electromechanical())
    k = eig.modes.index(eig.electromechanical()[0])
    fig = vscdyn.plot.plot_participation(eig, k, top=5)
    bars = fig.axes[0].patches
    assert len(bars) == 5
    top = sorted(eig.participation[:, k])[::-1][:5]
    assert sorted(b.get_width() for b in bars)[::-1] == pytest.approx(top)
    fig = vscdyn.plot.plot_mode_shape(eig, k)
    shown = [ln for ln in fig.axes[0].get_lines() if ln.get_gid() == "mode_shape"]
    assert len(shown) == 4 and max(np.hypot(ln.get_xdata()[0], ln.get_ydata()[0])
                                   for ln in shown) == pytest.approx(1.0)


def test_sweep_plot_marks_unstable_points(tmp_path):
    rows = [{"gen.1_1.H": h, "first_negative_swing_mw": 10.0 * h if h < 4 else float("nan"),
             "status": "ok" if h < 4 else "unstable"} for h in (3.0, 3.5, 4.0, 4.5)]
    rows.append({"gen.1_1.H": 5.0, "status": "failed"})
    out = plot_metric_line(rows, "gen.1_1.H", "first_negative_swing_mw", tmp_path / "l.png",
                           group_by=[])
    ax = out.figure.axes[0]
    assert ax.get_xlabel() == "gen.1_1.H (s)"  # GENCLS/GENROU parameter table: H in s
    assert ax.get_ylabel() == "first_negative_swing_mw (MW)"
    marked = [ln for ln in ax.get_lines() if ln.get_gid() == "unstable"]
    assert sum(len(ln.get_xdata()) for ln in marked) == 2
    assert out.marked["first_negative_swing_mw"][:, 0].tolist() == [4.0, 4.5]
    assert out.failed == 1 and "1 failed point not shown" in ax.get_title()
    rows2 = [dict(r, **{"fault.duration": d}) for r in rows[:4] for d in (0.05, 0.1)]
    hm = plot_metric_heatmap(rows2, "gen.1_1.H", "fault.duration", "first_negative_swing_mw",
                             tmp_path / "h.png")
    assert hm.figure.axes[0].get_ylabel() == "fault.duration (s)"
    assert len(hm.marked["cells"]) == 4


def test_paper_figures_units_one_legend_visible_curves(tmp_path, monkeypatch):
    from vscdyn.plot import style
    from vscdyn.studies.paper3m import figures

    t = np.linspace(0, 1, 11)
    u = figures.U
    runs = {}
    for k, name in enumerate(("no_upfc", "ef", "ef_base", "r0", "pi")):
        s = {"t": t, "gen.G1.p": t + k, "gen.G2.p": t - k, "line.L4.p": 2 * t}
        if name != "no_upfc":
            s.update({u + q: t * 0 + k for q in ("vdc", "v_inj", "i_dsh", "i_qsh", "i_ds",
                                                   "i_qs", "w", "w_err")})
        runs[name] = s
    saved = {}
    real_save = style.save
    monkeypatch.setattr(style, "save", lambda fig, path, **kw: saved.setdefault(
        str(path).rsplit("/", 1)[-1], fig) and real_save(fig, path, **kw))
    monkeypatch.setattr(style, "close", lambda fig: None)
    monkeypatch.setattr(figures.batch, "release", lambda fig: None)  # keep each figure
    names = figures.make_figures(str(tmp_path), runs)
    assert names == list(saved) and all((tmp_path / n).exists() for n in names)
    ax = saved["fig5.png"].axes[0]
    assert ax.get_ylabel() == "G1 active power (MW)" and ax.get_xlabel() == "time (s)"
    assert len(ax.get_lines()) == 2 and ax.get_lines()[0].get_linestyle() == "--"
    cur = saved["fig_upfc_currents.png"]
    assert [a.get_ylabel() for a in cur.axes] == ["i_dsh (pu)", "i_qsh (pu)", "i_ds (pu)",
                                                  "i_qs (pu)"]
    assert sum(a.get_legend() is not None for a in cur.axes) == 1  # one legend per figure
    styles = [ln.get_linestyle() for ln in cur.axes[0].get_lines()]
    assert len(styles) == 4 and len(set(styles)) == 4  # coinciding curves stay visible
    assert saved["fig_upfc_energy.png"].axes[0].get_ylabel() == "w (pu s)"
    for name, fig in saved.items():
        _assert_laid_out(fig, name)


def _assert_laid_out(fig, name):
    """Every text of the figure inside it, no panel (with its labels) over another."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    box = fig.get_tightbbox(r)  # inches
    w, h = fig.get_size_inches()
    assert box.x0 >= 0 and box.y0 >= 0 and box.x1 <= w and box.y1 <= h, (name, box, w, h)
    boxes = [a.get_tightbbox(r) for a in fig.axes]
    for i, b in enumerate(boxes):
        for c in boxes[i + 1:]:
            assert not b.overlaps(c), name


def test_fixed_layout_holds_wide_labels(tmp_path):
    from vscdyn.plot import style
    from vscdyn.studies.paper3m.damping_figures import trace_figures, tuning_figure

    style.batch()
    for nrows, ncols in ((1, 1), (4, 1), (1, 2)):
        fig, axes = style.figure(nrows, ncols)
        for ax in axes.flat:
            ax.plot([0, 20], [-0.0045, -0.0041])  # tick labels such as -0.00450
            ax.set_ylabel("i_dsh (pu)")
        axes[0, 0].set_title("UPFC U1: converter currents (shunt d, q; series d, q)"
                             if ncols == 1 else "G1 and G2")
        axes[-1, 0].set_xlabel("time (s)")
        style.fixed_layout(fig)
        _assert_laid_out(fig, (nrows, ncols))
        style.close(fig)
    tun = {"eigen": [{"gain": g, "modes": {"G1": {"damping_ratio": 0.1 * g},
                                           "G2": {"damping_ratio": -0.025}}} for g in (0, 4)],
           "swing": [{"gain": g, "first_negative_swing_mw": {"G1": 160.0, "G2": 80.0}}
                     for g in (0, 4)],
           "no_upfc_swing": {"G1": 160.5, "G2": 89.0}, "chosen": 0.5, "machines": "detailed"}
    tuning_figure(tun, str(tmp_path / "t.png"))
    t = np.linspace(0, 20, 5)
    trace_figures(str(tmp_path), {"no_upfc": {"t": t, "gen.G1.p": -150 * t,
                                              "gen.G2.p": 1e3 * t, "system.w_state": t}})
    assert all((tmp_path / f).exists() for f in ("t.png", "fig_damping_p.png",
                                                 "fig_damping_energy.png"))
