"""The averaged VSC model against the switched abc model (the paper's eqs. 2-3 with 5 kHz
sine-triangle PWM) over a DC load step on the ``vsc_rectifier`` bench: the averaged model's
currents and DC voltage follow the switched model's cycle-averaged values within 2% of rated
(1 pu current, the DC reference voltage).

Both models run the same control code (the switched model samples it at the carrier's peaks and
valleys); the differences are switching, sampling and hold. The ripple is checked to be real
(the comparison would be empty if the switched model did not switch)."""

from __future__ import annotations

import numpy as np
import pytest

from vscdyn.benches.rectifier import vsc_rectifier
from vscdyn.sim import simulate
from vscdyn.switched import simulate_switched

TF = 0.15  # the load step (0.5 -> 0.8 pu) acts at 0.05 s


@pytest.mark.parametrize("opts", [dict(controller="pi"),
                                  dict(r1=0.35, r2=0.35, r_basis="base")],
                         ids=["pi", "ef_base"])
def test_averaged_follows_switched_within_2_percent(opts):
    bench = vsc_rectifier(**opts)
    events = bench.events["dc_load_step"]
    sw = simulate_switched(bench, TF, events, f_sw=5000.0, n_half=12)
    res = simulate(bench.build(), TF, events, dt=2.5e-4)
    tc, i_sw, v_sw = sw.cycle_average()
    i_av = np.interp(tc, res.t, res["vsc.R1.i_r"]) + 1j * np.interp(tc, res.t, res["vsc.R1.i_i"])
    v_av = np.interp(tc, res.t, res["vsc.R1.vdc"])
    keep = tc > 0.01  # the switched model starts from the averaged state: first ripple cycles
    dev_d = np.max(np.abs((i_sw - i_av).real[keep])) / bench.rated["i"]
    dev_q = np.max(np.abs((i_sw - i_av).imag[keep])) / bench.rated["i"]
    dev_v = np.max(np.abs(v_sw - v_av)[keep]) / bench.rated["vdc"]
    print(f"{opts}: max deviation i_d {100 * dev_d:.3f}%, i_q {100 * dev_q:.3f}%, "
          f"V_dc {100 * dev_v:.3f}% of rated")
    assert max(dev_d, dev_q, dev_v) < 0.02
    # the event really happened in both models, and the switched current really ripples
    assert i_sw[-1].real - i_sw[0].real > 0.3
    assert i_av[-1].real - i_av[0].real > 0.3
    assert np.ptp(np.abs(sw.i_net[-4 * sw.steps_per_period:])) > 0.05
    i_abc = sw.i_abc()
    assert np.max(np.abs(i_abc.sum(axis=0))) < 1e-9  # three-wire: no zero sequence
