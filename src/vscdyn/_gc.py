"""Python's cyclic garbage collector around a job's start and the fork of its workers.

A job's start imports numpy, scipy, numba and matplotlib and loads the compiled kernels: some
hundred thousand long-lived objects, among which the collector's full passes (triggered by the
number of objects created) find next to nothing to free. :func:`paused` holds it off for such a
block. Workers forked from the process inherit its objects: :func:`frozen_for_fork` moves them
into the collector's permanent generation for the fork (``gc.freeze``), so that a worker's
collections never visit them (nor write to their pages, which the worker would then copy),
and gives them back to the parent's collector after it, the pattern the documentation of
``gc.freeze`` gives for a process that forks without exec.
"""

from __future__ import annotations

import contextlib
import gc
from collections.abc import Iterator


@contextlib.contextmanager
def paused() -> Iterator[None]:
    """No automatic collection within the block (the collector's state restored after it)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


@contextlib.contextmanager
def frozen_for_fork() -> Iterator[None]:
    """This process's objects in the permanent generation while the block forks (the children
    keep them there); back in the collector's care after it."""
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()
