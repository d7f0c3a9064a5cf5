"""Network: admittance matrix and power flow."""

from .powerflow import PowerFlowResult, power_flow

__all__ = ["PowerFlowResult", "power_flow"]
