"""The grid: n equal cells over the domain with two ghost cells at each end,
and the exact initial cell averages.

Cell ``j`` (0-based, interior) is ``[a + j dx, a + (j+1) dx]`` and sits in
column ``j + 2`` of every state array ``U[m, n + 4]``. The initial averages
``U_j = (1/dx) int_cell U(q0(x)) dx`` are integrated with a 10-point Gauss rule
on each piece between the data's breakpoints (jumps and kinks), which is exact
for piecewise-polynomial data of degree <= 19 and accurate to round-off for
smooth expressions at these cell sizes. :func:`subcell_nodes` gives the nodes
and weights of that same rule, so that a bottom sampled there (see
:mod:`.bathymetry`) is averaged exactly as the initial data were.
"""

from __future__ import annotations

import numpy as np

from pmbench.quadrature import cell_integrals, subcell_rule

GHOSTS = 2
QUADRATURE_ORDER = 10  # the default of cell_integrals, which initial_state uses


def cell_edges(domain, n: int) -> np.ndarray:
    a, b = domain.x
    return np.linspace(a, b, n + 1)


def initial_state(case, edges: np.ndarray) -> np.ndarray:
    """``U[m, n + 4]``: the exact cell averages of the conserved densities (rows in
    the order of ``case.system.conserved``); ghost columns left zero."""
    system, params, init, domain = case.system, case.parameters, case.initial, case.domain

    def densities(x):
        return system.conserved_densities(init.evaluate(x, domain), params, x)

    sums = cell_integrals(densities, edges, init.breakpoints(domain), order=QUADRATURE_ORDER)
    dx = np.diff(edges)
    n = len(edges) - 1
    U = np.zeros((len(system.conserved), n + 2 * GHOSTS))
    for row, name in enumerate(system.conserved):
        U[row, GHOSTS:GHOSTS + n] = sums[name] / dx
    return U


def face_positions(domain, n: int) -> np.ndarray:
    """Positions of the n + 5 faces of the n + 4 columns (face k is the left face
    of column k), wrapped into [a, b) on a periodic domain so that the two
    images of a periodic face are the same point."""
    a, b = domain.x
    dx = (b - a) / n
    k = np.arange(n + 2 * GHOSTS + 1) - GHOSTS
    if domain.periodic:
        k = np.mod(k, n)
    return a + dx * k


def subcell_nodes(edges: np.ndarray, breakpoints=(), order: int = QUADRATURE_ORDER):
    """The nodes ``x``, the weights ``w`` (fractions of their cell's width, summing
    to 1 in each cell) and the interior cell index ``cell`` of the quadrature
    rule of :func:`initial_state`: each cell split at the breakpoints inside it,
    an ``order``-point Gauss rule on each piece: the rule of
    :func:`pmbench.quadrature.cell_integrals` (:func:`~pmbench.quadrature.subcell_rule`),
    so a function sampled here takes the same values as in the initial averages."""
    edges = np.asarray(edges, dtype=float)
    x, half, weights, cell = subcell_rule(edges, breakpoints, order)
    width = np.diff(edges)
    w = (half[:, None] * weights[None, :] / width[cell][:, None]).ravel()
    return x, w, np.repeat(cell, order)
