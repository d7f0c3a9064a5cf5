"""The command line's options that describe events (``--fault``, ``--trip-line``,
``--trip-gen``, ``--step``), read into the API's event objects with one-line errors naming
the option."""

from __future__ import annotations

from .errors import VscdynError


def parse_fault(text: str):
    """``--fault BUS,T_ON,T_OFF[,R,X]`` -> :class:`vscdyn.sim.events.Fault`."""
    from .sim.events import Fault

    parts = text.split(",")
    if len(parts) not in (3, 5):
        raise VscdynError(f"--fault {text!r}: expected BUS,T_ON,T_OFF or BUS,T_ON,T_OFF,R,X")
    try:
        nums = [float(p) for p in parts[1:]]
    except ValueError:
        raise VscdynError(f"--fault {text!r}: times and impedance must be numbers") from None
    if len(nums) == 4:
        return Fault(bus=parts[0], t_on=nums[0], t_off=nums[1], r=nums[2], x=nums[3])
    return Fault(bus=parts[0], t_on=nums[0], t_off=nums[1])


def _numbers(opt: str, text: str, fields: str, n_min: int, n_max: int) -> tuple[str, list]:
    """``NAME,x1[,x2...]`` -> (NAME, [floats]) with a one-line error naming the option."""
    parts = [p.strip() for p in text.split(",")]
    if not (n_min + 1 <= len(parts) <= n_max + 1) or not parts[0]:
        raise VscdynError(f"{opt} {text!r}: expected {fields}")
    try:
        return parts[0], [float(p) for p in parts[1:]]
    except ValueError:
        raise VscdynError(f"{opt} {text!r}: expected {fields}, with numbers after the "
                          "name") from None


def events_of(args) -> list:
    """The events of ``sim``'s options, as the API's event objects."""
    from .sim.events import GeneratorTrip, LineTrip, SetpointStep

    events = [parse_fault(f) for f in args.fault or []]
    for text in args.trip_line or []:
        name, x = _numbers("--trip-line", text, "NAME,T or NAME,T,T_RECLOSE", 1, 2)
        events.append(LineTrip(name, t=x[0], t_reclose=x[1] if len(x) > 1 else None))
    for text in args.trip_gen or []:
        name, x = _numbers("--trip-gen", text, "NAME,T", 1, 1)
        events.append(GeneratorTrip(name, t=x[0]))
    for text in args.step or []:
        parts = [p.strip() for p in text.split(",")]
        if len(parts) == 3 and parts[2].startswith("="):
            name, x = _numbers("--step", ",".join([parts[0], parts[1], parts[2][1:]]),
                               "PATH,T,DELTA or PATH,T,=VALUE", 2, 2)
            events.append(SetpointStep(name, t=x[0], value=x[1]))
        else:
            name, x = _numbers("--step", text, "PATH,T,DELTA or PATH,T,=VALUE", 2, 2)
            events.append(SetpointStep(name, t=x[0], delta=x[1]))
    return events
