"""The :class:`Bench` record and the hand-made power-flow object the benches build.

The project's power flow (:func:`vscdyn.network.powerflow.power_flow`) knows nothing of converter
devices, so each bench solves its own small steady state *with* the device's draw (the device's
:meth:`operating_point` gives its active power, losses included) and hands
:func:`vscdyn.sim.build.build` an object with the three attributes it reads: ``V`` (complex bus
voltages, case order), ``p_mw`` and ``q_mvar`` (generator powers by name).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..case.data import Case
from ..models.converters.steady import pf_object  # noqa: F401  (re-exported)


@dataclass
class Bench:
    """A built-in test bench: a case with its device, its steady state and named events.

    ``device`` is the address prefix of the converter under test (``"vsc.R1"``); ``rated`` the
    values that "percent of rated" refers to (current in pu of the system base, DC voltage at its
    reference); ``events`` maps scenario names to event lists.
    """

    name: str
    case: Case
    pf: Any
    device: str
    events: dict[str, list] = field(default_factory=dict)
    rated: dict[str, float] = field(default_factory=dict)
    scenario_tf: dict[str, float] = field(default_factory=dict)
    description: str = ""

    def build(self):
        """Models, assembly and initialisation (:func:`vscdyn.sim.build.build`)."""
        from ..sim.build import build, make_models

        return build(self.case, self.pf, make_models(self.case))

    def simulate(self, scenario: str, *, tf: float | None = None, dt: float = 2e-4, **kw):
        """Run one named scenario."""
        from ..sim.simulate import simulate

        if scenario not in self.events:
            raise KeyError(f"bench {self.name}: no scenario {scenario!r}; "
                           f"scenarios: {sorted(self.events)}")
        tf = tf if tf is not None else self.scenario_tf.get(scenario, 0.5)
        return simulate(self.build(), tf, self.events[scenario], dt=dt, **kw)
