"""The closing summary of ``vscdyn paper`` says which kernels a first run left to the
background compilers (their models ran on the numpy path) and which processes compile them."""

from __future__ import annotations

from vscdyn.studies.paper3m.reproduce import summary


def _metrics(comp):
    return {"machines": "detailed", "compile": comp,
            "paper": {"first_negative_swing_reduction_pct": {"G1": 58.0, "G2": 60.0}}}


def test_the_summary_names_the_deferred_kernels_and_the_compilers(tmp_path):
    comp = {"kernels_compiled": 0, "compile_cpu_s": 0.0, "kernels_deferred": 22,
            "numpy_path_models": ["genrou", "upfc"], "background_pids": [123, 456]}
    text = summary(str(tmp_path), _metrics(comp), 9.5)
    line = next(x for x in text.splitlines() if "not in the cache" in x)
    assert "22 kernel(s)" in line and "(genrou, upfc) ran on the numpy path" in line
    assert "2 low-priority background process(es) (pid 123, 456)" in line
    assert "VSCDYN_BACKGROUND_COMPILE=0" in line


def test_no_note_on_a_warm_cache(tmp_path):
    comp = {"kernels_compiled": 0, "compile_cpu_s": 0.0, "kernels_deferred": 0,
            "numpy_path_models": [], "background_pids": []}
    assert "background" not in summary(str(tmp_path), _metrics(comp), 5.0)


def test_the_deferral_ends_with_the_job(tmp_path, monkeypatch):
    """Kernels a job left to the background compilers are on the numpy path for that job only:
    once ``run_paper`` returns, a later simulation in the same process (a notebook, a test
    session) is no longer held on the numpy path by them."""
    from vscdyn.compile import kernels
    from vscdyn.studies.paper3m import reproduce

    def fake_warm_up(machines, workers, n_jobs):
        kernels.DEFERRED["fake.kernel"] = (None,)
        return None

    monkeypatch.setattr(kernels, "DEFERRED", {"earlier.kernel": (None,)})
    monkeypatch.setattr(reproduce, "_warm_up", fake_warm_up)
    reproduce.run_paper(tmp_path, progress=False, machines="classical", tf=1.5,
                        scenarios=["no_upfc"], check_dt=False, workers=1, damping=False,
                        figures=False)
    assert list(kernels.DEFERRED) == ["earlier.kernel"]  # the job's own entry removed
