"""Newton-Raphson power flow in polar form on sparse matrices.

Bus types: a slack bus holds its voltage magnitude and angle; a bus of type PV with at least one
in-service generator holds its magnitude at the first generator's ``v_set``; every other bus is
PQ (generators at PQ buses inject their scheduled ``p_mw + j q_mvar``). Isolated buses (and
their elements, and branches to them) are left out; their voltage is reported as 0.

Loads follow the PSS/E power-flow model ``S(|V|) = S_p + S_i |V| + S_y |V|^2``. Fixed shunts add
``(g_mw + j b_mvar)/S_b`` to the admittance matrix (``b_mvar`` positive is capacitive, as in
MATPOWER's ``Bs``). With ``q_limits=True`` a PV bus whose generators' total reactive power leaves
``[sum q_min, sum q_max]`` becomes PQ at the violated limit, and is given back its voltage
control when the voltage crosses the set point again (checked after each solution until no bus
changes). Reactive limits of slack buses are not enforced.

The solution is checked against independent references (pypower on MATPOWER cases, and the
published WSCC 9-bus solution) in ``tests/network``.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..case.data import ISOLATED, PV, SLACK, Case
from ..errors import CaseError, PowerFlowError
from .newton import newton
from .ybus import branch_admittances

Injections = Mapping[str, complex] | Callable[[np.ndarray], Mapping[str, complex]]
UNBOUNDED = 9999.0  # PSS/E's default generator limits mean "no limit"


@dataclass(repr=False)
class PowerFlowResult:
    """A solved power flow. Arrays follow ``case.buses``, ``case.generators``, ``case.branches``.

    ``V`` is the complex bus voltage (pu); ``p_mw``/``q_mvar`` the generator outputs (0 for
    out-of-service ones); ``pf_mw``/``qf_mvar`` (``pt_mw``/``qt_mvar``) the branch flows into
    the branch at its from (to) end; ``max_mismatch`` (pu on the system base) the largest
    remaining mismatch, at bus ``max_mismatch_bus``.
    """

    case_name: str
    base_mva: float
    converged: bool
    iterations: int
    max_mismatch: float
    max_mismatch_bus: str
    bus_names: list[str]
    V: np.ndarray
    bus_kind: list[str]
    p_gen_mw: np.ndarray
    q_gen_mvar: np.ndarray
    gen_names: list[str]
    p_mw: np.ndarray
    q_mvar: np.ndarray
    branch_names: list[str]
    pf_mw: np.ndarray
    qf_mvar: np.ndarray
    pt_mw: np.ndarray
    qt_mvar: np.ndarray
    q_limited: dict[str, str] = field(default_factory=dict)

    @property
    def v(self) -> np.ndarray:
        """Bus voltage magnitudes (pu)."""
        return np.abs(self.V)

    @property
    def angle_deg(self) -> np.ndarray:
        """Bus voltage angles (degrees)."""
        return np.degrees(np.angle(self.V))

    @property
    def branch_loss_mw(self) -> np.ndarray:
        return self.pf_mw + self.pt_mw

    @property
    def branch_loss_mvar(self) -> np.ndarray:
        return self.qf_mvar + self.qt_mvar

    @property
    def losses_mw(self) -> float:
        """Total active losses in the branches (MW)."""
        return float(self.branch_loss_mw.sum())

    @property
    def losses_mvar(self) -> float:
        """Total reactive losses in the branches, charging included (Mvar)."""
        return float(self.branch_loss_mvar.sum())

    def voltage(self, bus: str) -> complex:
        """The complex voltage (pu) of a bus by name."""
        return complex(self.V[self._pos(self.bus_names, bus, "bus")])

    def generator(self, name: str) -> complex:
        """A generator's output ``p_mw + j q_mvar`` by name."""
        k = self._pos(self.gen_names, name, "generator")
        return complex(self.p_mw[k], self.q_mvar[k])

    @staticmethod
    def _pos(names: list[str], name: str, what: str) -> int:
        try:
            return names.index(str(name))
        except ValueError:
            raise CaseError(f"unknown {what} {name!r} in the power-flow result") from None

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (used by the CLI)."""
        return {
            "case": self.case_name,
            "converged": bool(self.converged),
            "iterations": int(self.iterations),
            "max_mismatch_pu": float(self.max_mismatch),
            "losses_mw": self.losses_mw,
            "losses_mvar": self.losses_mvar,
            "buses": [{"name": n, "v": float(v), "angle_deg": float(a)}
                      for n, v, a in zip(self.bus_names, self.v, self.angle_deg, strict=True)],
            "generators": [{"name": n, "p_mw": float(p), "q_mvar": float(q)}
                           for n, p, q in zip(self.gen_names, self.p_mw, self.q_mvar,
                                              strict=True)],
            "branches": [{"name": n, "pf_mw": float(a), "qf_mvar": float(b),
                          "pt_mw": float(c), "qt_mvar": float(d), "loss_mw": float(a + c),
                          "loss_mvar": float(b + d)}
                         for n, a, b, c, d in zip(self.branch_names, self.pf_mw, self.qf_mvar,
                                                  self.pt_mw, self.qt_mvar, strict=True)],
        }

    def branch_table(self) -> list[str]:
        """Branch flows into each end and losses, as text lines, with the total losses."""
        w = max([len("branch")] + [len(n) for n in self.branch_names])
        lines = [f"{'branch':>{w}} {'P from (MW)':>12} {'Q from (Mvar)':>14} {'P to (MW)':>11} "
                 f"{'Q to (Mvar)':>12} {'loss (MW)':>10} {'loss (Mvar)':>12}"]
        for n, a, b, c, d in zip(self.branch_names, self.pf_mw, self.qf_mvar, self.pt_mw,
                                 self.qt_mvar, strict=True):
            lines.append(f"{n:>{w}} {a:12.3f} {b:14.3f} {c:11.3f} {d:12.3f} {a + c:10.3f} "
                         f"{b + d:12.3f}")
        lines.append(f"total losses: {self.losses_mw:.3f} MW, {self.losses_mvar:.3f} Mvar "
                     "(charging included)")
        return lines

    def _summary(self) -> list[tuple[str, str]]:
        state = (f"converged in {self.iterations} iterations" if self.converged
                 else "not converged")
        return [("case", self.case_name), ("state", state),
                ("max mismatch", f"{self.max_mismatch:.1e} pu at bus {self.max_mismatch_bus}"),
                ("size", f"{len(self.bus_names)} buses, {len(self.gen_names)} generators, "
                         f"{len(self.branch_names)} branches"),
                ("generation", f"{float(np.sum(self.p_mw)):.1f} MW, "
                               f"{float(np.sum(self.q_mvar)):.1f} Mvar"),
                ("losses", f"{self.losses_mw:.2f} MW, {self.losses_mvar:.2f} Mvar"),
                ("voltage", f"{float(np.min(self.v[self.v > 0], initial=np.inf)):.4f} to "
                            f"{float(np.max(self.v, initial=0)):.4f} pu (energised buses)")]

    def __repr__(self) -> str:
        from .._display import text

        return text("PowerFlowResult", self._summary())

    def _repr_html_(self) -> str:
        from .._display import html_table

        return html_table("PowerFlowResult", self._summary())


@dataclass
class _Net:
    """The energised part of the case, in matrix form (pu)."""

    case: Case
    names: list[str]
    active: np.ndarray  # bool per bus
    ybus: sp.csr_matrix
    br: tuple  # (branch positions, f, t, yff, yft, ytf, ytt) of the energised branches
    s_p: np.ndarray  # constant-power load per bus (pu, consumed)
    s_i: np.ndarray
    s_y: np.ndarray
    s_gen_pq: np.ndarray  # scheduled generation per bus (pu)
    has_gen: np.ndarray
    vset: np.ndarray
    qmin: np.ndarray  # total generator limits per bus (pu)
    qmax: np.ndarray


def _network(case: Case) -> _Net:
    names = [b.name for b in case.buses]
    pos = {n: i for i, n in enumerate(names)}
    n = len(names)
    sb = case.base_mva
    active = np.array([b.kind != ISOLATED for b in case.buses])
    f, t, yff, yft, ytf, ytt = branch_admittances(case)
    kbr = np.array([k for k, b in enumerate(case.branches) if b.status], dtype=int)
    on = active[f] & active[t] if len(f) else np.zeros(0, bool)
    dead = [case.branches[k].name for k in kbr[~on]]
    if dead:
        warnings.warn(f"{case.source or case.name}: in-service branch(es) {', '.join(dead[:8])} "
                      "connect to isolated buses and are left out of the power flow",
                      stacklevel=3)
    br = (kbr[on], f[on], t[on], yff[on], yft[on], ytf[on], ytt[on])
    ysh = np.zeros(n, complex)
    for s in case.shunts:
        if s.status:
            ysh[pos[s.bus]] += complex(s.g_mw, s.b_mvar) / sb
    ysh[~active] = 0
    _, ff, tt, a, b_, c, d = br
    rows = np.concatenate([ff, ff, tt, tt, np.arange(n)])
    cols = np.concatenate([ff, tt, ff, tt, np.arange(n)])
    ybus = sp.csr_matrix((np.concatenate([a, b_, c, d, ysh]), (rows, cols)), shape=(n, n))
    s_p, s_i, s_y = (np.zeros(n, complex) for _ in range(3))
    for ld in case.loads:
        k = pos[ld.bus]
        if ld.status and active[k]:
            s_p[k] += complex(ld.p_mw, ld.q_mvar) / sb
            s_i[k] += complex(ld.ip_mw, ld.iq_mvar) / sb
            s_y[k] += complex(ld.yp_mw, ld.yq_mvar) / sb
    s_gen = np.zeros(n, complex)
    has_gen = np.zeros(n, bool)
    vset = np.array([b.v for b in case.buses], dtype=float)
    qmin, qmax = np.zeros(n), np.zeros(n)
    for g in case.generators:
        k = pos[g.bus]
        if not (g.status and active[k]):
            continue
        if not has_gen[k]:
            vset[k] = g.v_set
        elif abs(g.v_set - vset[k]) > 1e-6:
            warnings.warn(f"generators at bus {g.bus} have different voltage set points; the "
                          f"first one's ({vset[k]}) is used", stacklevel=3)
        has_gen[k] = True
        s_gen[k] += complex(g.p_mw, g.q_mvar) / sb
        qmin[k] += g.q_min / sb
        qmax[k] += g.q_max / sb
    return _Net(case, names, active, ybus, br, s_p, s_i, s_y, s_gen, has_gen, vset, qmin, qmax)


def _check_islands(net: _Net, slack: np.ndarray) -> None:
    n = len(net.names)
    _, f, t, *_ = net.br
    adj = sp.csr_matrix((np.ones(len(f)), (f, t)), shape=(n, n))
    ncomp, label = connected_components(adj, directed=False)
    for c in range(ncomp):
        members = np.flatnonzero((label == c) & net.active)
        if len(members) and not slack[members].any():
            shown = ", ".join(net.names[k] for k in members[:6])
            more = f" and {len(members) - 6} more" if len(members) > 6 else ""
            raise PowerFlowError(
                f"{net.case.source or net.case.name}: an island of {len(members)} bus(es) "
                f"({shown}{more}) has no slack bus; connect it, make one of its buses the slack "
                "(type 3), or mark its buses isolated (type 4)")
        _check_slacks(net, members[slack[members]])


def _check_slacks(net: _Net, slacks: np.ndarray) -> None:
    """One slack bus per island, and it has a generator in service."""
    src = net.case.source or net.case.name
    if len(slacks) > 1:
        shown = ", ".join(net.names[k] for k in slacks[:6])
        raise CaseError(f"buses {shown} are all slack buses (type 3) of one connected network; "
                        "keep one slack and make the others PV buses (type 2)", src)
    for k in slacks:
        if not net.has_gen[k]:
            gens = [g.name for g in net.case.generators if str(g.bus) == net.names[k]]
            what = (f"its generator(s) {', '.join(gens)} are out of service" if gens
                    else "no generator is connected to it")
            raise CaseError(f"slack bus {net.names[k]}: {what}; put one in service or make "
                            "another bus with a generator the slack (type 3)", src)


def _extra(case: Case, extra: Injections | None, V: np.ndarray, pos: dict[str, int],
           active: np.ndarray) -> np.ndarray:
    out = np.zeros(len(V), complex)
    if extra is None:
        return out
    inj = extra(V) if callable(extra) else extra
    for name, s in inj.items():
        k = pos.get(str(name))
        if k is None or not active[k]:
            raise CaseError(f"extra injection at {'isolated' if k is not None else 'unknown'} "
                            f"bus {name!r}", case.source)
        out[k] += complex(s) / case.base_mva
    return out


def _split(total: float, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Share ``total`` in proportion to the ranges ``hi - lo``, or equally if unbounded."""
    rng = hi - lo
    if (np.all(np.abs(lo) < UNBOUNDED) and np.all(np.abs(hi) < UNBOUNDED)
            and np.all(rng >= 0) and rng.sum() > 0):
        return lo + (total - lo.sum()) * rng / rng.sum()
    return np.full(len(lo), total / len(lo))


