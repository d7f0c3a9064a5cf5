"""pypower references for the power-flow tests (test-only dependency).

pypower's own ``ENFORCE_Q_LIMS`` path fails with numpy 2 (it indexes with a float array), so
:func:`runpf_q_limits` repeats pypower's algorithm around its plain ``runpf``: solve; turn every
generator that violates a reactive limit into a fixed injection at that limit and make its bus
PQ; solve again until no limit is violated (pypower never gives voltage control back).
"""

from __future__ import annotations

import copy

import numpy as np

from vscdyn.case.data import ISOLATED, PV, SLACK, Case

pypower = __import__("pytest").importorskip("pypower")
from pypower.api import ppoption, runpf  # noqa: E402

OPT = ppoption(VERBOSE=0, OUT_ALL=0, PF_TOL=1e-10, PF_MAX_IT=30)
# pypower column indices
PD, QD, GS, BS, VM, VA, BUS_TYPE = 2, 3, 4, 5, 7, 8, 1
PG, QG, QMAX, QMIN, VG, GEN_STATUS = 1, 2, 3, 4, 5, 7


def run(ppc: dict) -> dict:
    res, ok = runpf(copy.deepcopy(ppc), OPT)
    assert ok, "pypower did not converge"
    return res


def runpf_q_limits(ppc: dict) -> tuple[dict, set[int]]:
    """pypower's Q-limit outer loop (see module docstring); returns the result and the limited
    generator rows. Slack-bus generators are not limited (as vscdyn does)."""
    ppc = copy.deepcopy(ppc)
    bus, gen = ppc["bus"], ppc["gen"]
    row = {int(n): k for k, n in enumerate(bus[:, 0])}
    limited: dict[int, float] = {}
    for _ in range(50):
        res = run(ppc)
        g = res["gen"]
        viol = []
        for i in range(len(g)):
            b = row[int(g[i, 0])]
            if g[i, GEN_STATUS] <= 0 or bus[b, BUS_TYPE] != 2:
                continue
            if g[i, QG] > g[i, QMAX] + 5e-6:
                viol.append((i, g[i, QMAX]))
            elif g[i, QG] < g[i, QMIN] - 5e-6:
                viol.append((i, g[i, QMIN]))
        if not viol:
            break
        for i, q in viol:
            b = row[int(gen[i, 0])]
            gen[i, GEN_STATUS] = 0
            bus[b, PD] -= gen[i, PG]
            bus[b, QD] -= q
            bus[b, BUS_TYPE] = 1
            limited[i] = q
        bus[:, [VM, VA]] = res["bus"][:, [VM, VA]]
    else:  # pragma: no cover
        raise AssertionError("reference Q-limit loop did not settle")
    return res, set(limited)


def case_to_ppc(case: Case) -> dict:
    """An equivalent pypower case built from a vscdyn case (constant-power loads only)."""
    names = [b.name for b in case.buses]
    pos = {n: i for i, n in enumerate(names)}
    n = len(names)
    bus = np.zeros((n, 13))
    bus[:, 0] = np.arange(1, n + 1)
    for i, b in enumerate(case.buses):
        has_gen = any(g.status and g.bus == b.name for g in case.generators)
        t = {SLACK: 3, ISOLATED: 4}.get(b.kind, 2 if b.kind == PV and has_gen else 1)
        bus[i, [1, 6, 7, 8, 9, 10, 11, 12]] = [t, b.area, b.v, b.angle, b.base_kv, 1, b.vmax,
                                              b.vmin]
    for ld in case.loads:
        assert not (ld.ip_mw or ld.iq_mvar or ld.yp_mw or ld.yq_mvar), "ZIP load"
        if ld.status:
            bus[pos[ld.bus], [PD, QD]] += [ld.p_mw, ld.q_mvar]
    for sh in case.shunts:
        if sh.status:
            bus[pos[sh.bus], [GS, BS]] += [sh.g_mw, sh.b_mvar]
    gen = np.zeros((len(case.generators), 21))
    for k, g in enumerate(case.generators):
        gen[k, :10] = [pos[g.bus] + 1, g.p_mw, g.q_mvar, g.q_max, g.q_min, g.v_set, g.mbase,
                       1 if g.status else 0, g.p_max, g.p_min]
    br = np.zeros((len(case.branches), 13))
    for k, b in enumerate(case.branches):
        br[k, :11] = [pos[b.from_bus] + 1, pos[b.to_bus] + 1, b.r, b.x, b.b, b.rate_mva, 0, 0,
                      b.tap, b.shift, 1 if b.status else 0]
        br[k, 11:] = [-360, 360]
    return {"version": "2", "baseMVA": case.base_mva, "bus": bus, "gen": gen, "branch": br}
