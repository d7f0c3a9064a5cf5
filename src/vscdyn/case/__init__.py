"""Case data model, readers and built-in cases."""

from .data import Branch, Bus, Case, DynRecord, Generator, Load, Shunt
from .loader import builtin_names, load_case

__all__ = ["Branch", "Bus", "Case", "DynRecord", "Generator", "Load", "Shunt", "builtin_names",
           "load_case"]
