"""The native TOML case format: read and write.

Layout (units as in :mod:`vscdyn.case.data`; keys are the data classes' field names)::

    [case]
    name = "wscc9"
    base_mva = 100.0
    freq_hz = 60.0
    description = "..."

    [options]                      # optional, free-form
    variants = ["classical"]

    [[bus]]
    name = "1"
    kind = "slack"                 # PQ, PV, slack or isolated
    v = 1.04

    [[load]]       name, bus, p_mw, q_mvar, ip_mw, iq_mvar, yp_mw, yq_mvar, status
    [[shunt]]      name, bus, g_mw, b_mvar, status
    [[generator]]  name, bus, p_mw, q_mvar, v_set, q_min, q_max, p_min, p_max, mbase, ...
    [[branch]]     name, from_bus, to_bus, r, x, b, tap, shift, rate_mva, status, transformer

    [[dynamic]]
    model = "GENCLS"
    target = "1_1"
    params = { H = 23.64, D = 0.0 }
    variants = ["classical"]       # optional: only in these variants (see below)

    [[device]]                     # free-form tables (converters), kept as dicts
    type = "UPFC"

    [[event]]                      # the events the case holds (vscdyn.case.toml_events)
    type = "Fault"
    bus = "7"
    t_on = 1.0
    t_off = 1.083

**Variants.** ``[options] variants`` names the variants of a case; the first is the default.
A ``[[dynamic]]`` record with a ``variants`` key (a list of those names, or one name) belongs
to those variants only; a record without it belongs to all. Reading selects the records of one
variant (``variant=`` of :func:`parse_toml` / :func:`read_toml`, else the default), so that one
file holds, e.g., the classical and the detailed dynamics of one network. The written case is
the selected one (its records carry no ``variants`` key).

Omitted keys take the data classes' defaults. Names may be written as integers (``bus = 5``).
Unknown keys and wrong types raise :class:`~vscdyn.errors.CaseError` naming the file, the
table (with its line) and the key. The writer emits only non-default values, so that a written
case reads back equal to the original.
"""

from __future__ import annotations

import dataclasses
import math
import re
import sys
from pathlib import Path
from typing import Any

from ..errors import CaseError
from .data import BUS_TYPES, Branch, Bus, Case, DynRecord, Generator, Load, Shunt
from .toml_events import read_events, write_events

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

_TABLES: dict[str, type] = {"bus": Bus, "load": Load, "shunt": Shunt, "generator": Generator,
                            "branch": Branch}
_REQUIRED = {"bus": ("name",), "load": ("name", "bus"), "shunt": ("name", "bus"),
             "generator": ("name", "bus"), "branch": ("name", "from_bus", "to_bus"),
             "dynamic": ("model", "target")}
_NAME_KEYS = {"name", "bus", "from_bus", "to_bus", "target"}
_CASE_KEYS = ("name", "base_mva", "freq_hz", "description")
_TOP = ("case", "options", *_TABLES, "dynamic", "device", "event")
_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


# ---------------------------------------------------------------------- reading
def _header_lines(text: str, table: str) -> list[int]:
    pat = re.compile(r"^\s*\[\[\s*" + re.escape(table) + r"\s*\]\]")
    return [i for i, s in enumerate(text.splitlines(), 1) if pat.match(s)]


class _Ctx:
    def __init__(self, text: str, src: str):
        self.text = text
        self.src = src
        self._lines: dict[str, list[int]] = {}

    def line(self, table: str, k: int | None) -> int | None:
        if k is None:
            pat = re.compile(r"^\s*\[\s*" + re.escape(table) + r"\s*\]")
            found = [i for i, s in enumerate(self.text.splitlines(), 1) if pat.match(s)]
            return found[0] if found else None
        lines = self._lines.setdefault(table, _header_lines(self.text, table))
        return lines[k] if k < len(lines) else None

    def key_line(self, table: str, k: int | None, key: str) -> int | None:
        """The line of ``key = ...`` inside the table (else the table's header line)."""
        start = self.line(table, k)
        if start is None:
            return None
        lines = self.text.splitlines()
        pat = re.compile(r"^\s*[\"']?" + re.escape(key) + r"[\"']?\s*=")
        for i in range(start, len(lines)):
            if lines[i].lstrip().startswith("["):
                break
            if pat.match(lines[i]):
                return i + 1
        return start

    def err(self, table: str, k: int | None, msg: str, key: str | None = None) -> CaseError:
        where = f"[[{table}]] #{k + 1}" if k is not None else f"[{table}]"
        line = self.key_line(table, k, key) if key else self.line(table, k)
        return CaseError(f"{where}: {msg}", self.src, line)


