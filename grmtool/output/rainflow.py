"""Rainflow counting, streamed over chunks of a signal (:class:`Rainflow`); the load
spectra (:mod:`grmtool.output.spectra`) count the signed tangential force of each mesh.

ASTM E1049-85 section 5.4.4 (three-point rainflow with the starting-point rule), over
the whole run: the turning points are found vectorised per chunk (plateaus dropped; the
run's first and last samples are turning points), the stack carries over from chunk to
chunk, the residue is counted as half cycles at the end.
"""
from __future__ import annotations

import numpy as np


def turning_points(x: np.ndarray) -> np.ndarray:
    """Indices of the turning points of ``x``: the first and the last distinct value and
    every change of direction (a plateau counts once, by its first sample)."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return np.zeros(0, np.int64)
    idx = np.nonzero(np.concatenate([[True], np.diff(x) != 0]))[0]
    if idx.size <= 2:
        return idx
    d = np.diff(x[idx]) > 0
    turn = np.nonzero(d[1:] != d[:-1])[0] + 1
    return np.concatenate([[idx[0]], idx[turn], [idx[-1]]])


class Rainflow:
    """ASTM E1049-85 5.4.4 rainflow counting, streamed: :meth:`add` chunks of a signal,
    then :meth:`finish` counts the residue; :attr:`cycles` lists (range, mean, count)."""

    def __init__(self):
        self.stack: list[float] = []
        self.last: float | None = None       # the last confirmed turning point
        self.pending: float | None = None    # the running extreme after it
        self.cycles: list[tuple[float, float, float]] = []
        self.done = False

    def _push(self, value: float) -> None:
        st = self.stack
        st.append(value)
        while len(st) >= 3:
            x = abs(st[-1] - st[-2])
            y = abs(st[-2] - st[-3])
            if x < y:
                break
            if len(st) == 3:                 # Y contains the starting point
                self.cycles.append((y, 0.5 * (st[0] + st[1]), 0.5))
                st.pop(0)
            else:
                self.cycles.append((y, 0.5 * (st[-2] + st[-3]), 1.0))
                last = st.pop()
                st.pop()
                st.pop()
                st.append(last)

    #: chunks this long or longer take the compiled passes
    #: (:func:`grmtool.output.streamkernels._turning_points`, ``_rainflow_push``: the
    #: same comparisons and the same arithmetic, so the same cycles); shorter ones numpy
    #: and Python, so that a short run imports no numba
    COMPILED_MIN_SAMPLES = 50_000

    def add(self, x: np.ndarray) -> None:
        """The next samples of the signal."""
        x = np.asarray(x, dtype=float)
        if x.size == 0:
            return
        head = [v for v in (self.last, self.pending) if v is not None]
        y = np.concatenate([np.array(head, dtype=float), x])
        from .streamstats import HAVE_NUMBA
        if HAVE_NUMBA and x.size >= self.COMPILED_MIN_SAMPLES:
            self._add_compiled(y)
            return
        tp = y[turning_points(y)]
        # tp[0] is self.last (already pushed) but on the first chunk; the final turning
        # point is provisional: the next chunk may extend it
        if self.last is None:
            self._push(float(tp[0]))
        for v in tp[1:-1]:
            self._push(float(v))
        if tp.size >= 2:
            self.last, self.pending = float(tp[-2]), float(tp[-1])
        else:
            self.last, self.pending = float(tp[0]), None

    def _add_compiled(self, y: np.ndarray) -> None:
        """:meth:`add` of the signal with its head ``y`` by the compiled passes."""
        from .streamkernels import _rainflow_push, _turning_points
        idx = np.empty(y.size, np.int64)
        tp = y[idx[:_turning_points(y, idx)]]
        # as add: tp[0] is self.last (already pushed) but on the first chunk; the final
        # turning point is provisional
        push = tp[1:-1] if self.last is not None else np.concatenate([tp[:1], tp[1:-1]])
        sp0 = len(self.stack)
        stack = np.empty(sp0 + push.size)
        stack[:sp0] = self.stack
        cycles = np.empty((sp0 + push.size, 3))
        sp, nc = _rainflow_push(push, stack, sp0, cycles, 0)
        self.stack = stack[:sp].tolist()
        self.cycles.extend(map(tuple, cycles[:nc].tolist()))
        if tp.size >= 2:
            self.last, self.pending = float(tp[-2]), float(tp[-1])
        else:
            self.last, self.pending = float(tp[0]), None

    def finish(self) -> list[tuple[float, float, float]]:
        """Count the residue as half cycles; returns :attr:`cycles`."""
        if self.done:
            return self.cycles
        if self.pending is not None:
            self._push(self.pending)
        st = self.stack
        for a, b in zip(st[:-1], st[1:]):
            self.cycles.append((abs(b - a), 0.5 * (a + b), 0.5))
        self.done = True
        return self.cycles


def rainflow_cycles(x: np.ndarray) -> list[tuple[float, float, float]]:
    """(range, mean, count) of every cycle and half cycle of ``x`` (ASTM E1049-85)."""
    rf = Rainflow()
    rf.add(x)
    return rf.finish()
