"""The bottom b(x) (numba): its table, the free surface at the particles, the bottom's force on a particle's water.

Shallow water over a bottom, ``(h u)_t + (h u^2 + g h^2/2)_x = -g h b'(x)``. Over the
cell ``[e_-, e_+]`` of particle j (the edges of its cell: the midpoints to its wet
neighbours, a domain end, or a front node) the momentum balance is

    m_j du_j/dt = P_{j-1/2} - P_{j+1/2} + S_j,      S_j = -g int_{e_-}^{e_+} h b' dx.

**Free-surface form.** What the pressure sees is reconstructed from the free
surface ``eta = h + b``, not from h: the MLS slopes ``sigma_j`` are those of eta
(:func:`.slopes.slopes_of`; a front node carries ``eta = b`` there, h = 0), and
the interface depths of a pair with gap d and bottom ``b_f`` at its interface are

    h_L = eta_j + sigma_j d/2 - b_f,      h_R = eta_{j+1} - sigma_{j+1} d/2 - b_f

(never below 0: a reconstructed surface below the bed is a dry interface),
so the pressure ``p* = g (h_L^2 + h_R^2)/4`` and the residual jumps of the
dissipation (:mod:`.pairs`: ``dh* = h_R - h_L = eta_R - eta_L``, ``du*``) are those
of the surface. The source is the integral of ``-g H b'`` for the particle's own
depth profile ``H(x) = eta_j + sigma_j (x - x_j) - b(x)`` (:func:`cell_source`):

    S_j = -g [ (D_+ - D_-) (h_j - (D_+ + D_-)/2) + sigma_j (R D_+ + L D_- - I_j) ],

with ``D_-+ = b(e_-+) - b(x_j)``, ``L = x_j - e_-``, ``R = e_+ - x_j`` and
``I_j = int (b - b(x_j)) dx`` over the cell by the parabola through the three
bottom values (exact for a quadratic bottom, Thacker's bowl; in closed form
in :func:`cell_source`). (Derivation:
``int H b' = h_j int b' + sigma int (x - x_j) b' - int (b - b_j) b'``, the middle
term by parts.) Every term is a bottom difference, so ``S_j = 0`` exactly on a
flat bottom; on a smooth one ``S_j = -g h_j b'(x_j) V_j + O(V^2)``. It is kept
within ``FORCE_BOUND = 4`` times the particle's weight along the mean bottom
slope of its cell, ``g m_j |b_+ - b_-| / (e_+ - e_-)``: a thin film's linear
profile over a curved bed can hold far more water than the particle has,
and its acceleration must stay of the order of ``g b'``. A lake at rest needs
``(h_+ + h_-)/(2 h_j) (e_+ - e_-)/V_j`` of it: about 1 away from a shore, and
next to one (``h_+ = 0``, the cell reaching the node s away, ``h_-`` the depth
at the inner edge, ``h_- / h_N = 1 + d/(2 s)`` on a linear shore)
``(1 + d/(2 s))/2 <= 1.5`` for ``s >= d/4``: the bound never acts on a lake.

**Why a lake at rest produces no force (the discrete argument).** Let
``eta_j = eta0`` at every wet particle and u = 0.

1. Every slope of eta vanishes: the three-point fit and the limiter of a
   constant give zero, the ghosts beyond walls and open ends carry the
   surface of the particles they copy (eta0), and a front node carries
   ``b(x_node) = eta0``: it sits where the line through the last two surface
   values meets the bottom (:mod:`.front`), here the level eta0 itself.
2. So at every interface of two wet particles ``h_L = h_R = eta0 - b_f =: h_f``;
   the residual jumps of eta and u vanish, so the viscous pressure and the
   mass flux do (no mass moves), and ``P_f = p* = g h_f^2/2``.
3. With ``sigma_j = 0``, ``S_j = -g (D_+ - D_-)(h_j - (D_+ + D_-)/2)
   = (g/2) (h_+^2 - h_-^2)`` with ``h_-+ = h_j - D_-+ = eta0 - b(e_-+)``, the depths
   at the particle's two edges.
4. The edges of the source are the interfaces of the pressure: the cell edges
   are the pair midpoints where ``b_f`` is taken; at a wall the mirror ghost's
   interface is the wall, the cell's edge; at an open end both take ``b(a)``.
   So ``h_-+`` are the ``h_f`` of step 2 and ``P_- - P_+ + S_j = (g/2)(h_-^2 - h_+^2)
   + (g/2)(h_+^2 - h_-^2) = 0`` identically, whatever the bottom values are.
5. Next to a shoreline the last wet particle's cell reaches the front node,
   where no pressure acts, and the node is its source edge:
   ``D_+ = b(x_node) - b_N = eta0 - b_N = h_N``, so ``S_N = -(g/2)(h_N - D_-)^2
   = -(g/2) h_-^2`` cancels ``P_-`` again (the bound of 4 weights does not act:
   the shore is at least a quarter gap away). The node stays: water at rest
   is no dam-break fan, so the rule that places it is the surface line
   (:func:`.front.shore_distance`), and it returns the position the node had
   when the initial masses were made (:func:`.initial.shores_at_start`).
6. No force, no exchange: x and m, hence ``h = m / V``, stay; nothing dries or
   wets. In floating point eta is level only to round-off (``h_j = m_j / V_j``
   and ``b_j`` are rounded), so the forces are ``O(eps g h^2)`` and what moves
   moves by round-off.

The same reconstruction makes Thacker's planar surface nearly exact: the
three-point fit reproduces a linear eta, the limiter keeps it (monotone), the
residual jumps of a linear eta and a uniform u vanish, and the pressures plus
the source give ``-g sigma int_cell H dx ~ -g eta_x m_j``: a uniform
acceleration, so the lens translates with its shorelines on the surface line
(measured: L1(h) 8.8e-7 and the shorelines within 3.5e-6 after one period at
n = 800, second order from n = 200).

**Wet and dry.** Besides the clipped interface depths and the bounded
source, the mass exchange of a pair is capped at half its donor's mass per
forward-Euler stage (:func:`.kernels._pair_rates`), so no mass goes negative,
and a negative mass is a failed run, not a front node.

**Table.** numba cannot call the case's bottom expression, so the solver
tabulates it once (:func:`bottom_table`): the exact b at the initial wet
particles and on a uniform grid of ``(b - a)/(4 n)``, linear in between
(``bottom[0]`` the sorted nodes, ``bottom[1]`` the values; an empty table is a
flat bottom). The initial particles are nodes, so the discrete surface
``h_j + b(x_j)`` at t = 0 is the exact one (a lake level to round-off); the
interpolation error elsewhere, ``b'' dx^2/128``, is far below the scheme's
(and the well-balancing holds for the tabulated bottom whatever it is).
"""

