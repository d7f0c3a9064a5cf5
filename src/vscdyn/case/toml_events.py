"""The ``[[event]]`` tables of the native TOML case format: the events a case file holds.

Each table is one event of :mod:`vscdyn.sim.events`, named by ``type`` (the class name), with
the event's fields as keys::

    [[event]]
    type = "Fault"          # Fault, LineTrip, GeneratorTrip, SetpointStep, LoadTrip, LoadStep
    bus = "7"
    t_on = 1.0
    t_off = 1.083

    [[event]]
    type = "LineTrip"
    branch = "7-8"
    t = 2.0

Read, they are ``case.options["events"]``, as the ANDES and dyr readers give the events of
their files; ``vscdyn sim`` applies those within ``--tf`` before its own ``--fault`` ... options.
Optional fields left out take their defaults. An unknown ``type`` or key, a missing field or a
value of the wrong type raises :class:`~vscdyn.errors.CaseError` naming the table and its line.
The type is looked up in a fixed table (:func:`event_types`): nothing in the file is executed.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from ..errors import CaseError


def event_types() -> dict[str, type]:
    """The event classes a case file may name, by class name."""
    from ..sim.events import Fault, GeneratorTrip, LineTrip, LoadStep, LoadTrip, SetpointStep

    return {c.__name__: c for c in (Fault, LineTrip, GeneratorTrip, SetpointStep, LoadTrip,
                                    LoadStep)}


def _fields(cls: type) -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(cls)}


def _kinds(cls: type) -> dict[str, str]:
    """``"name"`` or ``"number"`` for each field of an event class, from its type hints
    (``str`` and ``float``, optionally ``| None``)."""
    import typing

    out = {}
    for name, hint in typing.get_type_hints(cls).items():
        if name not in {f.name for f in dataclasses.fields(cls)}:
            continue
        args = set(typing.get_args(hint)) - {type(None)} or {hint}
        out[name] = "name" if args == {str} else "number" if args <= {float, int} else "other"
    return out


def read_events(items: list, err) -> list:
    """The events of the ``[[event]]`` array ``items``; ``err(k, msg, key)`` makes the
    CaseError of table ``k`` (0-based) pointing at ``key``'s line."""
    types = event_types()
    out = []
    for k, raw in enumerate(items):
        if not isinstance(raw, dict):
            raise err(k, "must be a table", None)
        kind = raw.get("type")
        if kind not in types:
            raise err(k, f"'type' must be one of {', '.join(types)}, got {kind!r}", "type")
        cls = types[kind]
        fields = _fields(cls)
        kinds = _kinds(cls)
        kw: dict[str, Any] = {}
        for key, value in raw.items():
            if key == "type":
                continue
            if key not in fields:
                raise err(k, f"{kind}: unknown key {key!r}; its keys: {', '.join(fields)}", key)
            kw[key] = _value(err, k, kind, key, value, kinds[key])
        missing = [n for n, f in fields.items() if n not in kw
                   and f.default is dataclasses.MISSING]
        if missing:
            raise err(k, f"{kind}: the key {missing[0]!r} is required", None)
        try:
            out.append(cls(**kw))
        except (TypeError, ValueError) as exc:  # pragma: no cover - the checks above
            raise err(k, f"{kind}: {exc}", None) from None
    return out


def _value(err, k: int, kind: str, key: str, value: Any, t: str) -> Any:
    def bad(expected: str) -> CaseError:
        return err(k, f"{kind}: key {key!r} must be {expected}, got {value!r}", key)

    if t == "name":  # a name: bus, branch, generator, load, or a parameter address
        if isinstance(value, bool) or not isinstance(value, (str, int)):
            raise bad("a name (a string, or an integer bus or element number)")
        return str(value)
    if t == "number":
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise bad("a finite number")
        return float(value)
    raise bad("a value of a known type")  # pragma: no cover - events hold names and numbers


def write_events(events: list, value) -> list[str]:
    """The TOML lines of ``events`` (``value(v, where)`` writes one value)."""
    types = event_types()
    out: list[str] = []
    for k, ev in enumerate(events):
        kind = type(ev).__name__
        if types.get(kind) is not type(ev):
            raise CaseError(f"cannot write event #{k + 1} ({ev!r}): only the events of "
                            f"vscdyn.sim.events have a TOML form ({', '.join(types)})")
        out += ["", "[[event]]", f'type = "{kind}"']
        for f in dataclasses.fields(ev):
            v = getattr(ev, f.name)
            if v is None or (f.default is not dataclasses.MISSING and v == f.default):
                continue
            if isinstance(v, float) and not math.isfinite(v):  # (the reader refuses it)
                raise CaseError(f"cannot write event #{k + 1} ({ev!r}): {f.name} = {v} is "
                                "not finite")
            out.append(f"{f.name} = {value(v, f'event #{k + 1}: {f.name}')}")
    return out
