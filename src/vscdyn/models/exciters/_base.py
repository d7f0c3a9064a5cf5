"""Common interface of the excitation systems.

An exciter of generator ``g`` (kind ``exc``, instance name = the generator's name) has links

- ``vf`` -> ``gen.<g>.vf``: it adds ``efd - vf0`` to the machine's equation ``0 = vf0 - vf``,
  so that the machine's field voltage becomes the exciter output ``efd``;
- ``vr``, ``vi`` -> the machine's bus voltage (the terminal voltage ``vt = |V|``);
- ``omega`` -> ``gen.<g>.omega`` (used by models with a speed multiplier).

It owns the algebraic variable ``vs`` with ``0 = -vs``; a stabiliser adds its output to that
equation, so ``vs`` is the stabiliser signal summed at the voltage error.
``vf0`` (the machine's initial field voltage, read from the link at initialisation) and the
voltage reference ``vref`` are parameters set by :meth:`init`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..base import NP_OPS, Model, Param, VarView

BASE_LINKS = ("vf", "vr", "vi", "omega")
BASE_LINK_ADDRESSES = {"vf": "gen.{gen}.vf", "vr": "bus.{bus}.vr", "vi": "bus.{bus}.vi",
                       "omega": "gen.{gen}.omega"}
BASE_PARAMS = (
    Param("vref", 1.0, description="voltage reference (set by init)"),
    Param("vf0", 1.0, description="initial field voltage of the machine (set by init)"),
)


class ExciterBase(Model):
    kind = "exc"
    family = "exciter"
    init_order = 20
    links = BASE_LINKS
    link_addresses = BASE_LINK_ADDRESSES

    @staticmethod
    def vt(v: VarView, ops: Any = NP_OPS) -> np.ndarray:
        """Terminal voltage ``|V|`` (arrays, or one instance's floats with ``ops = PY_OPS``)."""
        return ops.sqrt(v.vr * v.vr + v.vi * v.vi)

    def check_limit(self, what: str, x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
        """Raise InitializationError if the initial value ``x`` is outside ``[lo, hi]``."""
        self.check_initial_limit(what, x, lo, hi, "; the exciter cannot hold the power-flow "
                                 "voltage (check the limits or the generator's reactive power)")
