"""The mass form of the depth (numba): ``h_j = m_j / V_j`` from the particle masses and cells.

``V_j`` is the particle's cell: from the midpoint to its left wet neighbour to
the midpoint to its right one, ``(x_{j+1} - x_{j-1}) / 2``; at a domain end
the cell reaches the end (a wall, or an open end where the boundary mass flux
enters or leaves the end particle, :mod:`.kernels`); next to a front node it
reaches the node (where :func:`.front.place_fronts_mass` puts the end of the
water). The cells tile the wet region, so ``sum_j h_j V_j = sum_j m_j``: the
integral of the linear reconstruction (:mod:`.reconstruct`) equals the
particle mass exactly, away from dry fronts.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def mass_cells(x, m, a, b):
    """Cell lengths ``V_j`` of the wet particles (``m_j > 0``; 0 for front nodes,
    NaN for an end particle whose cell has shrunk to nothing)."""
    n = x.shape[0]
    v = np.zeros(n)
    for j in range(n):
        if not m[j] > 0.0:
            continue
        if j == 0:
            left = x[0] - a
        elif m[j - 1] > 0.0:
            left = 0.5 * (x[j] - x[j - 1])
        else:
            left = x[j] - x[j - 1]  # to the front node
        if j == n - 1:
            right = b - x[n - 1]
        elif m[j + 1] > 0.0:
            right = 0.5 * (x[j + 1] - x[j])
        else:
            right = x[j + 1] - x[j]
        v[j] = left + right if left + right > 0.0 else np.nan
    return v


@njit(cache=True)
def depth_from_mass(x, m, h, a, b):
    """Set ``h_j = m_j / V_j`` in place (:func:`mass_cells`); front nodes get ``h = 0``."""
    v = mass_cells(x, m, a, b)
    for j in range(x.shape[0]):
        h[j] = m[j] / v[j] if m[j] > 0.0 else 0.0
