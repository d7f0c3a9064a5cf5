"""The paper job's warm-up (``studies/paper3m/_warm.py``) in a fresh process: with every kernel
in the cache it builds the scenarios and rehearses one short job (the compiled step's driver
then loaded before the workers are forked); with a model whose kernel is not cached it
rehearses nothing (that job would run on the numpy path, or compile, in the parent)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from vscdyn.compile import kernels

CODE = """
import json, sys
from vscdyn.compile import kernels, stepper
from vscdyn.studies.paper3m import _warm
seen = []
work = _warm.work
_warm.work = lambda spec: (seen.append(spec.tf), work(spec))[1]
if sys.argv[1] == "missing":  # a model whose kernel the cache does not hold
    real = kernels.is_cached
    kernels.is_cached = lambda fn: False if "upfc" in fn.py_func.__module__ else real(fn)
_warm.warm()
print(json.dumps({"rehearsed": seen, "drivers": len(stepper._ENTRY),
                  "compiled": kernels.STATS["compiled"]}))
"""


def _warm_in_fresh_process(mode: str) -> dict:
    out = subprocess.run([sys.executable, "-c", CODE, mode], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(not kernels.numba_available(), reason="numba not installed")
def test_rehearsal_with_a_full_cache_and_none_without():
    import vscdyn
    from vscdyn.studies.paper3m import _warm
    from vscdyn.studies.paper3m.runs import build_any
    from vscdyn.studies.paper3m.settings import default_machines, sim_options

    # the cache made to hold every kernel of the warm-up and the compiled step's driver
    # (compiled here if this machine has not yet)
    for name in _warm.WARM:
        built = build_any(name, default_machines())
    vscdyn.simulate(built, 0.05, [], dt=0.01, **sim_options())
    full = _warm_in_fresh_process("full")
    assert full == {"rehearsed": [_warm.REHEARSAL], "drivers": 1, "compiled": 0}
    missing = _warm_in_fresh_process("missing")
    assert missing["rehearsed"] == [] and missing["compiled"] == 0
