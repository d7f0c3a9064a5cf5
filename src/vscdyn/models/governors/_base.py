"""Common interface of the turbine-governors.

A governor of generator ``g`` (kind ``gov``, instance name = the generator's name) has links
``tm`` -> ``gen.<g>.tm``, to which it adds ``pm - tm0`` (so the machine's mechanical torque
becomes the turbine output ``pm``), and ``omega`` -> ``gen.<g>.omega``. Everything is per unit
on the machine base. ``tm0`` (read from the link at initialisation) and the reference
``pref`` are parameters set by :meth:`init`; each model's docstring states what ``pref``
means for it. The speed deviation is ``dw = omega - 1``.
"""

from __future__ import annotations

import numpy as np

from ..base import Model, Param

BASE_LINKS = ("tm", "omega")
BASE_LINK_ADDRESSES = {"tm": "gen.{gen}.tm", "omega": "gen.{gen}.omega"}
BASE_PARAMS = (
    Param("pref", 0.0, description="reference (set by init; see the model)"),
    Param("tm0", 0.0, description="initial mechanical torque of the machine (set by init)"),
)


class GovernorBase(Model):
    kind = "gov"
    family = "governor"
    init_order = 30
    links = BASE_LINKS
    link_addresses = BASE_LINK_ADDRESSES

    def check_limit(self, what: str, x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
        """Raise InitializationError if the initial value ``x`` is outside ``[lo, hi]``."""
        self.check_initial_limit(what, x, lo, hi, " (pu on the machine base); the turbine "
                                 "cannot deliver the power-flow output")
