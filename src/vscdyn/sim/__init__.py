"""Simulation: DAE assembly, integrators, events and results."""

from .events import Fault, GeneratorTrip, LineTrip, SetpointStep
from .results import Results
from .simulate import LossOfSynchronism, prepare, simulate

__all__ = ["Fault", "GeneratorTrip", "LineTrip", "LossOfSynchronism", "Results",
           "SetpointStep", "prepare", "simulate"]
