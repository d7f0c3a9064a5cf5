"""Excitation system models."""

from . import dc, sexs  # noqa: F401  (registers the models)
