"""Small cases for the damping tests, with exactly known structure.

- :func:`lossless_case`: two classical machines and an infinite bus on a lossless network with
  line charging and a purely reactive constant-impedance load (every energy term closed form).
- :func:`lossless_coi_case`: the same without the infinite bus (three machines, COI frame).
- :func:`smib_series`: a classical machine feeding an infinite bus over two paths, one through
  an ideal series power injector (``SERIESINJ``) on which the energy-function derivation of
  ``TEF`` is exact; optionally with the ``TEF`` or ``POD`` controller.
"""

from __future__ import annotations

from vscdyn.case.data import PQ, PV, SLACK, Branch, Bus, Case, DynRecord, Generator, Load
from vscdyn.network.powerflow import power_flow
from vscdyn.sim.simulate import prepare


def lossless_case(infinite_bus: bool = True) -> Case:
    buses = [Bus("1", PV, v=1.02), Bus("2", PV, v=1.01), Bus("3", PQ), Bus("4", PQ),
             Bus("5", SLACK if infinite_bus else PV, v=1.0)]
    gens = [Generator("G1", "1", p_mw=120.0, v_set=1.02, mbase=200.0, x_source=0.25),
            Generator("G2", "2", p_mw=80.0, v_set=1.01, mbase=150.0, x_source=0.30),
            Generator("G5", "5", p_mw=-150.0, v_set=1.0, mbase=400.0, x_source=0.20)]
    branches = [Branch("T1", "1", "3", x=0.08, transformer=True),
                Branch("T2", "2", "4", x=0.10, transformer=True),
                Branch("L34", "3", "4", x=0.12, b=0.10),
                Branch("L35", "3", "5", x=0.20, b=0.15),
                Branch("L45", "4", "5", x=0.25, b=0.20)]
    loads = [Load("LD4", "4", p_mw=0.0, q_mvar=30.0)]
    dyn = [DynRecord("GENCLS", "G1", {"H": 4.0, "D": 0.0}),
           DynRecord("GENCLS", "G2", {"H": 3.0, "D": 0.0})]
    if infinite_bus:
        dyn.append(DynRecord("INFBUS", "G5", {}))
    else:
        gens[2] = Generator("G5", "5", p_mw=-150.0, v_set=1.0, mbase=400.0, x_source=0.20)
        buses[0] = Bus("1", SLACK, v=1.02)
        dyn.append(DynRecord("GENCLS", "G5", {"H": 5.0, "D": 0.0}))
    case = Case("lossless3", base_mva=100.0, freq_hz=60.0, buses=buses, loads=loads,
                generators=gens, branches=branches, dynamics=dyn)
    return case.validate()


#: SMIB with a series injector: machine at 1, transformer 1-2, injector 2 -> 3, line 3-4,
#: parallel line 2-4, infinite bus at 4 (pu on 100 MVA); with ``mesh`` a line 1-3 too, so that
#: node 3's voltage swings with the machine (otherwise the injection and the infinite bus fix it)
P_GEN, P_SET, Q_SET, QI_SET = 0.9, 0.5, 0.1, 0.0


def smib_series(controller: str | None = None, mesh: bool = False,
                shunt: dict[str, float] | None = None, **params: float):
    """The SMIB-with-series-injection case, built (power flow solved with the injections).

    ``controller``: None, ``"TEF"`` or ``"POD"`` (``params`` are its parameters). ``shunt``:
    parameters of the shunt damping channel ``TEFSH``; the injector's shunt side then holds
    bus 2's voltage (``v_set``, from the power flow) instead of a fixed reactive power."""
    buses = [Bus("1", PV, v=1.0), Bus("2", PQ), Bus("3", PQ), Bus("4", SLACK, v=1.0)]
    gens = [Generator("G", "1", p_mw=100 * P_GEN, v_set=1.0, mbase=100.0, x_source=0.3),
            Generator("INF", "4", v_set=1.0, mbase=100.0)]
    branches = [Branch("T", "1", "2", x=0.15, transformer=True),
                Branch("LA", "3", "4", x=0.40),
                Branch("LB", "2", "4", x=0.60)]
    if mesh:
        branches.append(Branch("LC", "1", "3", x=0.80))
    dyn = [DynRecord("GENCLS", "G", {"H": 3.5, "D": 0.0}), DynRecord("INFBUS", "INF", {}),
           DynRecord("SERIESINJ", "S1", {"p_set": P_SET, "q_set": Q_SET, "qi_set": QI_SET,
                                         "_attrs": {"bus": "2", "node": "3"}})]
    if controller == "TEF":
        dyn.append(DynRecord("TEF", "D1", {**params, "_attrs": {
            "bus": "2", "node": "3", "target": "sinj.S1"}}))
    elif controller == "POD":
        dyn.append(DynRecord("POD", "D1", {"x": 0.60, **params, "_attrs": {
            "bus": "2", "node": "4", "target": "sinj.S1"}}))
    case = Case("smib_series", base_mva=100.0, freq_hz=60.0, buses=buses, generators=gens,
                branches=branches, dynamics=dyn).validate()
    pf = power_flow(case, extra_injections={"3": 100 * complex(P_SET, Q_SET),
                                            "2": -100 * complex(P_SET, QI_SET)})
    if shunt is not None:  # hold bus 2 where the power flow put it; the TEFSH channel on it
        k2 = [b.name for b in case.buses].index("2")
        rec = next(d for d in case.dynamics if d.model == "SERIESINJ")
        rec.params["v_set"] = float(abs(pf.V[k2]))
        case.dynamics.append(DynRecord("TEFSH", "D2", {**shunt, "_attrs": {
            "bus": "2", "target": "sinj.S1"}}))
    return prepare(case, pf=pf)
