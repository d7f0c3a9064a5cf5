"""The tuning's jobs (``tuning.tuning_tasks``) compute nothing twice, and ``tuning_entries``
hands each tuning the results of its own sweep's runs (:func:`tuning._swing_jobs`, the
definition of each sweep), the run without the UPFC shared."""

from __future__ import annotations

from vscdyn.studies.paper3m import tuning as TU


def _fake_value(kind: str, args: tuple):
    """A stand-in result that names the job it came from (its arguments)."""
    if kind == "eigen":
        k = float(args[0])
        return {"gain": k, "modes": {g: {"damping_ratio": k} for g in ("G1", "G2")}}
    return ("result of", kind, args)


def test_no_job_twice():
    tasks = TU.tuning_tasks("detailed")
    keys = [k for k, _ in tasks]
    jobs = [(kind, repr(args)) for _, (kind, args) in tasks]
    assert len(set(keys)) == len(keys)
    assert len(set(jobs)) == len(jobs)


def test_entries_take_each_sweeps_own_runs():
    machines = "detailed"
    values = {key: _fake_value(kind, args) for key, (kind, args) in TU.tuning_tasks(machines)}
    out = TU.tuning_entries(machines, values)
    for entry, ctrl, _mode, gains in TU.TUNINGS:
        jobs = TU._swing_jobs(ctrl, gains, machines)
        want = [("result of", "swing", args) for _, args in jobs]
        got = [s["first_negative_swing_mw"] for s in out[entry]["swing"]]
        assert got == want[:-1]
        assert [s["gain"] for s in out[entry]["swing"]] == [float(k) for k in gains]
        assert out[entry]["no_upfc_swing"] == want[-1]
        assert [e["gain"] for e in out[entry]["eigen"]] == [float(k) for k in gains]
