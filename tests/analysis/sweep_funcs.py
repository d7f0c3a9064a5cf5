"""Module-level evaluate functions for the sweep tests (importable by worker processes)."""

from __future__ import annotations

import os
import time
from typing import Any

INTERRUPT_AT: float | None = None  # set by in-process tests


def _log(point: dict[str, Any]) -> None:
    path = os.environ.get("SWEEP_TEST_LOG")
    if path:
        with open(path, "a", encoding="utf-8") as fh:
            fh.write(f"{point['x']!r}\n")


def square(point: dict[str, Any]) -> dict[str, float]:
    """y = x^2 + 2 z, s = x + z (z defaults to 0)."""
    _log(point)
    x, z = point["x"], point.get("z", 0.0)
    if INTERRUPT_AT is not None and x == INTERRUPT_AT:
        raise KeyboardInterrupt
    return {"y": x * x + 2.0 * z, "s": x + z}


def fail_on_three(point: dict[str, Any]) -> dict[str, float]:
    if point["x"] == 3:
        raise ValueError("x = 3 is not allowed")
    if point["x"] == 4:
        return "not a dict"  # type: ignore[return-value]
    return {"y": float(point["x"]) ** 2}


def slow_square(point: dict[str, Any]) -> dict[str, float]:
    time.sleep(float(os.environ.get("SWEEP_TEST_SLEEP", "0.3")))
    _log(point)
    return {"y": point["x"] ** 2}


def worker_pid(point: dict[str, Any]) -> dict[str, float]:
    return {"pid": float(os.getpid()), "threads": float(os.environ.get("OPENBLAS_NUM_THREADS", 0))}
