"""vscdyn.jobs.run_jobs: item order, error capture, incremental results, every backend."""

from __future__ import annotations

import jobs_script as js
import pytest

from vscdyn.errors import VscdynError
from vscdyn.jobs import JobResult, run_jobs


@pytest.mark.parametrize("kw", [{"backend": "inline"}, {"workers": 1}, {"workers": 2}])
def test_order_errors_and_on_result(kw):
    seen = []
    ticks = []
    res = run_jobs(js.fail_on_odd, [(f"k{i}", i) for i in range(7)], on_result=seen.append,
                   progress=lambda done, total: ticks.append((done, total)), **kw)
    assert [r.key for r in res] == [f"k{i}" for i in range(7)]  # item order
    assert [r.value for r in res] == [0, None, 2, None, 4, None, 6]
    assert res[1] == JobResult("k1", None, "ValueError: odd 1")
    assert sorted(r.key for r in seen) == sorted(r.key for r in res)  # each once, as it ended
    assert ticks[-1] == (7, 7) and len(ticks) == 7


def test_a_dying_worker_is_an_error_not_a_hang():
    res = run_jobs(js.crash, [(i, i) for i in range(4)], workers=2)
    assert len(res) == 4 and res[1].error is not None
    assert all(r.value == r.key or r.error for r in res)


def test_unpicklable_result_is_an_error():
    res = run_jobs(js.unpicklable, [(0, 0), (1, 1)], workers=2)
    assert all(r.error and "pickle" in r.error.lower() for r in res)


@pytest.mark.parametrize("kw, words", [({"workers": 0}, "positive integer"),
                                       ({"workers": True}, "positive integer"),
                                       ({"backend": "threads"}, "backend"),
                                       ({"backend": "dask"}, "needs scheduler")])
def test_bad_arguments(kw, words):
    with pytest.raises(VscdynError, match=words):
        run_jobs(js.square, [(0, 1)], **kw)


def test_keyboard_interrupt_in_a_job_stops_the_run():
    def stop(x):
        raise KeyboardInterrupt

    seen = []
    with pytest.raises(KeyboardInterrupt):
        run_jobs(stop, [(0, 0), (1, 1)], backend="inline", on_result=seen.append)
    assert seen == []


def test_progress_lines_in_a_log(capsys):
    run_jobs(js.square, [(i, i) for i in range(3)], backend="inline", progress="squares")
    err = capsys.readouterr().err
    assert "squares: 3/3" in err and "\r" not in err  # plain lines, no bar, off a terminal


def test_the_fork_server_preloads_only_this_packages_modules():
    import functools

    from vscdyn.jobs._core import _module_of
    from vscdyn.studies.paper3m import runs

    assert _module_of(runs.job) == ("vscdyn.studies.paper3m.runs",)
    assert _module_of(functools.partial(runs.job)) == ("vscdyn.studies.paper3m.runs",)
    assert _module_of(test_the_fork_server_preloads_only_this_packages_modules) == ()
    assert _module_of(len) == ()


@pytest.mark.parametrize("kw", [{"backend": "inline"}, {"workers": 2}])
def test_on_result_may_queue_follow_up_jobs(kw):
    """Items returned by ``on_result`` run too (after those queued), their results appended."""
    ticks = []

    def more(r):
        if isinstance(r.key, int) and r.key < 2:
            return [(f"then{r.key}", r.value + 10)]
        return None

    res = run_jobs(js.square, [(0, 2), (1, 3)], on_result=more,
                   progress=lambda done, total: ticks.append((done, total)), **kw)
    assert [r.key for r in res[:2]] == [0, 1]
    assert sorted((r.key, r.value) for r in res[2:]) == [("then0", 196), ("then1", 361)]
    assert ticks[-1] == (4, 4)


def test_workers_start_from_this_process_unless_it_runs_threads(monkeypatch):
    import os
    import sys
    import threading

    from vscdyn.jobs import start_method

    if not sys.platform.startswith("linux"):
        pytest.skip("forked from this process on Linux only")
    monkeypatch.delenv("VSCDYN_START_METHOD", raising=False)
    # a fresh single-threaded process forks its workers (this test process may hold threads
    # left by earlier tests: a tqdm monitor, a reaper of detached compilers)
    import subprocess

    env = {k: v for k, v in os.environ.items() if k != "VSCDYN_START_METHOD"}
    out = subprocess.run([sys.executable, "-c", "from vscdyn.jobs import start_method; "
                          "print(start_method())"], capture_output=True, text=True, env=env,
                         timeout=60)
    assert out.stdout.strip() == "fork", out.stderr
    stop = threading.Event()
    t = threading.Thread(target=stop.wait)
    t.start()
    try:
        assert start_method() == "forkserver"  # a thread could hold a lock across a fork
        res = run_jobs(js.square, [(i, i) for i in range(3)], workers=2)
        assert [r.value for r in res] == [0, 1, 4]
    finally:
        stop.set()
        t.join()
    monkeypatch.setenv("VSCDYN_START_METHOD", "spawn")
    assert start_method() == "spawn"


def test_forked_workers_inherit_the_objects_frozen_and_the_parent_gets_them_back():
    """``gc.freeze`` around the fork (vscdyn._gc): a forked worker's collector leaves the
    objects it inherited alone (they are in its permanent generation), while this process's
    collector has its own back after the fork (nothing left frozen: cyclic garbage among them
    would otherwise never be freed); paused() restores the collector's state."""
    import gc
    import subprocess
    import sys

    from vscdyn._gc import paused

    if not sys.platform.startswith("linux"):
        pytest.skip("forked from this process on Linux only")
    code = ("import gc, jobs_script as js; from vscdyn.jobs import run_jobs, start_method;"
            "assert start_method() == 'fork';"
            "res = run_jobs(js.freeze_count, [(0, 0), (1, 1)], workers=2);"
            "print(min(r.value for r in res), gc.get_freeze_count(), gc.isenabled())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, cwd=str(__import__("pathlib").Path(__file__).parent))
    worker_frozen, parent_frozen, enabled = out.stdout.split()
    assert int(worker_frozen) > 10000, out.stderr  # numpy, scipy, vscdyn: all inherited
    assert int(parent_frozen) == 0 and enabled == "True"
    assert gc.isenabled()
    with paused():
        assert not gc.isenabled()
    assert gc.isenabled()
