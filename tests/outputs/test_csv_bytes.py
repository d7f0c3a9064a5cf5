"""The CSV writer (``sim/results.py::_write_csv``) writes the bytes of the plain formatting:
each time by ``repr``, each series value by ``numpy.savetxt(fmt="%.10g")`` (the reference,
independent of the writer's shortcut for series that rarely change), whatever the columns
hold: constants, flags that switch a few times, signed zeros, NaN and infinities, values that
switch between fixed and exponent notation."""

from __future__ import annotations

import io

import numpy as np
import pytest

from vscdyn.sim.results import _write_csv


def reference(names: list[str], data: np.ndarray) -> str:
    buf = io.StringIO()
    np.savetxt(buf, data[:, 1:], delimiter=",", fmt="%.10g")
    rows = buf.getvalue().splitlines()
    return ",".join(names) + "\n" + "".join(
        f"{float(t)!r},{row}\n" for t, row in zip(data[:, 0], rows, strict=True))


def written(names: list[str], data: np.ndarray, **kw) -> str:
    buf = io.StringIO()
    _write_csv(buf, names, data, **kw)
    return buf.getvalue()


def table(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.concatenate([np.linspace(0.0, 1.0, n // 2), np.linspace(1.0, 3.7, n - n // 2)])
    flag = (t > 1.3).astype(float) - (t > 2.9)  # 0, 1, 0: switches twice
    cols = [t,
            np.full(n, 1.0), np.full(n, -0.0), np.full(n, 1.23456789012345e-7),  # constants
            flag, np.where(t > 2.0, np.nan, 0.0), np.where(t > 1.5, np.inf, -np.inf),
            np.where(np.arange(n) % 2 == 0, 0.0, -0.0),  # changes at every row
            rng.normal(size=n) * 10.0 ** rng.integers(-12, 14, n),  # fixed and exponent
            np.round(rng.normal(size=n), 3), 1e10 * np.sin(t), 60.0 + 1e-9 * rng.normal(size=n)]
    return np.column_stack(cols)


@pytest.mark.parametrize("max_changes", [0, 1, 2, 16, 10_000])
@pytest.mark.parametrize("n", [1, 2, 7, 400])
def test_same_bytes_as_savetxt(n, max_changes):
    data = table(n, n)
    names = ["t"] + [f"c{i}" for i in range(data.shape[1] - 1)]
    assert written(names, data, max_changes=max_changes) == reference(names, data)


def test_a_simulated_run(kundur_fault):
    """A run's own columns (flags, constants, the event rows' repeated times)."""
    d = kundur_fault[1].to_dict(include_states=True)
    names = list(d)
    data = np.column_stack([d[k] for k in names])
    assert written(names, data) == reference(names, data)


def test_time_only_and_no_rows():
    t = np.array([[0.0], [0.1], [1 / 3]])
    assert written(["t"], t) == "t\n0.0\n0.1\n0.3333333333333333\n"
    assert written(["t", "x"], np.empty((0, 2))) == "t,x\n"