from __future__ import annotations

import numpy as np
from numba import njit

TABLE_PER_PARTICLE = 4  # uniform table nodes per initial mean spacing
FORCE_BOUND = 4.0  # the bottom's force on a particle at most this times its weight along the bottom


def bottom_table(case, x_wet, n: int) -> np.ndarray:
    """``(2, M)`` array: the sorted nodes (the initial wet particles and a uniform
    grid of ``TABLE_PER_PARTICLE n + 1`` points over the domain) and the exact
    bottom there; ``(2, 0)`` for a flat bottom."""
    if case.system.flat(case.parameters):
        return np.zeros((2, 0))
    a, b = (float(v) for v in case.domain.x)
    nodes = np.unique(np.concatenate((np.linspace(a, b, TABLE_PER_PARTICLE * int(n) + 1), np.asarray(x_wet, float))))
    values = np.asarray(case.system.bottom_at(case.parameters, nodes), dtype=float)
    return np.ascontiguousarray(np.vstack((nodes, values)))


@njit(cache=True)
def _between(tx, tb, i, x):
    """b at x from the table segment i (constant beyond the table's ends)."""
    if x <= tx[0]:
        return tb[0]
    if x >= tx[tx.shape[0] - 1]:
        return tb[tx.shape[0] - 1]
    return tb[i] + (x - tx[i]) * ((tb[i + 1] - tb[i]) / (tx[i + 1] - tx[i]))