def _convert(ctx: _Ctx, table: str, k: int | None, key: str, value: Any, ftype: Any) -> Any:
    """Check ``value`` against the field type (given as a string annotation)."""
    t = str(ftype)

    def bad(expected: str) -> CaseError:
        return ctx.err(table, k, f"key {key!r} must be {expected}, got {value!r} "
                                 f"({type(value).__name__})", key)

    if key in _NAME_KEYS:
        if isinstance(value, bool) or not isinstance(value, (str, int)):
            raise bad("a string (or an integer bus number)")
        return str(value)
    if t == "float":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad("a number")
        return float(value)
    if t == "bool":
        if isinstance(value, bool):
            return value
        if isinstance(value, int) and value in (0, 1):
            return bool(value)
        raise bad("true or false")
    if t.startswith("int"):
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad("an integer")
        return value
    if t == "str":
        if not isinstance(value, str):
            raise bad("a string")
        return value
    if t.startswith("dict"):
        if not isinstance(value, dict):
            raise bad("a table")
        return dict(value)
    return value  # pragma: no cover - no other field types


def _element(ctx: _Ctx, table: str, k: int, raw: Any, cls: type) -> Any:
    if not isinstance(raw, dict):
        raise ctx.err(table, k, "must be a table")
    fields = {f.name: f for f in dataclasses.fields(cls)
              if not (cls is DynRecord and f.name in ("source", "line"))}
    for key in _REQUIRED.get(table, ()):
        if key not in raw:
            raise ctx.err(table, k, f"the key {key!r} is required")
    kw: dict[str, Any] = {}
    for key, value in raw.items():
        if key not in fields:
            raise ctx.err(table, k, f"unknown key {key!r}; known keys: {', '.join(fields)}", key)
        kw[key] = _convert(ctx, table, k, key, value, fields[key].type)
    if table == "bus" and "kind" in kw:
        low = {b.lower(): b for b in BUS_TYPES}
        if kw["kind"].lower() not in low:
            raise ctx.err(table, k, f"kind {kw['kind']!r} is not one of {', '.join(BUS_TYPES)}",
                          "kind")
        kw["kind"] = low[kw["kind"].lower()]
    return cls(**kw)


def _record_variants(ctx: _Ctx, k: int, raw: Any, known: list) -> list[str] | None:
    """The ``variants`` key of ``[[dynamic]]`` #k (removed from ``raw``), checked."""
    if not isinstance(raw, dict) or "variants" not in raw:
        return None
    tags = raw.pop("variants")
    if isinstance(tags, str):
        tags = [tags]
    if not isinstance(tags, list) or not tags or not all(isinstance(t, str) for t in tags):
        raise ctx.err("dynamic", k, f"key 'variants' must be a variant name or a non-empty list "
                                    f"of them, got {tags!r}", "variants")
    for t in tags:
        if t not in known:
            raise ctx.err("dynamic", k, f"variant {t!r} is not declared in [options] variants "
                                        f"({', '.join(map(str, known)) or 'none'})", "variants")
    return tags


