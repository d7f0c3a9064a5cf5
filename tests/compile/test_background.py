"""Deferred kernels (``kernels.defer_uncached``) and the background compilers
(``vscdyn.compile.background``): a deferred model stays on the numpy path for the whole
process; a compiler fills the cache and exits once detached, and exits at once, compiling
nothing, when the process that started it goes without detaching it."""

from __future__ import annotations

import time

import pytest

pytest.importorskip("numba")

from vscdyn.compile import background, kernels  # noqa: E402


def _tiny(tmp_path, monkeypatch, tag: str):
    monkeypatch.setenv("VSCDYN_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(kernels, "DEFERRED", {})
    src = ('from numba import njit\n\n\n@njit(cache=True)\ndef f(x):\n'
           f'    return 3.0 * x + {len(str(tmp_path))}.0\n')
    return kernels.load(tag, f"t{abs(hash(str(tmp_path))) % 10**8}", src).f


def test_a_deferred_kernel_stays_on_the_numpy_path_for_the_process(tmp_path, monkeypatch):
    fn = _tiny(tmp_path, monkeypatch, "defer")
    call = [(fn, 1.5)]
    assert not kernels.uncached(call)  # by default: compiled when first called
    with kernels.defer_uncached():
        assert kernels.uncached(call)
    assert list(kernels.DEFERRED) == [f"{fn.py_func.__module__}.f"]
    # after the block too, even once the kernel is compiled and cached (by a background
    # compiler): one path per model for the whole job
    assert fn(1.5) == 4.5 + len(str(tmp_path)) and kernels.is_cached(fn)
    assert kernels.uncached(call)


def test_background_compiles_into_the_cache_and_exits_when_detached(tmp_path, monkeypatch):
    fn = _tiny(tmp_path, monkeypatch, "bgdone")
    assert not kernels.is_cached(fn)
    bg = background.start([(fn, 1.5)], tmp_path, processes=2)
    assert bg is not None and len(bg.pids) == 1 and bg.n_kernels == 1
    bg.detach()
    assert bg.procs[0].wait(timeout=120) == 0
    assert kernels.is_cached(fn)  # numba's index beside the generated module
    assert not list(tmp_path.glob("background-*"))  # the manifest is removed


def test_background_exits_at_once_without_detach(tmp_path, monkeypatch):
    fn = _tiny(tmp_path, monkeypatch, "bggone")
    bg = background.start([(fn, 1.5)], tmp_path)
    t0 = time.monotonic()
    bg.procs[0].stdin.close()  # the starter is gone (closed, interrupted or killed)
    assert bg.procs[0].wait(timeout=10) == 0
    assert time.monotonic() - t0 < 5
    assert not kernels.is_cached(fn)  # it stopped before compiling


def test_stop_ends_them(tmp_path, monkeypatch):
    fn = _tiny(tmp_path, monkeypatch, "bgstop")
    bg = background.start([(fn, 1.5)], tmp_path)
    bg.stop()
    assert all(p.poll() is not None for p in bg.procs)


def test_nothing_to_compile_starts_nothing(tmp_path):
    assert background.start([], tmp_path) is None


def test_a_forked_worker_does_not_keep_a_compiler_alive(tmp_path):
    """A process forked from the starter (a job pool's worker) closes its copy of the
    compilers' pipes: when the starter stops a compiler, or goes, the compiler sees its pipe
    close at once, not when the last worker exits."""
    import os
    import subprocess
    import sys

    if not hasattr(os, "fork"):
        pytest.skip("no fork here")
    # a stand-in compiler: it waits for its standard input to close
    p = subprocess.Popen([sys.executable, "-c", "import sys; sys.stdin.buffer.read()"],
                         stdin=subprocess.PIPE)
    bg = background.Background([p], 1)
    pid = os.fork()
    if pid == 0:  # the "worker": holds on for 20 s
        time.sleep(20.0)
        os._exit(0)
    try:
        t0 = time.monotonic()
        p.stdin.close()  # the starter's end closed (as when it ends)
        p.wait(timeout=10.0)
        assert time.monotonic() - t0 < 5.0  # not the worker's 20 s
    finally:
        os.kill(pid, 9)
        os.waitpid(pid, 0)
        bg._release()


def test_compilers_stay_in_the_callers_session(tmp_path, monkeypatch):
    """The compilers run in the job's session: with the kernel's autogroup scheduling (one
    group per session), a session of their own would take half the CPU from the job however
    low their priority (a first run then took 25 s instead of 10)."""
    import os

    if not hasattr(os, "getsid"):
        pytest.skip("no sessions here")
    fn = _tiny(tmp_path, monkeypatch, "bgsession")
    bg = background.start([(fn, 1.5)], tmp_path, processes=1)
    assert bg is not None
    try:
        assert [os.getsid(pid) for pid in bg.pids] == [os.getsid(0)]
    finally:
        bg.stop()