@njit(cache=True)
def _segment(tx, x):
    """The table segment ``i`` with ``tx[i] <= x < tx[i+1]`` (clipped to the table), by bisection."""
    lo = 0
    hi = tx.shape[0] - 2
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if tx[mid] <= x:
            lo = mid
        else:
            hi = mid - 1
    return lo


@njit(cache=True)
def bottom_at(bottom, x):
    """b(x) from the table (binary search; a node returns its value exactly)."""
    tx = bottom[0]
    return _between(tx, bottom[1], _segment(tx, x), x)


@njit(cache=True)
def bottom_points(bottom, x, bp, bm):
    """``bp[j] = b(x_j)`` and ``bm[j] = b((x_j + x_{j+1})/2)`` for sorted x, in one
    walk along the table (the queries x_0, mid_0, x_1, ... increase)."""
    tx = bottom[0]
    tb = bottom[1]
    n = x.shape[0]
    if n == 0:
        return
    last = tx.shape[0] - 2
    i = _segment(tx, x[0])
    for j in range(n):
        q = x[j]
        while i < last and tx[i + 1] <= q:
            i += 1
        bp[j] = _between(tx, tb, i, q)
        if j + 1 < n:
            q = 0.5 * (x[j] + x[j + 1])
            while i < last and tx[i + 1] <= q:
                i += 1
            bm[j] = _between(tx, tb, i, q)


@njit(cache=True)
def extend_values(q, first, ne, left_bc, right_bc, reflective):
    """The extended array of a particle field q with the ghosts that
    :func:`.kernels.extend` made (``first`` before, the rest after): a mirror
    ghost carries the value of the particle it mirrors, an outflow ghost the end
    particle's (the surface eta is continued as h is)."""
    n = q.shape[0]
    qe = np.empty(ne)
    for j in range(n):
        qe[first + j] = q[j]
    for k in range(1, first + 1):
        qe[first - k] = q[k - 1] if left_bc == reflective else q[0]
    for k in range(1, ne - first - n + 1):
        qe[first + n - 1 + k] = q[n - k] if right_bc == reflective else q[n - 1]
    return qe


@njit(cache=True)
def cell_source(h_j, x_j, b_j, sigma, el, bl, er, br, m_j, g):
    """``S_j = -g int_{e_-}^{e_+} H b' dx`` for the particle's depth profile
    ``H = h_j + sigma (x - x_j) - (b(x) - b_j)`` (module docstring), the bottom over
    the cell the parabola through ``(e_-, b_-)``, ``(x_j, b_j)``, ``(e_+, b_+)``
    (exact for a quadratic bottom): then ``R D_+ + L D_- - I_j = D_+ (4R^2 - RL +
    L^2)/(6R) + D_- (4L^2 - RL + R^2)/(6L)`` (for a linear bottom of slope beta
    both are ``beta (R^2 - L^2)/2``, the exact ``int (x - x_j) b' dx``).

    Every term is a bottom difference, so S vanishes exactly where the bottom is
    flat. It is kept within ``FORCE_BOUND g m_j |b_+ - b_-| / (e_+ - e_-)``: a
    thin film's profile over a curved bed can hold far more (or less) water
    than the particle has, and its force must stay of the order of its weight
    along the bottom (the bound is 4; a lake at rest needs at most 1.5 of it,
    module docstring)."""
    left = x_j - el
    right = er - x_j
    dm = bl - b_j
    dp = br - b_j
    lr = left * right
    moment = (dp * (4.0 * right * right - lr + left * left) / right
              + dm * (4.0 * left * left - lr + right * right) / left) / 6.0
    force = -g * ((dp - dm) * (h_j - 0.5 * (dp + dm)) + sigma * moment)
    most = FORCE_BOUND * g * m_j * abs(dp - dm) / (left + right)
    return min(max(force, -most), most)
