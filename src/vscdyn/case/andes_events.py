"""The events of an ANDES case file (Toggle/Toggler, Fault, Alter) as vscdyn events.

See :mod:`vscdyn.case.andes_case` for the mapping. ANDES toggles flip a device's status at
``t``: the first toggle of an in-service line opens it, the second closes it again.
"""

from __future__ import annotations

import warnings
from typing import Any

from .andes_sheets import key as _key

# Alter sources that map onto a vscdyn set point: ANDES source -> (family, vscdyn parameter)
ALTER_SOURCES = {
    "vref0": ("exciter", "exc", "vref"),
    "paux0": ("governor", "gov", "pref"),
    "pref0": ("governor", "gov", "pref"),
}
# Alter sources of a PQ load that do nothing in ANDES's time-domain run with its default PQ
# configuration (p2p = q2q = 0, the load drawn as the impedance computed at initialisation
# from Ppf, Qpf: a later change of Ppf or Qpf is not read again)
INERT_PQ_ALTERS = {"Ppf", "Qpf"}
# where ANDES 2.0.0's governors add ``paux`` (docs/andes_conventions.md section 18): before the
# droop gain, ``(pref + paux - dw) / R`` (a step of ``paux`` is a power step of ``paux / R`` on
# the machine base); in the speed/gate reference, as vscdyn's ``pref`` of these models; the
# others add it to the power (pu on the system base)
PAUX_BEFORE_GAIN = {"TGOV1", "TGOV1DB", "GAST"}
PAUX_SPEED_REFERENCE = {"HYGOV", "HYGOVDB", "HYGOV4"}


