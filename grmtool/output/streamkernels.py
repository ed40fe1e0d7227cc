"""The compiled kernels of :mod:`grmtool.output.streamstats` (numba, ``cache=True``,
``nogil=True``). Imported only when a chunk is long enough for them, so that a short run
imports no numba. Module-level functions (not closures), so that numba's cache finds them
again in the next process: a jitted closure that calls other jitted closures is compiled
anew in every process (its key holds the callees' identities).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _deposit(flat, wt, wq, mag, spd, x1, x2, exps, out):
    # out rows: time, revolutions, load*time, speed*time, x1*time, x2*time, then
    # revolutions * mag**p for each exponent
    for i in range(flat.shape[0]):
        b = flat[i]
        t = wt[i]
        q = wq[i]
        m = mag[i]
        out[0, b] += t
        out[1, b] += q
        out[2, b] += t * m
        out[3, b] += t * spd[i]
        out[4, b] += t * x1[i]
        out[5, b] += t * x2[i]
        for e in range(exps.shape[0]):
            out[6 + e, b] += q * m ** exps[e]

@njit(cache=True, nogil=True)
def _leaf(y, lo, n, buf, acc):
    # a block of numpy's pairwise sum (n <= 128); each square is stored before it
    # is summed (never fused into a multiply-add). On the way (the block is in cache):
    # the running largest |value| in 8 lanes acc[0:8] (NaN never taken), acc[8] > 0 when
    # a value is NaN
    for j in range(n):
        buf[j] = y[lo + j] * y[lo + j]
    stop8 = n - (n % 8)
    nan = 0.0
    for j in range(0, stop8, 8):
        for lane in range(8):
            v = abs(y[lo + j + lane])
            acc[lane] = v if v > acc[lane] else acc[lane]
            nan += 0.0 if v == v else 1.0
    for j in range(stop8, n):
        v = abs(y[lo + j])
        acc[0] = v if v > acc[0] else acc[0]
        nan += 0.0 if v == v else 1.0
    acc[8] += nan
    if n < 8:
        res = 0.0
        for i in range(n):
            res += buf[i]
        return res
    r0, r1, r2, r3 = buf[0], buf[1], buf[2], buf[3]
    r4, r5, r6, r7 = buf[4], buf[5], buf[6], buf[7]
    i = 8
    stop = n - (n % 8)
    while i < stop:
        r0 += buf[i]
        r1 += buf[i + 1]
        r2 += buf[i + 2]
        r3 += buf[i + 3]
        r4 += buf[i + 4]
        r5 += buf[i + 5]
        r6 += buf[i + 6]
        r7 += buf[i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += buf[i]
        i += 1
    return res

@njit(cache=True, nogil=True)
def _pairwise(y, n, buf, st, acc):
    # numpy's pairwise_sum (loops_utils.h.src) of y²: halves rounded down to a
    # multiple of 8 until a block of <= 128, without recursion (st: (3, 128) int64
    # stack of lo, n, state; the partial sums go on ``vals``)
    vals = np.empty(128)
    sp = 0
    vp = 0
    st[0, 0], st[1, 0], st[2, 0] = 0, n, 0
    while sp >= 0:
        lo, m = st[0, sp], st[1, sp]
        if m <= 128:
            vals[vp] = _leaf(y, lo, m, buf, acc)
            vp += 1
            sp -= 1
            continue
        n2 = m // 2
        n2 -= n2 % 8
        state = st[2, sp]
        if state == 0:
            st[2, sp] = 1
            sp += 1
            st[0, sp], st[1, sp], st[2, sp] = lo, n2, 0
        elif state == 1:
            st[2, sp] = 2
            sp += 1
            st[0, sp], st[1, sp], st[2, sp] = lo + n2, m - n2, 0
        else:
            vals[vp - 2] = vals[vp - 2] + vals[vp - 1]
            vp -= 1
            sp -= 1
    return vals[0]

# ---------------------------------------------------------------- hypot
# glibc's hypot (sysdeps/ieee754/dbl-64/e_hypot.c, glibc >= 2.35, the build without FMA):
# the Borges kernel on |x| >= |y| for the common range, a plain sum when |y| is below
# 2^-54 |x|. Written with the same IEEE operations in the same order (no FMA: numba does
# not contract without fastmath), so it gives the C library's bits wherever it applies;
# the other inputs (NaN, infinities, |x| > 2^511, both tiny) go to the C library itself.
# Used only after :func:`grmtool.output.streamstats.hypot_port_ok` has checked it against this
# process's C library.
_LARGE = 2.0 ** 511
_TINY = 2.0 ** -511
_EPS = 2.0 ** -54


@njit(cache=True, nogil=True, error_model="numpy")
def _hypot_row(x, z, h):
    """h[i] = hypot(x[i], z[i]) for every i, as the C library's (see above). (IEEE
    division: 0/0 is NaN in a lane whose value is not taken.)"""
    n = x.shape[0]
    rare = 0
    for i in range(n):
        a = abs(x[i])
        b = abs(z[i])
        lt = a < b
        ax = b if lt else a
        ay = a if lt else b
        hh = math.sqrt(ax * ax + ay * ay)
        d1 = hh - ay
        t1a = ax * (2.0 * d1 - ax)
        t2a = (d1 - 2.0 * (ax - ay)) * d1
        d2 = hh - ax
        t1b = 2.0 * d2 * (ax - 2.0 * ay)
        t2b = (4.0 * d2 - ay) * ay + d2 * d2
        c = hh <= 2.0 * ay
        t1 = t1a if c else t1b
        t2 = t2a if c else t2b
        r = hh - (t1 + t2) / (2.0 * hh)
        common = ax <= _LARGE and ay >= _TINY
        plain = (common and ay <= ax * _EPS) or (ax <= _LARGE and ay < _TINY and ax >= ay / _EPS)
        h[i] = (ax + ay) if plain else r
        rare += 0 if (common or plain) else 1
    if rare:
        for i in range(n):
            a = abs(x[i])
            b = abs(z[i])
            ax = b if a < b else a
            ay = a if a < b else b
            common = ax <= _LARGE and ay >= _TINY
            plain = ax <= _LARGE and ay < _TINY and ax >= ay / _EPS
            if not (common or plain):
                h[i] = math.hypot(x[i], z[i])


@njit(cache=True, nogil=True)
def _hypot_libm(x, z, h):
    for i in range(x.shape[0]):
        h[i] = math.hypot(x[i], z[i])


@njit(cache=True, nogil=True)
def _fused(O, tasks, first, last, k_out, peak_out, sumsq_out, bad, H, port):
    N = O.shape[1]
    buf = np.empty(128)
    acc = np.empty(9)
    st = np.empty((3, 128), np.int64)
    for c in range(first, last):
        kind, a, b = tasks[c, 0], tasks[c, 1], tasks[c, 2]
        if kind == 1:
            x, z, h = O[a], O[b], H[tasks[c, 3]]
            if port:
                _hypot_row(x, z, h)
            else:
                _hypot_libm(x, z, h)
            y = h
        else:
            y = O[a]
        # Σ y² in numpy's pairwise order, and on the way the largest |y| (NaN aside) and
        # whether a value is NaN; then the first index of that largest |y| (as the first
        # strictly greater value of a running scan: numpy's argmax of |y|)
        acc[:] = -1.0
        acc[8] = 0.0
        sumsq_out[c] = _pairwise(y, N, buf, st, acc)
        best = -1.0
        for lane in range(8):
            best = acc[lane] if acc[lane] > best else best
        k = 0
        for i in range(N):
            if abs(y[i]) == best:
                k = i
                break
        k_out[c] = k
        peak_out[c] = best
        bad[c] = acc[8] > 0.0


# ------------------------------------------------------------- load duration distribution
TWO_PI = 2.0 * math.pi
RPM = 60.0 / TWO_PI


@njit(cache=True, nogil=True, inline="always")
def _combined(X, i, j1, c1, j2, c2):
    # c1 X[i, j1] (+ c2 X[i, j2]): the caller passes coefficients ±1 only, so the products
    # are exact and the sum is the matrix-vector product's value whatever its order
    if j2 < 0:
        return X[i, j1] * c1
    return X[i, j1] * c1 + X[i, j2] * c2


@njit(cache=True, nogil=True)
def _ldd_top(load, QD, j1, c1, j2, c2):
    """(max |load|, max |speed| * RPM) of a chunk, NaN if any value is NaN (as
    ``np.max``)."""
    top_l = 0.0
    top_s = 0.0
    nan = False
    for i in range(load.shape[0]):
        m = abs(load[i])
        s = abs(_combined(QD, i, j1, c1, j2, c2))
        if m > top_l:
            top_l = m
        elif m != m:
            nan = True
        if s > top_s:
            top_s = s
        elif s != s:
            nan = True
    if nan:
        return math.nan, math.nan
    return top_l, top_s * RPM


@njit(cache=True, nogil=True)
def _ldd_chunk(t, load, QD, Q, j1, c1, j2, c2, x1, x2, has_x, flanks, hl, hs, nl, ns,
               exps, mlim, has_prev, wt0, wq0, out, last):
    """One chunk of :meth:`grmtool.output.ldd._Ldd.add` in one pass: bins, flanks, the
    trapezoidal time and revolution weights and the bin sums, each value computed by the
    same operations in the same order as the numpy path (so the same bits). ``wt0``,
    ``wq0``: added to the first sample's weights when ``has_prev`` (the interval from the
    previous chunk).
    A sample with no rotation (weight 0) and a load whose powers cannot overflow
    (<= ``mlim``) adds exactly +0 to the power sums: the powers are skipped for it.
    ``last``: the last sample's flank, load bin, speed bin, |load|, |speed| rpm, |x1|,
    |x2|, angle."""
    n = t.shape[0]
    ne = exps.shape[0]
    ht_prev = 0.0
    hq_prev = 0.0
    a_here = _combined(Q, 0, j1, c1, j2, c2)
    cur = -1
    r0 = r1 = r2 = r3 = r4 = r5 = p0 = p1 = 0.0
    for i in range(n):
        f = load[i]
        m = abs(f)
        s = abs(_combined(QD, i, j1, c1, j2, c2)) * RPM
        il = min(np.int64(m / hl), nl - 1)
        is_ = min(np.int64(s / hs), ns - 1)
        fl = 0
        if flanks == 3:
            if f > 0:
                fl = 0
            elif f < 0:
                fl = 1
            else:
                fl = 2
        b = (fl * nl + il) * ns + is_
        # half of the interval to the next sample, then half of the one from the last
        # (each half computed once and carried to the next sample)
        wt = 0.0
        wq = 0.0
        if i < n - 1:
            a_next = _combined(Q, i + 1, j1, c1, j2, c2)
            ht_next = 0.5 * (t[i + 1] - t[i])
            hq_next = 0.5 * (abs(a_next - a_here) / TWO_PI)
            wt += ht_next
            wq += hq_next
        else:
            a_next = a_here
            ht_next = 0.0
            hq_next = 0.0
        if i > 0:
            wt += ht_prev
            wq += hq_prev
        elif has_prev:
            wt += wt0
            wq += wq0
        if has_x:
            v1 = abs(x1[i])
            v2 = abs(x2[i])
        else:
            v1 = 0.0
            v2 = 0.0
        if b != cur:
            # the current bin's sums are kept in registers while the samples stay in it
            # (the same additions in the same order as adding into ``out`` each time)
            if cur >= 0:
                out[0, cur], out[1, cur], out[2, cur] = r0, r1, r2
                out[3, cur], out[4, cur], out[5, cur] = r3, r4, r5
                if ne > 0:
                    out[6, cur] = p0
                if ne > 1:
                    out[7, cur] = p1
            cur = b
            r0, r1, r2, r3, r4, r5 = out[0, b], out[1, b], out[2, b], out[3, b], out[4, b], out[5, b]
            p0 = out[6, b] if ne > 0 else 0.0
            p1 = out[7, b] if ne > 1 else 0.0
        r0 += wt
        r1 += wq
        r2 += wt * m
        r3 += wt * s
        r4 += wt * v1
        r5 += wt * v2
        if not (wq == 0.0 and m <= mlim):
            if ne > 0:
                p0 += wq * m ** exps[0]
            if ne > 1:
                p1 += wq * m ** exps[1]
            for e in range(2, ne):
                out[6 + e, b] += wq * m ** exps[e]
        if i == n - 1:
            last[0] = fl
            last[1] = il
            last[2] = is_
            last[3] = m
            last[4] = s
            last[5] = v1
            last[6] = v2
            last[7] = a_here
        ht_prev = ht_next
        hq_prev = hq_next
        a_here = a_next
    if cur >= 0:
        out[0, cur], out[1, cur], out[2, cur] = r0, r1, r2
        out[3, cur], out[4, cur], out[5, cur] = r3, r4, r5
        if ne > 0:
            out[6, cur] = p0
        if ne > 1:
            out[7, cur] = p1
