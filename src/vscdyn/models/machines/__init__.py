"""Synchronous machine models."""

from . import gencls, genrou, gensal  # noqa: F401  (registers the models)
