"""Turbine-governor models."""

from . import hygov, ieeeg1, tgov1  # noqa: F401  (registers the models)
