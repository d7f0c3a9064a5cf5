"""Progress of many jobs: a bar on a terminal, plain lines in a log, or a callback."""

from __future__ import annotations

import sys
import time
from typing import Any


class Progress:
    """``progress`` as documented in :mod:`vscdyn.jobs`; ``update(failed)`` after each job."""

    def __init__(self, progress: Any, total: int, label: str = "jobs", every: float = 5.0,
                 unit: str = "done", initial: int = 0):
        self.unit = unit
        self.total, self.done, self.failed = total, initial, 0
        self.callback = progress if callable(progress) else None
        self.enabled = bool(progress) and self.callback is None
        self.label = progress if isinstance(progress, str) else label
        self.every, self.t0, self.last, self.bar = every, time.monotonic(), 0.0, None
        if self.enabled and _is_tty(sys.stderr):
            try:
                from tqdm import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                self.bar = tqdm(total=total, initial=initial, desc=self.label, unit="job",
                                file=sys.stderr)

    def grow(self, n: int) -> None:
        """``n`` more jobs to run (follow-up jobs)."""
        self.total += n
        if self.bar is not None:
            self.bar.total = self.total
            self.bar.refresh()

    def update(self, failed: bool) -> None:
        self.done += 1
        self.failed += bool(failed)
        if self.callback is not None:
            self.callback(self.done, self.total)
            return
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.update(1)
            if failed:
                self.bar.set_postfix(failed=self.failed)
            return
        now = time.monotonic()
        if now - self.last >= self.every or self.done == self.total:
            self.last = now
            rate = self.done / max(now - self.t0, 1e-9)
            print(f"{self.label}: {self.done}/{self.total} {self.unit}, {self.failed} failed, "
                  f"{rate:.2f}/s", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _is_tty(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False
