"""The non-windup limits of the assembled system: which states are held at a limit during a
step, the crossings found after it, the clipping after an accepted step (a mixin of
:class:`~vscdyn.sim.system.System`; the integrator and the compiled step call these).

A model declares its non-windup states in ``nonwindup`` (contract rule 5: a state mapped to
its lower and upper limits' parameter names); a block's ``nw_rows`` hold them as ``(local
row, lower, upper)`` with the limits' arrays. A state at its upper limit with a positive
derivative (or at its lower limit with a negative one) is held: its equation is replaced by
``x' = 0`` (``System._local``).
"""

from __future__ import annotations

from operator import is_

import numpy as np

from ..models.base import VarView


class LimitHolding:
    """``freeze_limits`` / ``pin_crossings`` / ``release_limits`` around a step,
    ``clip_limits`` after it (the attributes ``_nw_*`` and ``_none_held`` are the System's)."""

    def freeze_limits(self, z: np.ndarray, t: float) -> np.ndarray:
        """Fix which non-windup states are held at a limit, from the point ``z``, until
        :meth:`release_limits`; return ``z`` with those states set exactly to their limit.

        A state counts as at its limit within ``1e-6 * max(1, |limit|)`` (what a held state
        drifts inside a step is the Newton tolerance). The integrator's Newton iteration then
        solves a smooth system (a status that switched inside the iteration could chatter
        without converging); :meth:`pin_crossings` handles states that reach a limit during
        the step."""
        nw = self._nw_step = self._nw_all()
        self._nw_read = True
        self._none_held = False
        if nw is None:
            return z
        blocks, g, _lo, _hi, (near_lo, near_hi, _, _) = nw
        x = z[g]
        if not ((x >= near_hi) | (x <= near_lo)).any():  # all strictly inside: none is held
            # the same all-False arrays at every step (never edited in place), so the compiled
            # evaluator keeps its copy of the status
            for b, free in zip(blocks, self._nw_cache[5], strict=True):
                b.frozen = list(free)
            self._none_held = True
            return z
        out = z
        for b in blocks:
            b.frozen = None
            u = z[b.gidx]
            near = [(u[k] >= hi - 1e-6 * np.maximum(1.0, np.abs(hi)))
                    | (u[k] <= lo + 1e-6 * np.maximum(1.0, np.abs(lo)))
                    for k, lo, hi in b.nw_rows]
            if not any(m.any() for m in near):  # all strictly inside: nothing is held
                b.frozen = [np.zeros(u.shape[1], dtype=bool) for _ in b.nw_rows]
                continue
            R = np.zeros_like(u)
            for name, val in b.model.residual(VarView(u, b.pos), t).items():
                R[b.pos[name]] = val
            b.frozen = []
            for k, lo, hi in b.nw_rows:
                x = u[k]
                at_hi = (x >= hi - 1e-6 * np.maximum(1.0, np.abs(hi))) & (R[k] > 0)
                at_lo = (x <= lo + 1e-6 * np.maximum(1.0, np.abs(lo))) & (R[k] < 0)
                b.frozen.append(at_hi | at_lo)
                pinned = np.where(at_hi, hi, np.where(at_lo, lo, x))
                if np.any(pinned != x):
                    if out is z:
                        out = z.copy()
                    out[b.gidx[k]] = pinned
        return out

    def pin_crossings(self, z0: np.ndarray, z1: np.ndarray) -> np.ndarray | None:
        """After a step from ``z0`` to ``z1`` with frozen limits: if a free state went beyond
        its limit, hold it from now on and return ``z0`` with it set to that limit (the step is
        to be redone, so that the states it drives never see it beyond the limit, as in an
        iteration that clips the state); None if no state crossed."""
        # the limits are those freeze_limits read (no parameter changes within a step)
        nw = self._nw_step if self._nw_read else self._nw_all()
        if nw is not None and all(b.frozen is not None for b in nw[0]):
            blocks, g, _lo, _hi, (_, _, beyond_lo, beyond_hi) = nw
            x = z1[g]
            crossed = (x > beyond_hi) | (x < beyond_lo)
            if not self._none_held:
                crossed &= ~np.concatenate([f for b in blocks for f in b.frozen])
            if not crossed.any():
                return None  # no state crossed (the usual case)
        out = None
        for b in self.blocks:
            if b.frozen is None:
                continue
            for j, (k, lo, hi) in enumerate(b.nw_rows):
                g = b.gidx[k]
                x = z1[g]
                up = ~b.frozen[j] & (x > hi + 1e-6 * np.maximum(1.0, np.abs(hi)))
                down = ~b.frozen[j] & (x < lo - 1e-6 * np.maximum(1.0, np.abs(lo)))
                if up.any() or down.any():
                    self._none_held = False
                    if out is None:
                        out = z0.copy()
                    out[g] = np.where(up, hi, np.where(down, lo, out[g]))
                    b.frozen[j] = b.frozen[j] | up | down
        return out

    def _nw_all(self):
        """``(blocks, g, lo, hi, (near_lo, near_hi, beyond_lo, beyond_hi))``: the blocks with
        non-windup states, those states' global indices, their current limits and the
        thresholds of :meth:`freeze_limits` and :meth:`pin_crossings` (``lo +- 1e-6 max(1,
        |lo|)``...), concatenated over the blocks' ``nw_rows``; None when no block has one."""
        lists = [b.nw_rows for b in self.blocks]
        cache = self._nw_cache
        if cache is None or len(cache[0]) != len(lists) or not all(map(is_, cache[0], lists)):
            blocks = [b for b in self.blocks if b.nw_rows]
            rows = [r for b in blocks for r in b.nw_rows]
            g = (np.concatenate([b.gidx[k] for b in blocks for k, _lo, _hi in b.nw_rows])
                 if rows else None)
            free = [tuple(np.zeros(b.model.n, dtype=bool) for _ in b.nw_rows) for b in blocks]
            cache = self._nw_cache = (lists, blocks, g, [r[1] for r in rows],
                                      [r[2] for r in rows], free)
        _lists, blocks, g, los, his, _free = cache
        if g is None:
            return None
        lo, hi = np.concatenate(los), np.concatenate(his)
        key = lo.tobytes() + hi.tobytes()
        th = self._nw_thresholds
        if th is None or th[0] != key:
            tlo, thi = 1e-6 * np.maximum(1.0, np.abs(lo)), 1e-6 * np.maximum(1.0, np.abs(hi))
            th = self._nw_thresholds = (key, (lo + tlo, hi - thi, lo - tlo, hi + thi))
        return blocks, g, lo, hi, th[1]

    def release_limits(self) -> None:
        """Return to evaluating the limit status at every call (see :meth:`freeze_limits`)."""
        self._none_held = False
        self._nw_step = None
        self._nw_read = False
        for b in self.blocks:
            b.frozen = None

    def clip_limits(self, z: np.ndarray) -> bool:
        """Hold non-windup states inside their limits (after an accepted step); True if any
        state was moved."""
        nw = self._nw_all()
        if nw is None:
            return False
        _blocks, g, lo, hi, _th = nw
        x = z[g]
        c = np.minimum(np.maximum(x, lo), hi)  # np.clip, without its Python wrapper
        if (c != x).any():
            z[g] = c
            return True
        return False
