"""Network: admittance matrix and power flow."""
