"""Piecewise-linear initial data of :class:`~.lax_oleinik.LaxOleinik`: the
values, the antiderivative, one period repeated along the line, the linear
pieces and jumps the Hopf-Lax minimisation runs over, and the sampling of
smooth data with its L1 error bound.

Data are breakpoints ``p`` (non-decreasing; a point given twice is a jump)
with values ``w``, right-continuous, linear in between, constant beyond the
ends. The antiderivative ``V0(y) = int_{p_0}^{y} w`` is piecewise quadratic:
exact trapezoids between breakpoints, summed with Kahan compensation.
Sampling smooth ``u0`` at ``m + 1`` equidistant points with step ``delta`` errs
by at most ``delta^2 max|u0''| / 8`` pointwise, so by
``(b - a) delta^2 max|u0''| / 8`` in L1; the entropy solution operator is
L1-contractive, so the exact solutions differ by no more at any time.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


def piecewise_linear(p: np.ndarray, w: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Right-continuous piecewise-linear interpolation, constant beyond the ends;
    a repeated breakpoint is a jump."""
    if p.size == 1:
        return np.full(x.shape, float(w[0]))
    i = np.clip(np.searchsorted(p, x, side="right") - 1, 0, p.size - 2)
    dp = p[i + 1] - p[i]
    with np.errstate(all="ignore"):
        lam = np.where(dp > 0, (x - p[i]) / np.where(dp > 0, dp, 1.0), 1.0)
    out = w[i] + np.clip(lam, 0.0, 1.0) * (w[i + 1] - w[i])
    out = np.where(x < p[0], w[0], out)
    return np.where(x >= p[-1], w[-1], out)


@njit(cache=True)
def compensated_cumtrapz(p, w):
    """V_i = int_{p_0}^{p_i} v0 for piecewise-linear v0 (trapezoids, Kahan-summed)."""
    n = p.size
    out = np.zeros(n)
    s = 0.0
    c = 0.0
    for i in range(n - 1):
        term = 0.5 * (p[i + 1] - p[i]) * (w[i] + w[i + 1]) - c
        tmp = s + term
        c = (tmp - s) - term
        s = tmp
        out[i + 1] = s
    return out


def one_period(p, w, a, b):
    """The data on [a, b] with breakpoints a and b (a jump at a or b is
    dropped: its outer value lies outside [a, b))."""
    if p.size >= 2 and p[0] == p[1] == a:
        p, w = p[1:], w[1:]
    if p.size >= 2 and p[-1] == p[-2] == b:
        p, w = p[:-1], w[:-1]
    if p[0] > a:
        p, w = np.concatenate([[a], p]), np.concatenate([[w[0]], w])
    if p[-1] < b:
        p, w = np.concatenate([p, [b]]), np.concatenate([w, [w[-1]]])
    return p, w


def drop_repeats(p, w):
    """Merge repeated points with equal values (no jump there)."""
    keep = np.ones(p.size, bool)
    keep[1:] = ~((p[1:] == p[:-1]) & (w[1:] == w[:-1]))
    return p[keep], w[keep]


def periodic_line(p, w, a: float, L: float, K: int):
    """One period ``p, w`` of [a, a + L] repeated K times on each side:
    breakpoints, values, and V0 at the breakpoints with V0(a) = 0."""
    blocks = [a + m * L + (p - a) for m in range(-K, K + 1)]
    for m in range(len(blocks) - 1):  # the junctions coincide exactly
        blocks[m][-1] = blocks[m + 1][0]
    P = np.concatenate(blocks)
    W = np.tile(w, 2 * K + 1)
    P, W = drop_repeats(P, W)
    V = compensated_cumtrapz(P, W)
    V -= V[int(np.searchsorted(P, a, side="left"))]
    return P, W, V


def source_arrays(P, W, V, line: bool) -> dict:
    """The linear pieces and jumps of the data ``P, W`` (V0 = V at the
    breakpoints) in y order, each with its order index; on the line (``line``)
    also the constant states beyond the ends."""
    n = P.size
    dp = np.diff(P)
    jump = dp == 0
    keep = ~jump | (W[:-1] != W[1:])
    i = np.nonzero(keep)[0]
    with np.errstate(all="ignore"):
        slope = np.where(jump[i], 0.0, (W[i + 1] - W[i]) / np.where(jump[i], 1.0, dp[i]))
    src = {
        "is_jump": jump[i].copy(),
        "ylo": P[i].copy(),
        "yhi": P[i + 1].copy(),
        "yref": P[i].copy(),
        "vref": W[i].copy(),
        "slope": slope,
        "Vref": V[i].copy(),
        "vminus": W[i].copy(),
        "vplus": W[i + 1].copy(),
        "order": (i + 1).astype(np.int64),
    }
    if line:  # constant ends on the line
        ends = {
            "is_jump": ([False], [False]),
            "ylo": ([-np.inf], [P[-1]]),
            "yhi": ([P[0]], [np.inf]),
            "yref": ([P[0]], [P[-1]]),
            "vref": ([W[0]], [W[-1]]),
            "slope": ([0.0], [0.0]),
            "Vref": ([V[0]], [V[-1]]),
            "vminus": ([W[0]], [W[-1]]),
            "vplus": ([W[0]], [W[-1]]),
            "order": ([0], [n]),
        }
        for k, (left, right) in ends.items():
            dtype = src[k].dtype
            src[k] = np.concatenate([np.asarray(left, dtype=dtype), src[k], np.asarray(right, dtype=dtype)])
    return src


def sample_smooth(u0, a: float, b: float, pieces, M2, target_l1_error: float, max_pieces: int):
    """(pieces, points, values, M2): u0 at ``pieces + 1`` equidistant points of [a, b]
    and the bound ``M2`` on ``max|u0''|`` (the one given, or estimated by second
    differences on the sampling grid and a 4097-point grid). ``pieces`` None:
    the smallest power of two (>= 1024, <= max_pieces) whose L1 bound
    ``(b - a)^3 M2 / (8 pieces^2)`` is at most ``target_l1_error``."""

    def second_differences(uu):
        """max |u0''| estimated by second differences of samples on a uniform grid of [a, b]."""
        h = (b - a) / (uu.size - 1)
        return float(np.max(np.abs(uu[2:] - 2.0 * uu[1:-1] + uu[:-2]))) / (h * h) if uu.size >= 3 else 0.0

    def second_derivative_estimate(n):
        return second_differences(np.asarray(u0(np.linspace(a, b, n + 1)), dtype=float))

    if pieces is None:
        m2 = M2 if M2 is not None else second_derivative_estimate(4096)
        need = math.sqrt((b - a) ** 3 * m2 / (8.0 * target_l1_error)) if m2 > 0 else 1.0
        pieces = 1024
        while pieces < need and pieces < max_pieces:
            pieces *= 2
    pieces = int(pieces)
    points = np.linspace(a, b, pieces + 1)
    values = np.asarray(u0(points), dtype=float).copy()
    if M2 is None:
        M2 = max(second_derivative_estimate(4096), second_differences(values))
    return pieces, points, values, M2
