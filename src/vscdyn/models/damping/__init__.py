"""Damping controllers for series power-flow controllers (UPFC): the energy-function (Lyapunov)
controller ``TEF`` and the conventional ``POD``; and the ideal series power injector
``SERIESINJ`` on which the energy-function derivation is exact."""

from .pod import POD
from .series_injection import SERIESINJ
from .tef import TEF
from .tef_shunt import TEFSH

__all__ = ["POD", "SERIESINJ", "TEF", "TEFSH"]
