"""vscdyn: power-system dynamics with VSC devices under energy-function control."""
__version__ = "0.1.0"
