"""The package's not-a-knot cubic spline (``analysis/_spline.py``) against SciPy's
``CubicSpline`` (its default end condition is not-a-knot), the independent reference, imported
here only; and against polynomials it must reproduce exactly."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from vscdyn.analysis._signal import resample_uniform
from vscdyn.analysis._spline import cubic_spline


def _grid(kind: str, n: int, rng: np.random.Generator) -> np.ndarray:
    if kind == "uniform":
        return np.linspace(-1.0, 4.0, n)
    return np.cumsum(rng.uniform(0.01, 1.0, n))  # steps differing up to 100:1


@pytest.mark.parametrize("kind", ["uniform", "non-uniform"])
@pytest.mark.parametrize("n", [2, 3, 4, 5, 7, 50, 2001])
def test_matches_scipy_cubic_spline(kind, n):
    rng = np.random.default_rng(n)
    x = _grid(kind, n, rng)
    y = rng.normal(size=n) + np.sin(x)
    # inside, at the knots themselves and beyond both ends (the end polynomials)
    xi = np.concatenate([np.linspace(x[0] - 0.3, x[-1] + 0.3, 1013), x])
    ref = CubicSpline(x, y)(xi)
    got = cubic_spline(x, y, xi)
    assert np.max(np.abs(got - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_simulation_like_record_resampled_as_scipy():
    """A swing-like record with a repeated step size change (as after an event), resampled to
    600 points as the matrix pencil does."""
    t = np.concatenate([np.linspace(0.0, 1.0, 101), np.linspace(1.005, 20.0, 1900)])
    y = 300 + 40 * np.exp(-0.2 * t) * np.cos(2 * np.pi * 0.9 * t) + 0.5 * np.sin(7 * t)
    tu, yu = resample_uniform(t, y, 600)
    assert np.array_equal(tu, np.linspace(0.0, 20.0, 600))
    ref = CubicSpline(t, y)(tu)
    assert np.max(np.abs(yu - ref)) <= 1e-12 * np.max(np.abs(ref))


@pytest.mark.parametrize("kind", ["uniform", "non-uniform"])
def test_reproduces_cubics_exactly(kind):
    """Not-a-knot reproduces any cubic (the conditions hold for the cubic itself)."""
    rng = np.random.default_rng(7)
    x = _grid(kind, 40, rng)
    p = np.polynomial.Polynomial([0.3, -1.2, 0.7, 0.25])
    xi = np.linspace(x[0], x[-1], 333)
    assert np.allclose(cubic_spline(x, p(x), xi), p(xi), rtol=1e-12, atol=1e-12 * abs(p(x)).max())


def test_bad_grids_are_refused():
    with pytest.raises(ValueError, match="strictly increasing"):
        cubic_spline([0.0, 1.0, 1.0, 2.0], [0.0, 1.0, 2.0, 3.0], [0.5])
    with pytest.raises(ValueError, match="equal length"):
        cubic_spline([0.0, 1.0], [0.0], [0.5])


def test_job_imports_no_interpolate_optimize_spatial():
    """The paper job's serial start (the CLI and the study's driver) does not import
    scipy.interpolate, scipy.optimize or scipy.spatial (the job uses none of them)."""
    code = ("import sys, vscdyn.cli; from vscdyn.studies.paper3m import reproduce, runs, _warm;"
            "print(sorted({m.split('.')[1] for m in sys.modules if m.startswith("
            "('scipy.interpolate', 'scipy.optimize', 'scipy.spatial'))}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"
