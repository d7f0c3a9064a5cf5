"""The ctypes binding to KLU (``vscdyn.compile.klu_ctypes``) and the LU of ``linsolve`` on it,
against scipy's dense and sparse solvers and KLU's documented defaults."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
import scipy.sparse as sp

from vscdyn.compile import kernels, klu_ctypes, linsolve

pytestmark = pytest.mark.skipif(klu_ctypes.load() is None,
                                reason=f"no direct KLU ({klu_ctypes.why_not()})")


def _matrix(n: int, seed: int, density: float = 0.05) -> sp.csc_matrix:
    """A random non-symmetric sparse matrix with a dominant diagonal (well conditioned)."""
    rng = np.random.default_rng(seed)
    A = sp.random(n, n, density=density, random_state=rng, format="csc")
    A = (A + sp.diags(2.0 + rng.random(n))).tocsc()
    A.sort_indices()
    return A


def test_common_layout_is_klu_1_3():
    """The values klu_defaults writes (KLU's user guide and klu_defaults.c), read back
    through the struct: a wrong layout reads other fields' bytes here."""
    lib = klu_ctypes.load()
    c = klu_ctypes._fresh_common()
    assert lib.klu_defaults(ctypes.byref(c)) == 1
    assert (c.tol, c.memgrow, c.initmem_amd, c.initmem, c.maxwork) == (0.001, 1.2, 1.2, 10, 0)
    assert (c.btf, c.ordering, c.scale, c.halt_if_singular) == (1, 0, 2, 1)
    assert not c.user_order and not c.user_data
    assert (c.status, c.structural_rank, c.numerical_rank, c.noffdiag) == (0, -1, -1, -1)
    assert (c.flops, c.rcond, c.condest, c.rgrowth) == (-1, -1, -1, -1)
    assert (c.memusage, c.mempeak) == (0, 0)
    assert c._spare == b"\xa5" * len(c._spare)  # nothing written past the struct's end


@pytest.mark.parametrize("ordering", ["amd", "colamd", "metis"])
def test_solve_matches_scipy(ordering):
    if ordering == "metis" and not klu_ctypes.metis_available():
        pytest.skip("pymetis not installed")
    A = _matrix(300, 1)
    pat = linsolve.KLUPattern(300, A.indices, A.indptr, ordering)
    b = np.random.default_rng(2).standard_normal(300)
    x = pat.factor(A.data).solve(b)
    ref = np.linalg.solve(A.toarray(), b)
    assert np.max(np.abs(x - ref)) <= 1e-12 * np.max(np.abs(ref))
    assert np.max(np.abs(A @ x - b)) <= 1e-12 * np.max(np.abs(b))


def test_refactor_after_a_value_change_and_held_factors_stay_valid():
    A1 = _matrix(200, 3)
    pat = linsolve.KLUPattern(200, A1.indices, A1.indptr)
    b = np.random.default_rng(4).standard_normal(200)
    f1 = pat.factor(A1.data)
    mats = [A1]
    held = f1
    for k in range(4):  # each new factorisation while the previous one is held
        A = A1.copy()
        A.data = A1.data * (1.0 + 0.1 * np.random.default_rng(10 + k).random(A1.nnz))
        f = pat.factor(A.data)
        mats.append(A)
        assert np.allclose(A @ f.solve(b), b, rtol=0, atol=1e-12)
        held = f  # (the factor before this one is released here)
    assert pat.counts["refactor"] >= 2 and pat.counts["rejected"] == 0
    assert np.allclose(mats[-1] @ held.solve(b), b, rtol=0, atol=1e-12)
    assert np.allclose(A1 @ f1.solve(b), b, rtol=0, atol=1e-12)  # f1 never refactored


def test_refactor_rejected_when_the_old_pivots_are_unsound():
    """A 2x2 block factored with diagonal pivots, then values for which the (1,1) pivot is
    tiny (growth 1e12) or zero: the pattern factors afresh with row interchanges."""
    indptr, indices = np.array([0, 2, 4]), np.array([0, 1, 0, 1])
    b = np.array([1.0, 2.0])
    for a11 in (1e-12, 0.0):
        pat = linsolve.KLUPattern(2, indices, indptr)
        pat.factor(np.array([2.0, 1.0, 1.0, 2.0]))  # released at once: its factors are free
        vals = np.array([a11, 1.0, 1.0, 1.0])  # [[a11, 1], [1, 1]] (CSC by columns)
        x = pat.factor(vals).solve(b)
        ref = np.linalg.solve(np.array([[a11, 1.0], [1.0, 1.0]]), b)
        assert np.allclose(x, ref, rtol=1e-14, atol=0)
        assert pat.counts == {"factor": 2, "refactor": 0, "rejected": 1}
    # new values on the interchanged pivots, sound for them: refactored
    pat.factor(np.array([2.0, 1.0, 1.0, 3.0]))
    assert pat.counts["refactor"] == 1


def test_singular_matrix_raises_the_runtime_error_the_integrator_expects():
    indptr, indices = np.array([0, 2, 4]), np.array([0, 1, 0, 1])
    pat = linsolve.KLUPattern(2, indices, indptr)
    with pytest.raises(RuntimeError, match="singular"):
        pat.factor(np.array([1.0, 2.0, 2.0, 4.0]))
    pat.factor(np.array([1.0, 2.0, 3.0, 4.0]))
    with pytest.raises(RuntimeError, match="singular"):  # after a refactor meets a zero pivot
        pat.factor(np.array([1.0, 2.0, 2.0, 4.0]))


def test_one_by_one_and_empty_pattern():
    f = linsolve.KLUPattern(1, np.array([0]), np.array([0, 1])).factor(np.array([4.0]))
    assert f.solve(np.array([2.0])).tolist() == [0.5]
    e = linsolve.KLUPattern(0, np.zeros(0, int), np.array([0])).factor(np.zeros(0))
    assert e.solve(np.zeros(0)).shape == (0,)


def test_kvxopt_binding_is_the_fallback(monkeypatch, capsys):
    pytest.importorskip("kvxopt")
    A = _matrix(50, 5)
    monkeypatch.setenv("VSCDYN_KLU", "kvxopt")
    assert isinstance(linsolve.klu_pattern(50, A.indices, A.indptr), linsolve.KvxoptKLUPattern)
    monkeypatch.delenv("VSCDYN_KLU")
    assert isinstance(linsolve.klu_pattern(50, A.indices, A.indptr), linsolve.KLUPattern)
    # the library not found: kvxopt's binding, and a note once
    monkeypatch.setattr(klu_ctypes, "_tried", False)
    monkeypatch.setattr(klu_ctypes, "_lib", None)
    monkeypatch.setattr(klu_ctypes, "library_path", lambda: None)
    monkeypatch.delenv("VSCDYN_NOTED_KLU_CTYPES", raising=False)
    monkeypatch.setattr(kernels, "_NOTES", set())
    monkeypatch.setattr(kernels.multiprocessing, "parent_process", lambda: None)
    for _ in range(2):
        p = linsolve.klu_pattern(50, A.indices, A.indptr)
        assert isinstance(p, linsolve.KvxoptKLUPattern)
    b = np.ones(50)
    assert np.allclose(A @ p.factor(A.data).solve(b), b, rtol=0, atol=1e-12)
    err = capsys.readouterr().err
    assert err.count("cannot be called directly") == 1, err
    assert klu_ctypes.load() is None and "no libklu" in klu_ctypes.why_not()


def test_arrays_handed_to_klu_are_checked():
    """KLU reads the values and the right-hand side through raw pointers: too few values, an
    integer array or a short right-hand side is refused before the call (it would read past
    the buffer, or reinterpret the bits)."""
    A = _matrix(50, 3)
    pat = linsolve.KLUPattern(50, A.indices, A.indptr)
    sym = pat._sym
    with pytest.raises(ValueError, match=f"{A.nnz} entries"):
        klu_ctypes.Numeric(sym, A.data[:-1].copy())
    with pytest.raises(ValueError, match="float64"):
        klu_ctypes.Numeric(sym, A.data.astype(np.int64))
    num = klu_ctypes.Numeric(sym, np.ascontiguousarray(A.data))
    with pytest.raises(ValueError, match="length 50"):
        num.solve_inplace(np.zeros(49))
    with pytest.raises(ValueError, match="entries"):
        num.refactor(A.data[:10].copy())
    b = np.ones(50)
    num.solve_inplace(b)  # the right arrays still work
    assert np.allclose(A @ b, 1.0)
