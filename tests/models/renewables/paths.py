"""The check that a model's equations, written once, agree on every path: the numpy and
scalar (contract rule 9) residuals, the compiled residual, and the compiled analytic Jacobian
against central differences of the numpy residual, at a perturbed point of a built case."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from vscdyn.models.base import VarView

T = 0.7  # the time of the check (any: the models here do not depend on it)


def perturbed_point(built, seed: int) -> np.ndarray:
    """The initial point moved by about 1e-3 relative and 1e-4 absolute (seeded)."""
    rng = np.random.default_rng(seed)
    z0, nz = built.z0, built.system.nz
    return z0 * (1 + 1e-3 * rng.standard_normal(nz)) + 1e-4 * rng.standard_normal(nz)


def evaluators(built):
    """The compiled evaluator of ``built``'s system, the system left on its numpy path."""
    from vscdyn.compile.evaluator import CompiledEvaluator

    sysm = built.system
    ev = CompiledEvaluator(sysm)
    sysm.evaluator = None
    return sysm, ev


def central(sysm, b, z, t):
    """``dR[j, k, i]`` of one block by central differences of the numpy residual."""
    u0 = z[b.gidx]
    nl, n = u0.shape
    h = 1e-6 * np.maximum(1.0, np.abs(u0))
    dr = np.empty((nl, nl, n))
    for k in range(nl):
        up, dn = u0.copy(), u0.copy()
        up[k] += h[k]
        dn[k] -= h[k]
        dr[:, k, :] = (sysm._local(b, up, t) - sysm._local(b, dn, t)) / (2 * h[k])
    return dr


def check_block(sysm, ev, j: int, z: np.ndarray) -> None:
    """Block ``j``: its scalar residual equals the numpy one (first instance), and its
    compiled Jacobian equals central differences (to the differences' own error)."""
    b, k = sysm.blocks[j], ev.kernels[j]
    m = b.model
    u = z[b.gidx]
    arr = m.residual(VarView(u.copy(), b.pos), T)
    sc = m.residual_scalar(VarView(u[:, 0].copy(), b.pos), m.scalar_params()[0], T)
    for key, val in sc.items():
        assert val == pytest.approx(float(np.asarray(arr[key]).ravel()[0]), abs=1e-12)
    n = m.n
    pos = np.arange(k.rows.size * n, dtype=np.int64).reshape(k.rows.size, n)
    data = np.zeros(k.rows.size * n)
    k.jacobian(np.ascontiguousarray(z), T, b.gidx, data, pos, None)
    jc = np.zeros((b.gidx.shape[0], b.gidx.shape[0], n))
    jc[k.rows, k.cols, :] = data.reshape(k.rows.size, n)
    jr = central(sysm, b, z, T)
    scale = 1.0 + np.abs(jr).max()
    assert np.abs(jc - jr).max() <= 1e-6 * scale, m.name  # central-difference error


def check_paths(built, names, seed: int) -> set[str]:
    """The whole system's compiled residual against the numpy path, then :func:`check_block`
    for every block whose model is in ``names`` (each must have a kernel); the names seen."""
    sysm, ev = evaluators(built)
    z = perturbed_point(built, seed)
    np.testing.assert_allclose(ev.residual(z, T), sysm.residual(z, T), rtol=1e-12, atol=1e-12)
    seen = set()
    for j, b in enumerate(sysm.blocks):
        if b.model.name in names:
            assert j in ev.kernels, b.model.name
            check_block(sysm, ev, j, z)
            seen.add(b.model.name)
    return seen


def quiet_run(case, tf, events=(), dt=0.01):
    """``vscdyn.simulate`` at a fixed step with the readers' and the run's warnings silenced
    (the cases here are ANDES files with models vscdyn notes on reading)."""
    import vscdyn

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return vscdyn.simulate(case, tf, list(events), dt=dt)
