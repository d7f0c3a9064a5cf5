"""What is imported once for the paper job's workers (:data:`.runs.PRELOAD`), by the process
that forks them or by their fork server: the warm-up of :mod:`._warm` (the study's modules,
matplotlib, the kernels of the cache loaded). A failure here is ignored (the worker then does
the work itself, and reports any error with its job).
"""

from __future__ import annotations

from ._warm import figures, warm

for _step in (warm, figures):
    try:
        _step()
    except Exception:  # noqa: BLE001, S110 - a warm-up only: the workers do the work themselves
        pass
