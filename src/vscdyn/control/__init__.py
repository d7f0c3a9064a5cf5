"""Converter controllers (swappable inner-controller slots) and the blocks they share."""

from .blocks import lag, limit_magnitude, pi_aw
from .inner import (
    CONTROLLERS,
    EnergyFunctionController,
    InnerController,
    PICurrentController,
    added_resistance,
    imc_gains,
)

__all__ = ["CONTROLLERS", "EnergyFunctionController", "InnerController",
           "PICurrentController", "added_resistance", "imc_gains", "lag", "limit_magnitude",
           "pi_aw"]
