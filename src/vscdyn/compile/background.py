"""Compiling kernels in the background, at low priority, for later runs.

A job that may not wait for numba (the paper job's first run after an install) runs the
models whose kernels are not in the cache on the numpy path and hands those kernels to
:func:`start`: one or two processes (``python -m vscdyn.compile.background MANIFEST``, niced
to 19, so they take only the CPU time the job leaves idle) compile them into the kernel
cache, each kernel under its compile lock (:func:`.kernels.timed_first_call`), and exit.

The processes live as long as the process that started them, unless it *detaches* them
(:meth:`Background.detach`: they then finish their kernels and exit by themselves): each
reads its standard input, a pipe from the starter, and exits at once when the pipe closes
without the word ``detach`` (the starter ended, was interrupted or killed). A kernel whose
compilation is cut short leaves nothing in numba's cache (it writes each entry whole), so
the next run compiles it again.

The manifest (JSON beside an ``.npz`` of the arguments' arrays, read with
``allow_pickle=False``) names each kernel by its generated module's file in the kernel cache
and the function's name; the arguments are those of the kernel's first call in the job (the
types numba compiles for).
"""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
from pathlib import Path
from typing import Any

import numpy as np

#: ``VSCDYN_BACKGROUND_COMPILE=0``: no background compilation (a job that would hand its
#: kernels over compiles them itself, waiting for numba, as any other run does)
ENV = "VSCDYN_BACKGROUND_COMPILE"


def enabled() -> bool:
    return os.environ.get(ENV, "1").strip().lower() not in ("0", "no", "off", "false")


def _write_manifest(calls: list[tuple], d: Path) -> Path:
    """The manifest of ``calls`` (``(fn, *args)``) in directory ``d``."""
    arrays: dict[str, np.ndarray] = {}
    items = []
    for k, (fn, *args) in enumerate(calls):
        enc = []
        for j, a in enumerate(args):
            if isinstance(a, np.ndarray):
                name = f"a{k}_{j}"
                arrays[name] = a
                enc.append(["array", name])
            elif isinstance(a, float):
                enc.append(["float", a])
            else:
                enc.append(["int", int(a)])
        code = fn.py_func.__code__
        items.append({"file": code.co_filename, "module": fn.py_func.__module__,
                      "function": fn.__name__, "args": enc})
    fd, path = tempfile.mkstemp(prefix="background-", suffix=".json", dir=d)
    npz = Path(path).with_suffix(".npz")
    np.savez(npz, **arrays)
    with os.fdopen(fd, "w") as fh:
        json.dump({"arrays": npz.name, "kernels": items}, fh)
    return Path(path)


#: the compilers started by this process and not yet detached or stopped: a process forked
#: from it (a job pool's worker) closes its copies of their pipes at once
#: (:func:`_close_in_child`), so that the pipe closes when this process ends, not when the
#: last of its workers does
_LIVE: list[subprocess.Popen] = []


def _close_in_child() -> None:
    for p in _LIVE:
        try:
            p.stdin.close()
        except (OSError, ValueError, AttributeError):
            pass
    _LIVE.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_close_in_child)


