"""What the time loop measures and checks (numba): the step size, admissibility, cells, totals, boundary fluxes.

:func:`time_step` is the step of :func:`.advance.advance`, :func:`check_state`
its admissibility check after the Runge-Kutta step; :func:`cell_lengths`,
:func:`totals` and :func:`boundary_flux` are what the history and the
diagnostics of :mod:`.solver` are made of (re-exported by :mod:`.kernels`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

OUTFLOW, REFLECTIVE = 0, 1


@njit(cache=True)
def time_step(x, h, u, g, cfl, nu, beta, kappa, placed_nodes=False):
    """``(dt, j)``: the step and the particle that limits it,

        dt = cfl min_j s_j / w_j,   w_j = max(c_j + |du_j|, 2 nu (c_j + 2 beta |du_j|), 2 kappa c_j),

    ``s_j`` the smaller of the particle's gaps, ``c_j = sqrt(g h_j)``, ``|du_j|``
    its larger velocity jump to a neighbour; at the two end particles
    ``|u_j| + c_j`` takes the place of ``c_j + |du_j|``, except (with
    ``placed_nodes``, over a bottom) at a front node, which is placed with its
    wet neighbour at every stage and needs no step of its own. dt = 0 for a
    degenerate gap.

    Why these speeds. The particles move with the fluid, so what limits the
    step is Galilean invariant: the waves run at c relative to the particles,
    and neighbours close in at |du|, which cfl < 1 keeps below one gap per step.
    Only the end particles see the absolute velocity: the open-end management
    expects an end particle to move by less than a gap per step, and at a wall
    its distance to the wall is about half a gap (for subcritical flow |u| < c,
    cfl < 1 keeps it inside). The dissipative pair terms: on the grid-scale
    mode the limiter zeroes the slopes and the centred acoustic terms vanish,
    so u and h decouple and damp at the rates ``4 nu (c + 2 beta |du|) / s`` (Pi,
    the quadratic term linearised) and ``4 kappa c / s`` (F); the larger of the
    two, not their sum, is the eigenvalue, and ``w`` makes it ``2 w / s``, inside
    the negative real interval of SSP-RK3 (2.51) / SSP-RK2 (2) for cfl <= 1.25 / 1.
    Over all modes, linearised on uniform particles (eigenvalues
    ``(c dt / s) (-4 nu sin^2(theta/2) +- i sqrt(sin^2 theta (3/2 - cos(theta)/2)))``
    for nu = kappa), SSP-RK3 is stable up to ``c dt / s`` = 1.19 with the Rusanov
    values nu = kappa = 1/2 and 1.39 without dissipation; SSP-RK2 up to 1.0,
    and not at all without dissipation."""
    n = x.shape[0]
    best = np.inf
    which = 0
    for j in range(n):
        s = np.inf
        jump = 0.0
        if j > 0:
            s = x[j] - x[j - 1]
            jump = abs(u[j] - u[j - 1])
        if j + 1 < n:
            s = min(s, x[j + 1] - x[j])
            jump = max(jump, abs(u[j + 1] - u[j]))
        if not s > 0.0:
            return 0.0, j
        c = math.sqrt(g * max(h[j], 0.0))
        end = (j == 0 or j == n - 1) and not (placed_nodes and h[j] <= 0.0)
        w = abs(u[j]) + c if end else c + jump
        w = max(w, 2.0 * nu * (c + 2.0 * beta * jump), 2.0 * kappa * c)
        if w > 0.0 and cfl * s / w < best:
            best = cfl * s / w
            which = j
    return best, which


@njit(cache=True)
def check_state(x, h, u, m, a, b, left_bc, right_bc):
    """0 if the state is admissible, else a code: 1 non-finite, 2 negative depth
    (or mass: in the mass form a negative mass would give h = 0 and pass for a
    front node), 3 particles out of order (crossed), 4 through a wall."""
    n = x.shape[0]
    for j in range(n):
        if not (math.isfinite(x[j]) and math.isfinite(h[j]) and math.isfinite(u[j])):
            return 1
    for j in range(n):
        if h[j] < 0.0 or m[j] < 0.0:
            return 2
    for j in range(n - 1):
        if not x[j + 1] > x[j]:
            return 3
    if left_bc == REFLECTIVE and n > 0 and x[0] <= a:
        return 4
    if right_bc == REFLECTIVE and n > 0 and x[n - 1] >= b:
        return 4
    return 0


@njit(cache=True)
def cell_lengths(x, h, a, b):
    """Voronoi lengths clipped to [a, b]: interior edges at midpoints; the outer
    edge of an end particle at the domain end; a front node (h = 0) has no
    cell, its wet neighbour's cell reaching to it."""
    n = x.shape[0]
    edges = np.empty(n + 1)
    edges[0] = a
    edges[n] = b
    for j in range(n - 1):
        edges[j + 1] = 0.5 * (x[j] + x[j + 1])
    for j in range(n):
        if h[j] <= 0.0:
            if j > 0:
                edges[j] = x[j]
            if j + 1 < n:
                edges[j + 1] = x[j]
    out = np.empty(n)
    for j in range(n):
        out[j] = edges[j + 1] - edges[j] if h[j] > 0.0 else 0.0
    return out


@njit(cache=True)
def totals(x, h, u, m, a, b):
    """``(int h, int h u)`` over [a, b] of the linear interpolant of h and u
    (constant beyond the ends, zero beyond a front node: what the solver's
    reconstruction integrates to), and ``(sum m, sum m u)`` of the particles."""
    n = x.shape[0]
    mass = 0.0
    mom = 0.0
    for j in range(n - 1):
        d = x[j + 1] - x[j]
        h0, h1, u0, u1 = h[j], h[j + 1], u[j], u[j + 1]
        mass += 0.5 * d * (h0 + h1)
        mom += d * (2.0 * h0 * u0 + h0 * u1 + h1 * u0 + 2.0 * h1 * u1) / 6.0
    if n > 0:
        mass += h[0] * (x[0] - a) + h[n - 1] * (b - x[n - 1])
        mom += h[0] * u[0] * (x[0] - a) + h[n - 1] * u[n - 1] * (b - x[n - 1])
    pm = 0.0
    pmu = 0.0
    for j in range(n):
        pm += m[j]
        pmu += m[j] * u[j]
    return mass, mom, pm, pmu


@njit(cache=True)
def boundary_flux(x, h, u, left_bc, right_bc, g):
    """Fluxes into the domain ``(mass at a, mass at b, momentum at a, momentum
    at b)`` from the end particles' states (zero-gradient outflow; a wall passes
    only the pressure g h^2/2); a dry end (front node) passes nothing."""
    n = x.shape[0]
    if n == 0:
        return 0.0, 0.0, 0.0, 0.0
    h0, u0 = h[0], u[0]
    h1, u1 = h[n - 1], u[n - 1]
    if left_bc == REFLECTIVE:
        ml, pl = 0.0, 0.5 * g * h0 * h0
    else:
        ml, pl = h0 * u0, h0 * u0 * u0 + 0.5 * g * h0 * h0
    if right_bc == REFLECTIVE:
        mr, pr = 0.0, -0.5 * g * h1 * h1
    else:
        mr, pr = -h1 * u1, -(h1 * u1 * u1 + 0.5 * g * h1 * h1)
    return ml, mr, pl, pr
