"""Post-processing of simulation results: modes, swing metrics, CCT, parameter sweeps."""

from .cct import CCTSearch, EqualAreaResult, critical_clearing_time, smib_equal_area_cct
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
from .metrics import (
    SettlingResult,
    SwingExcursion,
    fault_dip,
    first_negative_swing,
    p0,
    reduction_pct,
    settling_time,
    swing_metrics,
)
from .modes import MatrixPencilFit, Mode, dominant_mode, matrix_pencil, matrix_pencil_fit

__all__ = [
    "CCTSearch",
    "EqualAreaResult",
    "critical_clearing_time",
    "smib_equal_area_cct",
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
    "SettlingResult",
    "SwingExcursion",
    "fault_dip",
    "first_negative_swing",
    "p0",
    "reduction_pct",
    "settling_time",
    "swing_metrics",
]