def read_events(rd: Any) -> list:
    """The events of the file ``rd`` (an ``andes_case._Reader``) reads, in time order."""
    from ..sim.events import Fault, GeneratorTrip, LineTrip, LoadStep, LoadTrip, SetpointStep

    c = rd.case
    branches = {b.name for b in c.branches}
    loads = {ld.name for ld in c.loads}
    out: list = []
    toggles: dict[str, list[float]] = {}
    load_toggles: dict[str, list[float]] = {}
    motor_toggles: dict[str, list[float]] = {}
    for sheet in ("Toggle", "Toggler"):
        for r in rd.sheets.get(sheet, []):
            if not rd.on(r):
                continue
            model = str(r.values.get("model") or "")
            dev = _key(r.values.get("dev"))
            t = rd.num(r, "t")
            if model == "Line":
                if dev not in branches:
                    raise rd.err(r, f"dev = {dev!r} names no Line in the file")
                toggles.setdefault(dev, []).append(t)
            elif model in ("PQ", "StaticLoad") and dev in loads:
                load_toggles.setdefault(dev, []).append(t)
            elif model.upper() in ("MOTOR3", "MOTOR5") and dev in rd.motors:
                motor_toggles.setdefault(dev, []).append(t)
            elif model not in ("PQ", "StaticLoad", "Motor3", "Motor5") and \
                    dev in rd.owner["machine"]:
                out.append(GeneratorTrip(rd.owner["machine"][dev], t))
            elif model in ("PV", "Slack", "StaticGen") and dev in {g.name for g in c.generators}:
                out.append(GeneratorTrip(dev, t))
            else:
                raise rd.err(r, f"a toggle of {model} {dev!r} is not supported (vscdyn "
                                "switches lines, machines and PQ loads)")
    def at_most_two(what: str, name: str, times: list[float], actions: str) -> None:
        times.sort()
        if len(times) > 2:
            raise rd.err(rd.sheets.get("Toggle", rd.sheets.get("Toggler"))[0],
                         f"{what} {name!r} is toggled {len(times)} times; vscdyn supports "
                         f"{actions}")

    for br, times in toggles.items():
        at_most_two("line", br, times, "an opening and one reclosing")
        out.append(LineTrip(br, times[0], times[1] if len(times) > 1 else None))
    for dev, times in motor_toggles.items():
        on = rd.motors[dev]
        for t in sorted(times):  # each toggle flips the motor's status (ANDES: u = 1 - u)
            on = not on
            out.append(SetpointStep(f"load.{dev}.u", t, value=1.0 if on else 0.0))
    for ld, times in load_toggles.items():
        at_most_two("load", ld, times, "a disconnection and one reconnection")
        load = next(x for x in c.loads if x.name == ld)
        if not load.status:
            # a load out of service that a toggle connects: ANDES's PQ becomes the impedance
            # of its p0, q0 at the power-flow voltage of its bus (docs/andes_conventions.md
            # section 18), which is the LoadStep's impedance
            for k, t in enumerate(times):
                sign = 1.0 if k == 0 else -1.0
                out.append(LoadStep(ld, t, sign * load.p_mw, sign * load.q_mvar))
            continue
        out.append(LoadTrip(ld, times[0], times[1] if len(times) > 1 else None))
    buses = {b.name for b in c.buses}
    for r in rd.sheets.get("Fault", []):
        if not rd.on(r):
            continue
        bus = _key(r.values.get("bus"))
        if bus not in buses:
            raise rd.err(r, f"bus = {bus!r} names no bus in the file")
        t_on = rd.num(r, "tf")
        t_off = rd.num(r, "tc", float("inf"))
        out.append(Fault(bus, t_on, None if t_off == float("inf") else t_off,
                         r=rd.num(r, "rf", 0.0), x=rd.num(r, "xf", 1e-4)))
    offset: dict[str, float] = {}  # a governor's paux0 so far (ANDES starts it at 0)
    alters = sorted((r for r in rd.sheets.get("Alter", []) if rd.on(r)),
                    key=lambda r: rd.num(r, "t"))
    for r in alters:
        src = str(r.values.get("src") or "")
        method = str(r.values.get("method") or "")
        dev = _key(r.values.get("dev"))
        model = str(r.values.get("model") or "")
        if model in ("PQ", "StaticLoad") and dev in loads and src in INERT_PQ_ALTERS:
            warnings.warn(f"{rd.src}: {r.where()}: Alter of PQ {dev!r} {src} changes nothing "
                          "in ANDES's time-domain run with its default PQ configuration (the "
                          "load is the impedance computed from it at t = 0; "
                          "docs/andes_conventions.md section 18): ignored as ANDES does; "
                          "use vscdyn's LoadStep event for a load step", stacklevel=4)
            c.options.setdefault("andes_inert_alters", []).append(str(r.values.get("idx")))
            continue
        m = ALTER_SOURCES.get(src)
        fam_owner = rd.owner.get(m[0], {}) if m else {}
        if m is None or dev not in fam_owner:
            raise rd.err(r, f"Alter of {model} {dev!r} parameter {src!r} has no vscdyn "
                            "counterpart (supported: an exciter's vref0 and a governor's "
                            "paux0/pref0)")
        if rd.num(r, "rand", 0.0) != 0.0:
            raise rd.err(r, "Alter with a random amount (rand = 1) is not supported: ANDES "
                            "draws it from NumPy's unseeded generator, so no run can be "
                            "reproduced; give a fixed amount")
        amount = rd.num(r, "amount")
        if m[0] == "governor":
            amount = _governor_amount(rd, r, model, dev, src, amount, fam_owner[dev])
        target = f"{m[1]}.{fam_owner[dev]}.{m[2]}"
        t = rd.num(r, "t")
        if method == "=" and m[0] == "exciter":
            out.append(SetpointStep(target, t, value=amount))
            continue
        now = offset.get(target, 0.0)
        if method == "+":
            new = now + amount
        elif method == "-":
            new = now - amount
        elif method == "=":  # paux0 set absolutely: a step from what it is now
            new = amount
        else:
            raise rd.err(r, f"Alter method {method!r} on {src} is not supported (use +, - "
                            "or =)")
        offset[target] = new
        out.append(SetpointStep(target, t, delta=new - now))
    out.sort(key=lambda e: e.times()[0])
    return out


def _governor_amount(rd: Any, r: Any, model: str, dev: str, src: str, amount: float,
                     machine: str) -> float:
    """An ANDES Alter of a governor's ``paux0``/``pref0`` as a change of vscdyn's ``pref``."""
    if src == "paux0" and model.upper() in PAUX_SPEED_REFERENCE:
        return amount
    if src == "paux0" and model.upper() in PAUX_BEFORE_GAIN:
        # the droop on the machine base, as the reader mapped it (ANDES's Tn base converted)
        rec = next((d for d in rd.case.dynamics if d.target == machine
                    and d.model.upper() == model.upper()), None)
        droop = float(rec.params.get("R", 0.0)) if rec is not None else 0.0
        if not droop > 0.0:
            raise rd.err(r, f"Alter of {model} {dev!r} paux0: the governor's droop R must be "
                            "positive (ANDES adds paux before the gain 1/R)")
        return amount / droop
    # a power on the system base; vscdyn's pref is pu on the machine base
    return amount * 100.0 / (rd._machine_sn(machine) or 100.0)
