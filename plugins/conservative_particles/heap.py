"""A 4-ary min-heap of events in one array, for numba.

Entry k is the row ``H[k] = (time, id, version, type)`` (the integers stored
exactly as float64): a row is 32 bytes and the four children of a node are
contiguous, so a sift touches one or two cache lines per level and the depth
is log4 n -- the heap holds one event per particle pair, 10^6 and more.

An entry is *stale* (skipped when popped) once ``version`` differs from the
current version of element ``id``: lazy invalidation, so a changed pair costs
one push, O(log n), and no search. ``meta[M_HSIZE]`` holds the number of entries.
"""

from __future__ import annotations

from numba import njit

from .layout import M_HSIZE


@njit(cache=True)
def heap_push(H, meta, t, i, v, ty):
    """Insert (t, i, v, ty) and sift up."""
    k = meta[M_HSIZE]
    meta[M_HSIZE] = k + 1
    while k > 0:
        p = (k - 1) >> 2
        if H[p, 0] <= t:
            break
        H[k, 0] = H[p, 0]
        H[k, 1] = H[p, 1]
        H[k, 2] = H[p, 2]
        H[k, 3] = H[p, 3]
        k = p
    H[k, 0] = t
    H[k, 1] = i
    H[k, 2] = v
    H[k, 3] = ty


@njit(cache=True)
def _sift_down(H, n, k, t, i, v, ty):
    while True:
        c = 4 * k + 1
        if c >= n:
            break
        best = c
        bt = H[c, 0]
        last = min(c + 4, n)
        for d in range(c + 1, last):
            if H[d, 0] < bt:
                bt = H[d, 0]
                best = d
        if bt >= t:
            break
        H[k, 0] = H[best, 0]
        H[k, 1] = H[best, 1]
        H[k, 2] = H[best, 2]
        H[k, 3] = H[best, 3]
        k = best
    H[k, 0] = t
    H[k, 1] = i
    H[k, 2] = v
    H[k, 3] = ty


@njit(cache=True)
def heap_pop(H, meta):
    """Remove the root (the earliest event)."""
    n = meta[M_HSIZE] - 1
    meta[M_HSIZE] = n
    if n <= 0:
        return
    _sift_down(H, n, 0, H[n, 0], H[n, 1], H[n, 2], H[n, 3])


@njit(cache=True)
def heap_compact(H, meta, VER, KIND):
    """Drop the stale entries and rebuild the heap in place (O(n))."""
    n = meta[M_HSIZE]
    m = 0
    for k in range(n):
        i = int(H[k, 1])
        if KIND[i] >= 0 and VER[i] == int(H[k, 2]):
            H[m, 0] = H[k, 0]
            H[m, 1] = H[k, 1]
            H[m, 2] = H[k, 2]
            H[m, 3] = H[k, 3]
            m += 1
    meta[M_HSIZE] = m
    for s in range((m - 2) >> 2, -1, -1):
        _sift_down(H, m, s, H[s, 0], H[s, 1], H[s, 2], H[s, 3])
