"""Synchronous machine models."""

from . import gencls  # noqa: F401  (registers the model)
