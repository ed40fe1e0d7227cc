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

@njit(cache=True, nogil=True, error_model="numpy")
def _leaf(y, x, z, hyp, port, lo, n):
    """(Σ y² of a block of numpy's pairwise sum (n <= 128), the block's largest |y|, NaN
    never taken, -1 when none). ``hyp``: y[lo:lo + n] = hypot(x, z) is written first (the
    block is then in cache for the sum). Each square is rounded before it is added (no
    multiply-add: numba contracts none without fastmath), as numpy's np.square then
    np.add.reduce; the 8 running maxima are local (registers), not an array."""
    if hyp:
        if port:
            _hypot_range(x, z, y, lo, n)
        else:
            for i in range(lo, lo + n):
                y[i] = math.hypot(x[i], z[i])
    ys = y[lo:lo + n]
    if n < 8:
        res = 0.0
        mx = -1.0
        for i in range(n):
            v = ys[i]
            res += v * v
            a = abs(v)
            mx = a if a > mx else mx
        return res, mx
    v0, v1, v2, v3 = ys[0], ys[1], ys[2], ys[3]
    v4, v5, v6, v7 = ys[4], ys[5], ys[6], ys[7]
    r0, r1, r2, r3 = v0 * v0, v1 * v1, v2 * v2, v3 * v3
    r4, r5, r6, r7 = v4 * v4, v5 * v5, v6 * v6, v7 * v7
    m0, m1, m2, m3 = abs(v0), abs(v1), abs(v2), abs(v3)
    m4, m5, m6, m7 = abs(v4), abs(v5), abs(v6), abs(v7)
    # NaN lanes (a NaN start is never kept: a comparison with NaN is false)
    m0 = m0 if m0 == m0 else -1.0
    m1 = m1 if m1 == m1 else -1.0
    m2 = m2 if m2 == m2 else -1.0
    m3 = m3 if m3 == m3 else -1.0
    m4 = m4 if m4 == m4 else -1.0
    m5 = m5 if m5 == m5 else -1.0
    m6 = m6 if m6 == m6 else -1.0
    m7 = m7 if m7 == m7 else -1.0
    nb = n // 8
    for blk in range(1, nb):
        i = 8 * blk
        v0, v1, v2, v3 = ys[i], ys[i + 1], ys[i + 2], ys[i + 3]
        v4, v5, v6, v7 = ys[i + 4], ys[i + 5], ys[i + 6], ys[i + 7]
        r0 += v0 * v0
        r1 += v1 * v1
        r2 += v2 * v2
        r3 += v3 * v3
        r4 += v4 * v4
        r5 += v5 * v5
        r6 += v6 * v6
        r7 += v7 * v7
        a0, a1, a2, a3 = abs(v0), abs(v1), abs(v2), abs(v3)
        a4, a5, a6, a7 = abs(v4), abs(v5), abs(v6), abs(v7)
        m0 = a0 if a0 > m0 else m0
        m1 = a1 if a1 > m1 else m1
        m2 = a2 if a2 > m2 else m2
        m3 = a3 if a3 > m3 else m3
        m4 = a4 if a4 > m4 else m4
        m5 = a5 if a5 > m5 else m5
        m6 = a6 if a6 > m6 else m6
        m7 = a7 if a7 > m7 else m7
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    mx = max(max(max(m0, m1), max(m2, m3)), max(max(m4, m5), max(m6, m7)))
    for i in range(8 * nb, n):
        v = ys[i]
        res += v * v
        a = abs(v)
        mx = a if a > mx else mx
    return res, mx

