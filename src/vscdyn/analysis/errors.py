"""Exceptions raised by :mod:`vscdyn.analysis`.

Every error message names the offending input and says what to do about it.  All
exceptions derive from :class:`AnalysisError` (itself a :class:`ValueError`), so a caller
can catch the whole family with one ``except`` clause.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from ..errors import VscdynError

__all__ = [
    "AnalysisError",
    "SignalError",
    "ModeEstimationError",
    "NoModeInRangeError",
    "MetricError",
    "CCTError",
    "CCTBracketError",
    "SweepSpecError",
    "SweepError",
    "MissingDependencyError",
    "optional_import",
]


class AnalysisError(VscdynError, ValueError):
    """Base class of all errors raised by :mod:`vscdyn.analysis` (a :class:`VscdynError`, so the
    command line reports it as one clear line)."""


class SignalError(AnalysisError):
    """An input time series is malformed (shape, NaN, non-monotonic time, too short)."""


class ModeEstimationError(AnalysisError):
    """The matrix pencil could not estimate modes from the given signal."""


class NoModeInRangeError(ModeEstimationError):
    """No estimated mode lies in the requested frequency range."""


class MetricError(AnalysisError):
    """A swing metric cannot be computed from the given record."""


class CCTError(AnalysisError):
    """Critical-clearing-time computation failed (bad arguments or model)."""


class CCTBracketError(CCTError):
    """The bisection bracket does not contain a stable/unstable transition."""


class SweepSpecError(AnalysisError):
    """A sweep specification is invalid; raised before any point is evaluated."""


class SweepError(AnalysisError):
    """A sweep cannot be run (bad output directory, unpicklable function, ...)."""


class MissingDependencyError(ImportError):
    """An optional dependency needed by the requested feature is not installed."""


def optional_import(module: str, feature: str, extra: str) -> ModuleType:
    """Import an optional dependency lazily, or raise a helpful error.

    Parameters
    ----------
    module:
        Importable module name, e.g. ``"distributed"``.
    feature:
        What the caller wanted to do, used in the message.
    extra:
        Name of the ``pip install vscdyn[extra]`` extra that provides it.
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise MissingDependencyError(
            f"{feature} needs the optional package '{module}', which is not installed; "
            f"install it with `pip install vscdyn[{extra}]` (or `pip install {module}`)."
        ) from exc
