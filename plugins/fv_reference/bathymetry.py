"""The bed of every column, as the bottom scheme (:mod:`.kernels_bathymetry`) sees it.

The bottom ``b(x)`` (``case.system.bottom_at``) is sampled at the nodes of
the quadrature rule of the initial cell averages (:func:`.grid.subcell_nodes`:
a 10-point Gauss rule per cell, per piece where the initial data have
breakpoints). A cell is then a row of K sub-columns of bed heights
``beta_k`` and width fractions ``w_k`` (sum 1), and two numbers describe it:

* its mean bottom ``bbar = sum_k w_k beta_k`` (:func:`pmbench.quadrature.
  cell_integrals` of b, the very sum that averaged the initial depth);
* its *storage relation*: the water a level ``eta`` holds,
  ``V(eta) = sum_k w_k max(0, eta - beta_k)`` (depth units: a cell's mean
  depth ``h`` is ``V(eta)``), continuous, piecewise linear, increasing from
  ``V = 0`` at the lowest node. Its inverse, the level of a cell holding
  ``h``, is ``eta = h + bbar`` once every node is under water (``h >=
  h_full = max beta - bbar``) and, below, ``eta = (h + M_j) / W_j`` on the
  segment ``[beta_j, beta_{j+1}]`` of the sorted nodes, with the cumulative
  weights ``W_j = sum_{i<=j} w_i`` and moments ``M_j = sum_{i<=j} w_i beta_i``.

Why the nodes of the initial rule: the initial depth of still water at level
``eta0`` is ``h_j = sum_k w_k max(0, eta0 - beta_k)`` (that rule applied to
``max(0, eta0 - b)``), so its level by the storage relation is ``eta0`` to
round-off in every wet cell, the partly wet ones at a shoreline included,
whatever the quadrature error of a kink inside a cell. A single bottom value
per cell could not do this: ``max(0, eta0 - bbar) != h_j`` in a cell that
the shoreline crosses.

Ghost columns get the bed of the cell they copy (:mod:`.boundaries`): the
mirrored cell at a wall, the edge cell at an outflow end, the periodic image.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from pmbench.quadrature import cell_integrals

from .boundaries import OUTFLOW, PERIODIC, REFLECTIVE
from .grid import GHOSTS, QUADRATURE_ORDER, subcell_nodes


class Bed(NamedTuple):
    """Per column ``k`` of a state array (ghosts included): ``bbar[k]``,
    ``hfull[k]``, and the sorted nodes ``start[k] .. start[k+1]`` of ``beta``
    with their ``wcum``, ``mcum`` (``W_j``, ``M_j``) and ``vcum`` (``V(beta_j)``)."""
    bbar: np.ndarray
    hfull: np.ndarray
    start: np.ndarray
    beta: np.ndarray
    wcum: np.ndarray
    mcum: np.ndarray
    vcum: np.ndarray


def ghost_sources(n: int, left: int, right: int) -> np.ndarray:
    """The interior cell (0 .. n-1) whose bed each of the n + 4 columns has."""
    src = np.empty(n + 2 * GHOSTS, dtype=np.int64)
    src[GHOSTS:GHOSTS + n] = np.arange(n)
    src[:GHOSTS] = {PERIODIC: [n - 2, n - 1], REFLECTIVE: [1, 0], OUTFLOW: [0, 0]}[left]
    src[GHOSTS + n:] = {PERIODIC: [0, 1], REFLECTIVE: [n - 1, n - 2], OUTFLOW: [n - 1, n - 1]}[right]
    return src


def build_bed(case, edges: np.ndarray, left: int, right: int) -> Bed:
    """The :class:`Bed` of the n cells between ``edges`` and of their ghosts."""
    n = len(edges) - 1
    params, system = case.parameters, case.system
    breakpoints = case.initial.breakpoints(case.domain)

    def bottom(x):
        return {"b": np.asarray(system.bottom_at(params, x), dtype=float)}

    bbar = cell_integrals(bottom, edges, breakpoints, order=QUADRATURE_ORDER)["b"] / np.diff(edges)
    x, w, cell = subcell_nodes(edges, breakpoints)
    beta = bottom(x)["b"]
    if not np.all(np.isfinite(beta)):
        raise ValueError("the bottom is not finite at every quadrature node")
    counts = np.bincount(cell, minlength=n)
    width = int(counts.max())
    # one row per cell, padded at the end (+inf bottom, no width) to the longest cell
    rows_beta = np.full((n, width), np.inf)
    rows_w = np.zeros((n, width))
    slot = np.arange(len(cell)) - np.repeat(np.cumsum(counts) - counts, counts)
    rows_beta[cell, slot] = beta
    rows_w[cell, slot] = w
    order = np.argsort(rows_beta, axis=1, kind="stable")
    rows_beta = np.take_along_axis(rows_beta, order, axis=1)
    rows_w = np.take_along_axis(rows_w, order, axis=1)
    finite_beta = np.where(np.isfinite(rows_beta), rows_beta, 0.0)
    rows_wcum = np.cumsum(rows_w, axis=1)
    rows_mcum = np.cumsum(rows_w * finite_beta, axis=1)
    rows_vcum = np.zeros((n, width))
    rows_vcum[:, 1:] = rows_wcum[:, :-1] * finite_beta[:, 1:] - rows_mcum[:, :-1]
    top = np.max(np.where(np.isfinite(rows_beta), rows_beta, -np.inf), axis=1)

    src = ghost_sources(n, left, right)
    col_counts = counts[src]
    start = np.concatenate(([0], np.cumsum(col_counts))).astype(np.int64)
    keep = np.arange(width)[None, :] < col_counts[:, None]

    def flat(rows):
        return np.ascontiguousarray(rows[src][keep])

    return Bed(bbar=np.ascontiguousarray(bbar[src]), hfull=np.ascontiguousarray((top - bbar)[src]), start=start,
               beta=flat(rows_beta), wcum=flat(rows_wcum), mcum=flat(rows_mcum), vcum=flat(rows_vcum))


def level_of(bed: Bed, k: int, h: float) -> float:
    """The storage relation's inverse in plain Python (the kernel has its own): the
    level of column k holding mean depth h."""
    if h >= bed.hfull[k]:
        return h + bed.bbar[k]
    s, e = int(bed.start[k]), int(bed.start[k + 1])
    if h <= 0.0:
        return float(bed.beta[s])
    j = s
    while j + 1 < e - 1 and bed.vcum[j + 1] <= h:
        j += 1
    return (h + bed.mcum[j]) / bed.wcum[j]