class Background:
    """The background compilers :func:`start` launched."""

    def __init__(self, procs: list[subprocess.Popen], n_kernels: int):
        self.procs = procs
        self.n_kernels = n_kernels
        _LIVE.extend(procs)

    def _release(self) -> None:
        for p in self.procs:
            if p in _LIVE:
                _LIVE.remove(p)

    @property
    def pids(self) -> list[int]:
        return [p.pid for p in self.procs]

    def detach(self) -> None:
        """Let them finish their kernels after this process ends (they exit when done; a
        daemon thread reaps each, so that a long-lived process keeps no zombie)."""
        self._release()
        for p in self.procs:
            try:
                p.stdin.write(b"detach\n")
                p.stdin.close()
            except (OSError, ValueError):
                pass
            threading.Thread(target=p.wait, daemon=True, name="vscdyn-compiler-reaper").start()

    def stop(self) -> None:
        """End them now (kernels half compiled are lost; nothing half written is cached)."""
        self._release()
        for p in self.procs:
            try:
                p.stdin.close()
            except (OSError, ValueError):
                pass
            if p.poll() is None:
                p.terminate()
        for p in self.procs:
            try:
                p.wait(timeout=2.0)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def start(calls: list[tuple], cache_dir: Path, processes: int = 2, step: bool = False
          ) -> Background | None:
    """Compile the kernels of ``calls`` (``(fn, *args)``, in the kernel cache ``cache_dir``) in
    up to ``processes`` low-priority processes, the largest kernels first, spread so that each
    gets about the same amount of generated source; with ``step``, the one with the least
    then also compiles the compiled step (:func:`_compile_step`), which a job whose models
    all ran on the numpy path never used. None when there is nothing to do or the processes
    cannot be started."""
    if not calls:
        return None

    def size(c: tuple) -> int:
        try:
            return len(c[0].py_func.__code__.co_code)
        except AttributeError:
            return 0

    order = sorted(calls, key=size, reverse=True)
    n = max(1, min(processes, len(order)))
    parts: list[list[tuple]] = [[] for _ in range(n)]
    load = [0] * n
    for c in order:  # longest processing time first
        k = load.index(min(load))
        parts[k].append(c)
        load[k] += size(c)
    procs = []
    least = load.index(min(load))
    manifest = None
    try:
        for k, part in enumerate(parts):
            manifest = _write_manifest(part, cache_dir)
            # in the caller's session: with the kernel's autogroup scheduling (per session)
            # a session of their own would get a fair share of the CPU whatever their nice
            # value; a detached compiler ignores SIGHUP instead (main)
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "vscdyn.compile.background", str(manifest),
                 *(["--step"] if step and k == least else [])],
                stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                env={**os.environ, ENV: "0"}))
            manifest = None  # (the compiler deletes it)
    except OSError:
        if manifest is not None:  # written, but no compiler to read it
            for f in (manifest, manifest.with_suffix(".npz")):
                try:
                    f.unlink()
                except OSError:
                    pass
        Background(procs, 0).stop()
        return None
    return Background(procs, len(calls))


def _watch_stdin() -> None:
    """Exit at once when standard input closes without ``detach`` (the starter is gone)."""
    try:
        data = sys.stdin.buffer.read()
    except (OSError, ValueError):
        data = b""
    if b"detach" not in data:
        os._exit(0)


def _decode(arg: list, arrays: Any) -> Any:
    kind, value = arg
    if kind == "array":
        return arrays[value]
    return float(value) if kind == "float" else int(value)


def _compile_step() -> None:
    """A short run of the built-in ``smib`` case, whose compiled step (one function for every
    system, :mod:`.stepper`) is then compiled into numba's cache, or loaded when it is there
    (its models' kernels too)."""
    import vscdyn

    vscdyn.simulate(vscdyn.load_case("smib"), 0.05, dt=0.01)


def main(argv: list[str]) -> int:
    try:
        os.nice(19)
    except (AttributeError, OSError):  # pragma: no cover - not POSIX
        pass
    if hasattr(signal, "SIGHUP"):  # the terminal closed after the job: finish (once detached)
        signal.signal(signal.SIGHUP, signal.SIG_IGN)
    threading.Thread(target=_watch_stdin, daemon=True, name="vscdyn-starter-watch").start()
    from . import kernels

    manifest = Path(argv[0])
    try:
        spec = json.loads(manifest.read_text())
        with np.load(manifest.with_name(spec["arrays"]), allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    finally:
        for p in (manifest, manifest.with_suffix(".npz")):
            try:
                p.unlink()
            except OSError:
                pass
    for item in spec["kernels"]:
        path = Path(item["file"])
        # only our own generated modules, from the kernel cache
        if path.parent.resolve() != kernels.cache_dir().resolve() or \
                not path.name.startswith("vscdyn_vk_"):
            continue
        mod = sys.modules.get(item["module"])
        if mod is None:
            spec_ = importlib.util.spec_from_file_location(item["module"], path)
            mod = importlib.util.module_from_spec(spec_)
            sys.modules[item["module"]] = mod  # numba's cache finds the functions by module
            spec_.loader.exec_module(mod)  # our own generated file, never data
        fn = getattr(mod, item["function"])
        if kernels.is_cached(fn):
            continue
        kernels.timed_first_call(fn, *[_decode(a, arrays) for a in item["args"]])
    if "--step" in argv[1:]:
        try:
            _compile_step()
        except Exception:  # noqa: BLE001, S110 - the run that needs it compiles it itself
            pass
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