def power_flow(case: Case, *, tol: float = 1e-8, max_iter: int = 30, q_limits: bool = False,
               flat_start: bool = False, extra_injections: Injections | None = None
               ) -> PowerFlowResult:
    """Solve the power flow of ``case``.

    ``tol`` is the largest allowed P/Q mismatch (pu on the system base), ``max_iter`` the
    Newton iterations per solution. ``flat_start`` starts from 1 pu (set points at PV and slack
    buses) and zero angle instead of the case's voltages. ``extra_injections`` adds generation
    at buses: a mapping bus name -> complex power (MW + j Mvar), or a callable taking the bus
    voltages (complex, ``case.buses`` order) and returning such a mapping (it is evaluated at
    every iteration; its voltage dependence is not in the Jacobian).

    Raises :class:`~vscdyn.errors.PowerFlowError` when the solution does not converge or an
    island has no slack bus, and :class:`~vscdyn.errors.CaseError` for invalid data.
    """
    case.validate()
    net = _network(case)
    names = net.names
    pos = {nm: i for i, nm in enumerate(names)}
    kinds = [b.kind for b in case.buses]
    slack = np.array([k == SLACK for k in kinds]) & net.active
    pv_mask = np.array([k == PV for k in kinds]) & net.has_gen & net.active
    _check_islands(net, slack)
    if flat_start:
        ang0 = np.where(slack, np.radians([b.angle for b in case.buses]), 0.0)
        V = np.exp(1j * ang0)
    else:
        V = np.array([b.v * np.exp(1j * math.radians(b.angle)) for b in case.buses])
    vc = slack | pv_mask
    V[vc] = net.vset[vc] * np.exp(1j * np.angle(V[vc]))
    V[~net.active] = 0.0

    def extra(Vx: np.ndarray) -> np.ndarray:
        return _extra(case, extra_injections, Vx, pos, net.active)

    limited: dict[int, str] = {}
    back: dict[int, int] = {}
    total_it = 0
    for _outer in range(4 * int(pv_mask.sum()) + 3):
        s_gen = net.s_gen_pq.copy()
        for k, side in limited.items():  # PV buses held at a reactive limit
            s_gen[k] = s_gen[k].real + 1j * (net.qmax[k] if side == "max" else net.qmin[k])
        pvs = np.flatnonzero(pv_mask & ~np.isin(np.arange(len(V)), list(limited)))
        pq = np.flatnonzero(net.active & ~slack & ~np.isin(np.arange(len(V)), pvs))
        V, ok, it, err, worst = newton(net, V, pvs, pq, s_gen, extra, tol, max_iter)
        total_it += it
        if not ok:
            _fail(case, names[worst], it, err, q_limits, flat_start)
        if not q_limits:
            break
        qg = _bus_generation(net, V, extra(V)).imag
        changed = False
        for k in pvs:
            side = ("max" if qg[k] > net.qmax[k] + 1e-6 / case.base_mva else
                    "min" if qg[k] < net.qmin[k] - 1e-6 / case.base_mva else None)
            if side:
                limited[k] = side
                changed = True
        for k, side in list(limited.items()):  # re-check: give voltage control back?
            vm = abs(V[k])
            if back.get(k, 0) < 2 and (
                    (side == "max" and vm > net.vset[k] + 1e-9)
                    or (side == "min" and vm < net.vset[k] - 1e-9)):
                del limited[k]
                back[k] = back.get(k, 0) + 1
                V[k] = net.vset[k] * np.exp(1j * np.angle(V[k]))
                changed = True
        if not changed:
            break
    else:
        raise PowerFlowError(
            f"{case.source or case.name}: the reactive-limit switching did not settle; "
            f"buses at limits: {', '.join(names[k] for k in limited)}; check the generator "
            "limits or solve with q_limits=False")
    kind_out = list(kinds)
    for k in np.flatnonzero(net.active):
        if not (slack[k] or (pv_mask[k] and k not in limited)):
            kind_out[k] = "PQ"
    return _result(case, net, V, total_it, err, names[worst] if len(names) else "",
                   kind_out, extra(V), {names[k]: s for k, s in limited.items()})