@njit(cache=True, nogil=True)
def _pairwise(y, x, z, hyp, port, n, st, vals, block_lo, block_max):
    """numpy's pairwise_sum (loops_utils.h.src) of y²: halves rounded down to a
    multiple of 8 until a block of <= 128, without recursion (st: (3, 128) int64 stack of
    lo, n, state; the partial sums go on ``vals``). The blocks come in the order of
    their samples; each one's start and largest |y| go to ``block_lo``, ``block_max``
    (n // 64 + 2 entries); returns (Σ y², number of blocks)."""
    sp = 0
    vp = 0
    nb = 0
    st[0, 0], st[1, 0], st[2, 0] = 0, n, 0
    while sp >= 0:
        lo, m = st[0, sp], st[1, sp]
        if m <= 128:
            s, mx = _leaf(y, x, z, hyp, port, lo, m)
            vals[vp] = s
            block_lo[nb] = lo
            block_max[nb] = mx
            nb += 1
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
    return vals[0], nb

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
def _hypot_range(x, z, h, lo, n):
    """h[i] = hypot(x[i], z[i]) for lo <= i < lo + n, as the C library's (see above).
    (IEEE division: 0/0 is NaN in a lane whose value is not taken.) On views from 0 with
    branch-free lanes, so that the loop is vectorised."""
    xs = x[lo:lo + n]
    zs = z[lo:lo + n]
    hs = h[lo:lo + n]
    rare = 0
    for i in range(n):
        a = abs(xs[i])
        b = abs(zs[i])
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
        common = (ax <= _LARGE) & (ay >= _TINY)
        plain = (common & (ay <= ax * _EPS)) | ((ax <= _LARGE) & (ay < _TINY) & (ax >= ay / _EPS))
        hs[i] = (ax + ay) if plain else r
        rare += 0 if (common | plain) else 1
    if rare:
        for i in range(n):
            a = abs(xs[i])
            b = abs(zs[i])
            ax = b if a < b else a
            ay = a if a < b else b
            common = ax <= _LARGE and ay >= _TINY
            plain = ax <= _LARGE and ay < _TINY and ax >= ay / _EPS
            if not (common or plain):
                hs[i] = math.hypot(xs[i], zs[i])


@njit(cache=True, nogil=True, error_model="numpy")
def _hypot_row(x, z, h):
    """h[i] = hypot(x[i], z[i]) for every i, as the C library's (see above)."""
    _hypot_range(x, z, h, 0, x.shape[0])


