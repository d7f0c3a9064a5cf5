"""How ANDES's dynamic-model parameters map onto vscdyn's (PSS/E-named) model parameters.

vscdyn's models take the PSS/E parameter names of their dyr records (see each model's
``dyr_params``); ANDES names most parameters the same way. This table lists what differs
(full list with reasons in ``docs/andes_conventions.md``, section "Reading ANDES case files"):

=========  ==========================  =================================================
model      ANDES                       vscdyn
=========  ==========================  =================================================
machines   ``M`` (= 2H, machine base)  ``H = M / 2``
machines   ``Sn``                      ``mbase``
machines   ``xq2``                     (none: PSS/E has one X'' = ``xd2``; must equal it)
EXDC2,     ``KF1``                     ``KF``
IEEEX1
ESDC2A,    ``Switch``                  ``SWITCH``
ESDC1A
IEEET1     ``TF``, ``Switch``          ``TF1``, ``SWITCH``
ESST1A     ``UELc``, ``VOSc``          ``UEL``, ``VOS``
HYGOV      ``Dt``, ``Tw``              ``Dturb``, ``TW``
IEEEST     ``busr``                    ``BUSR`` (0 when empty)
=========  ==========================  =================================================

Every other ANDES parameter whose name equals (ignoring case) a parameter of the vscdyn
model is taken as is. Links (``gen``, ``syn``, ``avr``), ``idx``, ``u``, ``name``, ``bus``,
ratings and ``coi`` are bookkeeping, not parameters.

Bases: machine and exciter parameters are on the machine base in both tools. ANDES rates a
turbine-governor on ``Tn`` (the machine's ``Sn`` when empty) and converts its "power"
parameters by ``Tn / Sb`` and its "ipower" ones (droops) by ``Sb / Tn``; vscdyn's governors
are on the machine base, so a given ``Tn`` is converted here by ``Tn / Sn`` (power) and
``Sn / Tn`` (ipower), with the tags listed in :data:`GOV_POWER` and :data:`GOV_IPOWER`.

ANDES parameters that vscdyn does not have are accepted only at their neutral value
(:data:`NEUTRAL`: e.g. ``gammap = 1``, ``kp = 0``); any other value is an error naming the
sheet and row, because the case would be simulated differently.
"""

from __future__ import annotations

from typing import Any

# bookkeeping columns: never parameters
BOOKKEEPING = {"uid", "idx", "u", "name", "bus", "gen", "syn", "avr", "coi", "coi2", "Sn",
               "Vn", "fn", "Tn", "reg", "ree", "line", "subidx", "busf", "ue", "Sg", "Sg2",
               "rego", "rea", "rep", "pll"}

# the field that names the device a record belongs to, by vscdyn model family
LINK = {"machine": "gen", "inverter": "gen", "der": "gen", "reec": "reg", "repc": "ree",
        "exciter": "syn", "governor": "syn", "pss": "avr", "compensator": "avr",
        "drivetrain": "ree", "aerodynamics": "rego", "pitch": "rea", "torque": "rep",
        "shaft": "syn"}

RENAME: dict[str, dict[str, str]] = {
    "EXDC2": {"KF1": "KF"},
    "IEEEX1": {"KF1": "KF"},
    "ESDC2A": {"Switch": "SWITCH"},
    "ESDC1A": {"Switch": "SWITCH"},
    "IEEET1": {"TF": "TF1", "Switch": "SWITCH"},
    "ESST1A": {"UELc": "UEL", "VOSc": "VOS"},
    "HYGOV": {"Dt": "Dturb", "Tw": "TW"},
    "HYGOVDB": {"Dt": "Dturb", "Tw": "TW"},
    "IEEEST": {"busr": "BUSR"},
}

# parameters vscdyn has no counterpart for, with the value at which they change nothing
NEUTRAL: dict[str, dict[str, float | None]] = {
    "machine": {"kp": 0.0, "kw": 0.0, "gammap": 1.0, "gammaq": 1.0},
    "governor": {"wref0": 1.0, "syn2": None},  # syn2: read by the reader for IEEEG1
    "inverter": {"gammap": 1.0, "gammaq": 1.0},
    "der": {"igreg": None},
}

GOV_POWER: dict[str, tuple[str, ...]] = {
    "TGOV1": ("VMAX", "VMIN", "Dt"), "TGOV1N": ("VMAX", "VMIN", "Dt"),
    "IEEEG1": ("K", "PMAX", "PMIN"), "HYGOV": ("GMAX", "GMIN", "VELM", "Dt", "qNL"),
    "TG2": ("pmax", "pmin"), "IEESGO": ("PMAX", "PMIN"), "GAST": ("VMAX", "VMIN", "AT", "Dt"),
    "HYGOV4": ("UO", "UC", "PMAX", "PMIN", "Dturb", "Hdam", "qNL"),
    "TGOV1DB": ("VMAX", "VMIN", "Dt"), "TGOV1NDB": ("VMAX", "VMIN", "Dt"),
    "HYGOVDB": ("GMAX", "GMIN", "VELM", "Dt", "qNL"),
}
GOV_IPOWER: dict[str, tuple[str, ...]] = {
    "TGOV1": ("R",), "TGOV1N": ("R",), "HYGOV": ("R", "r"), "TG2": ("R",), "GAST": ("R",),
    "HYGOV4": ("Rperm", "Rtemp"),
    "TGOV1DB": ("R",), "TGOV1NDB": ("R",), "HYGOVDB": ("R", "r"),
}


