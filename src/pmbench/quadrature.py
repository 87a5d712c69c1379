"""Gauss-Legendre quadrature over cells split at breakpoints.

The exact solutions are smooth (often polynomial) between their wave
positions, so integrating each cell piecewise between the breakpoints that
fall inside it with an ``order``-point Gauss rule gives cell averages to
round-off: a rule of ``order`` points is exact for polynomials of degree
``2 order - 1`` (rarefaction fans of Euler with gamma = 1.4 are degree 5 in x,
their energy density degree 7).
"""

from __future__ import annotations

import numpy as np


def subcell_rule(edges, breakpoints=(), order: int = 10):
    """The rule of :func:`cell_integrals`: each cell split at the breakpoints
    inside it, an ``order``-point Gauss rule on each piece. Returns ``x`` (the
    nodes, piece by piece), ``half`` (each piece's half width), ``weights``
    (the Gauss weights on [-1, 1]) and ``cell`` (the cell of each piece):
    ``int_piece f = half * sum(weights * f(x of the piece))``."""
    edges = np.asarray(edges, dtype=float)
    bps = np.asarray(breakpoints, dtype=float).reshape(-1)
    bps = np.unique(bps[(bps > edges[0]) & (bps < edges[-1])])
    allpts = np.unique(np.concatenate([edges, bps]))
    lo, hi = allpts[:-1], allpts[1:]
    nodes, weights = np.polynomial.legendre.leggauss(order)
    mid = 0.5 * (lo + hi)
    half = 0.5 * (hi - lo)
    x = (mid[:, None] + half[:, None] * nodes[None, :]).ravel()
    cell = np.searchsorted(edges, mid, side="right") - 1
    return x, half, weights, cell


def cell_integrals(func, edges, breakpoints=(), order: int = 10):
    """Integrals of ``func(x) -> dict of arrays`` over each cell ``[edges[i], edges[i+1]]``.

    Each cell is split at the breakpoints inside it; every piece gets an
    ``order``-point Gauss rule (:func:`subcell_rule`). Returns a dict of arrays
    of length ``len(edges) - 1``.
    """
    xq, half, weights, cell = subcell_rule(edges, breakpoints, order)
    values = func(xq)
    ncell = len(edges) - 1
    out = {}
    for key, val in values.items():
        piece = (np.asarray(val, dtype=float).reshape(len(half), order) * weights[None, :]).sum(axis=1) * half
        out[key] = np.bincount(cell, weights=piece, minlength=ncell)[:ncell]
    return out


def integrate(func, a: float, b: float, breakpoints=(), pieces: int = 64, order: int = 10):
    """``int_a^b func`` (dict of arrays) over ``pieces`` equal sub-intervals, split at breakpoints."""
    edges = np.linspace(a, b, pieces + 1)
    return {k: float(v.sum()) for k, v in cell_integrals(func, edges, breakpoints, order).items()}
