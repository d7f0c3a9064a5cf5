"""Power system stabiliser models."""

from . import ieeest  # noqa: F401  (registers the model)