class ParamMapError(ValueError):
    """A parameter cannot be mapped; the message names it (the caller adds sheet and row)."""


def number(name: str, v: Any) -> float | None:
    """A parameter value as a float (``None`` when empty); strings holding numbers accepted.
    A boolean (an xlsx TRUE/FALSE cell, a JSON true/false) is accepted only for the status
    ``u`` and the switches named ``...flag``: for any other parameter it is refused rather
    than read as 1 or 0."""
    if v is None:
        return None
    if isinstance(v, bool):
        if name == "u" or name.lower().endswith("flag"):
            return float(v)
        raise ParamMapError(f"parameter {name} = {v!r} is a boolean, not a number")
    if isinstance(v, (int, float)):
        return float(v)
    try:
        return float(str(v).replace("D", "E"))
    except ValueError:
        raise ParamMapError(f"parameter {name} = {v!r} is not a number") from None


def map_params(model: str, family: str, known: set[str], values: dict[str, Any],
               machine_sn: float | None) -> tuple[dict[str, float], list[str]]:
    """vscdyn parameters of one ANDES record, and the ANDES parameters left unused.

    ``known`` is the set of the vscdyn model's parameter names; ``machine_sn`` the MVA rating
    of the machine a governor drives (for its ``Tn`` base).
    """
    rename = RENAME.get(model, {})
    lower: dict[str, str | None] = {}
    for k in sorted(known):  # a name two parameters share up to case maps to neither
        lower[k.lower()] = None if k.lower() in lower else k
    neutral = NEUTRAL.get(family, {})
    out: dict[str, float] = {}
    unused: list[str] = []
    for a, raw in values.items():
        if a in BOOKKEEPING:
            continue
        if a in neutral:
            want = neutral[a]
            if want is None:
                if raw is not None and a == "syn2":
                    raise ParamMapError(f"syn2 = {raw!r}: a second (low-pressure) machine on "
                                        f"this {model} is not supported; vscdyn's governors "
                                        "drive one machine (give each machine its own)")
                if raw is not None:
                    raise ParamMapError(f"parameter {a} = {raw!r} is not supported by vscdyn's "
                                        f"{model} (leave it empty)")
                continue
            got = number(a, raw)
            if got is not None and abs(got - want) > 1e-12:
                raise ParamMapError(f"parameter {a} = {got:g} is not supported by vscdyn "
                                    f"(only {want:g})")
            continue
        if raw is None:
            continue  # empty: the model's default
        # the exact name first: a model may have two that differ only in case (AC8B's KD,
        # the demagnetising factor, and kD, the PID derivative gain)
        target = rename.get(a) or (a if a in known else lower.get(a.lower()))
        if target is None and a.lower() in lower:
            raise ParamMapError(f"parameter {a}: {model} has several parameters of that name "
                                "up to case; give it with the model's own spelling")
        if family == "machine" and a == "M":
            out["H"] = number(a, raw) / 2.0
            continue
        if family == "machine" and a == "xq2":
            continue  # checked against xd2 below
        if target is None:
            unused.append(a)
            continue
        out[target] = number(a, raw)
    if family == "machine":
        if "M" in values and values["M"] is None and "H" in known and "H" not in out:
            raise ParamMapError("parameter M (the inertia 2H, in s on Sn) is empty or NaN; "
                                "give the machine's inertia")
        if values.get("Sn") is not None and "mbase" in known:
            out["mbase"] = number("Sn", values["Sn"])
        xq2, xd2 = number("xq2", values.get("xq2")), out.get("xd2")
        if xq2 is not None and xd2 is not None and abs(xq2 - xd2) > 1e-9:
            raise ParamMapError(f"xq2 = {xq2:g} differs from xd2 = {xd2:g}; vscdyn's {model} "
                                "(as PSS/E's) has one subtransient reactance")
    if family in ("inverter", "der") and "mbase" in known:
        # ANDES rates a converter on its own Sn (100 MVA when empty), not the generator's
        out["mbase"] = number("Sn", values.get("Sn")) or 100.0
    if family == "governor":
        tn = number("Tn", values.get("Tn"))
        if tn and machine_sn and abs(tn - machine_sn) > 1e-9:
            if model not in GOV_POWER:
                raise ParamMapError(f"Tn = {tn:g} MVA differs from the machine's {machine_sn:g}"
                                    f" MVA and the base conversion of {model} is not known")
            k = tn / machine_sn
            for n in GOV_POWER[model]:
                n2 = rename.get(n, n)
                if n2 in out:
                    out[n2] *= k
            for n in GOV_IPOWER.get(model, ()):
                n2 = rename.get(n, n)
                if n2 in out:
                    out[n2] /= k
    return out, unused
