"""Case data model, readers and built-in cases."""

from .data import Branch, Bus, Case, DynRecord, Generator, Load, Shunt

__all__ = ["Branch", "Bus", "Case", "DynRecord", "Generator", "Load", "Shunt"]