def parse_toml(text: str, source: str = "<toml>", variant: str | None = None) -> Case:
    """Parse the text of a TOML case; ``source`` names it in messages.

    ``variant`` selects the dynamic records of that variant (default: the first one declared in
    ``[options] variants``; see the module docstring).
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise CaseError(f"invalid TOML: {e}", source) from None
    ctx = _Ctx(text, source)
    for key in data:
        if key not in _TOP:
            raise CaseError(f"unknown top-level table {key!r}; known: {', '.join(_TOP)}", source)
    head = data.get("case", {})
    if not isinstance(head, dict):
        raise CaseError("'case' must be a table [case]", source)
    ftypes = {f.name: f.type for f in dataclasses.fields(Case)}
    kw: dict[str, Any] = {}
    for key, value in head.items():
        if key not in _CASE_KEYS:
            raise ctx.err("case", None, f"unknown key {key!r}; known keys: "
                                        f"{', '.join(_CASE_KEYS)}", key)
        kw[key] = _convert(ctx, "case", None, key, value, ftypes[key])
    kw.setdefault("name", Path(source).stem)
    case = Case(**kw, source=source)
    opts = data.get("options", {})
    if not isinstance(opts, dict):
        raise CaseError("'options' must be a table [options]", source)
    case.options = dict(opts)
    if "events" in opts:
        raise ctx.err("options", None, "events are written as [[event]] tables (type = "
                      "\"Fault\", bus = ..., t_on = ...), not as an options key", "events")
    known = opts.get("variants", [])
    if not isinstance(known, list):
        raise ctx.err("options", None, "key 'variants' must be a list of names", "variants")
    if variant is not None and variant not in known:
        raise CaseError(f"no variant {variant!r}; the variants: "
                        f"{', '.join(map(str, known)) or 'none'}", source)
    chosen = variant if variant is not None else (known[0] if known else None)
    for table, cls in _TABLES.items():
        items = _array(ctx, data, table)
        out = getattr(case, table + ("es" if table in ("bus", "branch") else "s"))
        out.extend(_element(ctx, table, k, raw, cls) for k, raw in enumerate(items))
    for k, raw in enumerate(_array(ctx, data, "dynamic")):
        raw = dict(raw) if isinstance(raw, dict) else raw
        tags = _record_variants(ctx, k, raw, known)
        rec = _element(ctx, "dynamic", k, raw, DynRecord)
        rec.source, rec.line = source, ctx.line("dynamic", k)
        if tags is None or chosen in tags:
            case.dynamics.append(rec)
    for k, raw in enumerate(_array(ctx, data, "device")):
        if not isinstance(raw, dict):
            raise ctx.err("device", k, "must be a table")
        case.devices.append(dict(raw))
    events = read_events(_array(ctx, data, "event"),
                         lambda k, msg, key: ctx.err("event", k, msg, key))
    if events:
        case.options["events"] = events
    return case


def _array(ctx: _Ctx, data: dict, table: str) -> list:
    items = data.get(table, [])
    if not isinstance(items, list):
        raise CaseError(f"{table!r} must be an array of tables, written [[{table}]]", ctx.src)
    return items


def read_toml(path: str | Path, variant: str | None = None) -> Case:
    """Read a TOML case file (not yet validated); ``variant`` as in :func:`parse_toml`."""
    from .._io.text import read_utf8

    p = Path(path)
    text = read_utf8(p, CaseError, "case file")
    return parse_toml(text, str(p), variant)


# ---------------------------------------------------------------------- writing
def _key(k: str) -> str:
    return k if _BARE.match(k) else _str(k)


def _str(s: str) -> str:
    out = s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
    out = "".join(c if ord(c) >= 0x20 and c != "\x7f" else f"\\u{ord(c):04x}" for c in out)
    return f'"{out}"'


def _value(v: Any, where: str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return _str(v)
    if isinstance(v, int) and not isinstance(v, bool):
        return str(v)
    if hasattr(v, "item") and not isinstance(v, (list, tuple, dict)):  # numpy scalar
        return _value(v.item(), where)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x, where) for x in v) + "]"
    if isinstance(v, dict):
        if not v:
            return "{}"
        return "{ " + ", ".join(f"{_key(str(k))} = {_value(x, where)}" for k, x in v.items()) + " }"
    raise CaseError(f"cannot write {where}: value {v!r} of type {type(v).__name__} has no TOML "
                    "form")


def dumps_toml(case: Case, header: str = "") -> str:
    """The case as TOML text (see the module docstring for the layout); ``header`` is written
    first as comment lines."""
    out = [f"# {line}".rstrip() for line in header.splitlines()] + ["[case]"]
    for key in _CASE_KEYS:
        out.append(f"{key} = {_value(getattr(case, key), 'case.' + key)}")
    opts = {k: v for k, v in case.options.items() if k != "events"}
    if opts:
        out += ["", "[options]"]
        out += [f"{_key(k)} = {_value(v, 'options.' + k)}" for k, v in opts.items()]
    for table, cls in _TABLES.items():
        items = getattr(case, table + ("es" if table in ("bus", "branch") else "s"))
        keep = set(_REQUIRED[table]) | ({"kind"} if table == "bus" else set())
        for el in items:
            out += ["", f"[[{table}]]"]
            for f in dataclasses.fields(cls):
                v = getattr(el, f.name)
                if v is None or (f.name not in keep and v == f.default):
                    continue
                out.append(f"{f.name} = {_value(v, f'{table} {el.name!r}: {f.name}')}")
    for rec in case.dynamics:
        out += ["", "[[dynamic]]", f"model = {_str(rec.model)}", f"target = {_str(rec.target)}",
                f"params = {_value(rec.params, f'dynamic {rec.model} {rec.target}')}"]
    for k, dev in enumerate(case.devices):
        out += ["", "[[device]]"]
        out += [f"{_key(str(a))} = {_value(v, f'device #{k + 1}: {a}')}" for a, v in dev.items()]
    out += write_events(list(case.options.get("events", [])), _value)
    return "\n".join(out) + "\n"


def write_toml(case: Case, path: str | Path, header: str = "") -> None:
    """Write the case to ``path`` as TOML (atomically), ``header`` as comment lines."""
    from .._io import atomic_write

    text = dumps_toml(case, header)
    atomic_write(path, lambda fh: fh.write(text))
