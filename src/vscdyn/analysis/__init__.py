"""Post-processing of simulation results: modes, swing metrics, CCT, parameter sweeps."""

from .errors import (
    AnalysisError,
    CCTBracketError,
    CCTError,
    MetricError,
    MissingDependencyError,
    ModeEstimationError,
    NoModeInRangeError,
    SignalError,
    SweepError,
    SweepSpecError,
)
from .modes import MatrixPencilFit, Mode, dominant_mode, matrix_pencil, matrix_pencil_fit

__all__ = [
    "AnalysisError",
    "CCTBracketError",
    "CCTError",
    "MetricError",
    "MissingDependencyError",
    "ModeEstimationError",
    "NoModeInRangeError",
    "SignalError",
    "SweepError",
    "SweepSpecError",
    "MatrixPencilFit",
    "Mode",
    "dominant_mode",
    "matrix_pencil",
    "matrix_pencil_fit",
]