@njit(cache=True, nogil=True)
def _fused(O, tasks, first, last, k_out, peak_out, sumsq_out, bad, H, port):
    N = O.shape[1]
    vals = np.empty(128)
    st = np.empty((3, 128), np.int64)
    block_lo = np.empty(N // 64 + 2, np.int64)
    block_max = np.empty(N // 64 + 2)
    for c in range(first, last):
        kind, a, b = tasks[c, 0], tasks[c, 1], tasks[c, 2]
        hyp = kind == 1
        if hyp:
            x, z, y = O[a], O[b], H[tasks[c, 3]]
        else:
            x, z, y = O[a], O[a], O[a]
        # Σ y² in numpy's pairwise order (the hypot written block by block on the way),
        # each block's largest |y| (NaN aside); then the first index of the largest |y|
        # (numpy's argmax of |y|): in the first block that holds it, the first sample
        # equal to it. A NaN makes the sum of squares NaN (squares are >= 0: no other
        # way to a NaN): the caller then takes the numpy path for that task.
        s, nb = _pairwise(y, x, z, hyp, port, N, st, vals, block_lo, block_max)
        sumsq_out[c] = s
        best = -1.0
        for j in range(nb):
            best = block_max[j] if block_max[j] > best else best
        k = 0
        for j in range(nb):
            if block_max[j] == best:
                lo = block_lo[j]
                for i in range(lo, N):
                    if abs(y[i]) == best:
                        k = i
                        break
                break
        k_out[c] = k
        peak_out[c] = best
        bad[c] = s != s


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
        top_l = m if m > top_l else top_l
        top_s = s if s > top_s else top_s
    if nan:
        return math.nan, math.nan
    return top_l, top_s * RPM


@njit(cache=True, nogil=True)
def _ldd_chunk(t, load, QD, Q, j1, c1, j2, c2, x1, x2, has_x, flanks, hl, hs, nl, ns,
               exps, mlim, has_prev, wt0, wq0, out, last, top):
    """One chunk of :meth:`grmtool.output.ldd._Ldd.add` in one pass: bins, flanks, the
    trapezoidal time and revolution weights and the bin sums, each value computed by the
    same operations in the same order as the numpy path (so the same bits). ``wt0``,
    ``wq0``: added to the first sample's weights when ``has_prev`` (the interval from the
    previous chunk).
    A sample with no rotation (weight 0) and a load whose powers cannot overflow
    (<= ``mlim``) adds exactly +0 to the power sums: the powers are skipped for it.
    ``last``: the last sample's flank, load bin, speed bin, |load|, |speed| rpm, |x1|,
    |x2|, angle. ``top``: the chunk's largest |load| and |speed| rpm (as :func:`_ldd_top`,
    NaN never taken): the caller checks that the bins held every sample (else it widens
    them and runs the pass again). A NaN or infinite load or speed makes its bin's
    ``load*time`` or ``speed*time`` sum NaN or infinite (0 * inf is NaN), which the caller
    checks. A value beyond the last bin (or NaN) is counted in the last bin, so that no
    index leaves ``out``."""
    n = t.shape[0]
    ne = exps.shape[0]
    ht_prev = 0.0
    hq_prev = 0.0
    a_here = _combined(Q, 0, j1, c1, j2, c2)
    cur = -1
    r0 = r1 = r2 = r3 = r4 = r5 = p0 = p1 = 0.0
    top_l = 0.0
    top_s = 0.0
    for i in range(n):
        f = load[i]
        m = abs(f)
        s = abs(_combined(QD, i, j1, c1, j2, c2)) * RPM
        top_l = m if m > top_l else top_l
        top_s = s if s > top_s else top_s
        # min(int(m / h), count - 1) for a finite m / h, without converting NaN or inf
        ql = m / hl
        qs = s / hs
        il = np.int64(ql) if ql < nl else nl - 1
        is_ = np.int64(qs) if qs < ns else ns - 1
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
    top[0] = top_l
    top[1] = top_s


# ------------------------------------------------------------------------------ rainflow
@njit(cache=True, nogil=True)
def _turning_points(y, out):
    """:func:`grmtool.output.rainflow.turning_points` of ``y`` in one pass: the indices go
    to ``out`` (len(y) entries), their number is returned. The same comparisons as the
    numpy version (a new distinct value where ``y[i] != y[i-1]``; a turn where the sign of
    the step, ``(next - this) > 0``, changes)."""
    n = y.shape[0]
    if n == 0:
        return 0
    out[0] = 0
    cnt = 1
    m = 1                 # distinct values so far
    last = 0              # the index of the last distinct value
    dprev = False
    for i in range(1, n):
        if y[i] != y[i - 1]:
            d = (y[i] - y[last]) > 0
            if m >= 2 and d != dprev:
                out[cnt] = last
                cnt += 1
            dprev = d
            last = i
            m += 1
    if m >= 2:
        out[cnt] = last
        cnt += 1
    return cnt


@njit(cache=True, nogil=True)
def _rainflow_push(values, stack, sp, cycles, nc):
    """:meth:`grmtool.output.rainflow.Rainflow._push` of each of ``values`` in turn, on
    ``stack[:sp]`` (room for sp + len(values)); the cycles (range, mean, count) go to
    ``cycles[nc:]`` (room for len(values) more). Returns (sp, nc)."""
    for v in values:
        stack[sp] = v
        sp += 1
        while sp >= 3:
            x = abs(stack[sp - 1] - stack[sp - 2])
            y = abs(stack[sp - 2] - stack[sp - 3])
            if x < y:
                break
            if sp == 3:                      # Y contains the starting point
                cycles[nc, 0] = y
                cycles[nc, 1] = 0.5 * (stack[0] + stack[1])
                cycles[nc, 2] = 0.5
                nc += 1
                stack[0] = stack[1]
                stack[1] = stack[2]
                sp = 2
            else:
                cycles[nc, 0] = y
                cycles[nc, 1] = 0.5 * (stack[sp - 2] + stack[sp - 3])
                cycles[nc, 2] = 1.0
                nc += 1
                stack[sp - 3] = stack[sp - 1]
                sp -= 2
    return sp, nc