def _fail(case: Case, bus: str, it: int, err: float, q_limits: bool, flat: bool) -> None:
    sb = case.base_mva
    size = f"{err:.3g} pu ({err * sb:.3g} MW/Mvar)" if math.isfinite(err) else "infinite"
    hints = ["check the data near that bus (loads, impedances, voltage set points)"]
    if not flat:
        hints.append("try flat_start=True")
    hints.append("solve with q_limits=False" if q_limits else
                 "try q_limits=True if generators run far outside their reactive limits")
    hints.append("a heavily loaded case may have no solution: reduce the load")
    raise PowerFlowError(
        f"{case.source or case.name}: the power flow did not converge after {it} iteration(s); "
        f"largest mismatch {size} at bus {bus!r}. Suggestions: " + "; ".join(hints))


def _bus_generation(net: _Net, V: np.ndarray, s_extra: np.ndarray) -> np.ndarray:
    """Generation per bus (pu) that balances the solved voltages (extra injections excluded)."""
    vm = np.abs(V)
    load = net.s_p + net.s_i * vm + net.s_y * vm**2
    s = V * np.conj(net.ybus @ V) + load - s_extra
    s[~net.active] = 0.0
    return s


def _result(case: Case, net: _Net, V: np.ndarray, it: int, err: float, worst: str,
            kinds: list[str], s_extra: np.ndarray, limited: dict[str, str]) -> PowerFlowResult:
    sb = case.base_mva
    pos = {nm: i for i, nm in enumerate(net.names)}
    sg = _bus_generation(net, V, s_extra) * sb
    ng = len(case.generators)
    p, q = np.zeros(ng), np.zeros(ng)
    at_bus: dict[int, list[int]] = {}
    for j, g in enumerate(case.generators):
        if g.status and net.active[pos[g.bus]]:
            at_bus.setdefault(pos[g.bus], []).append(j)
    for k, js in at_bus.items():
        gens = [case.generators[j] for j in js]
        if kinds[k] == SLACK:
            p[js] = _split(sg[k].real, np.array([g.p_min for g in gens]),
                           np.array([g.p_max for g in gens]))
        else:
            p[js] = [g.p_mw for g in gens]
        side = limited.get(net.names[k])
        if side:  # held at its limits: each generator at its own limit
            q[js] = [g.q_max if side == "max" else g.q_min for g in gens]
        elif kinds[k] == "PQ":
            q[js] = [g.q_mvar for g in gens]
        else:
            q[js] = _split(sg[k].imag, np.array([g.q_min for g in gens]),
                           np.array([g.q_max for g in gens]))
    nb = len(case.branches)
    flows = [np.zeros(nb) for _ in range(4)]
    kbr, f, t, yff, yft, ytf, ytt = net.br
    sf = V[f] * np.conj(yff * V[f] + yft * V[t]) * sb
    st = V[t] * np.conj(ytf * V[f] + ytt * V[t]) * sb
    for arr, val in zip(flows, (sf.real, sf.imag, st.real, st.imag), strict=True):
        arr[kbr] = val
    return PowerFlowResult(
        case.name, sb, True, it, err, worst, list(net.names), V, kinds, sg.real, sg.imag,
        [g.name for g in case.generators], p, q, [b.name for b in case.branches], *flows,
        q_limited=limited)
