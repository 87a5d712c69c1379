"""One whole time step in one numba call: step size, Runge-Kutta step, checks, management.

The time loop (:mod:`.solver`) calls :func:`advance` once per step; the
kernels it chains are those of :mod:`.kernels` (step size, SSP Runge-Kutta
step, admissibility check, boundary fluxes) and :mod:`.management` (open
ends, splits), in the order

1. ``dt = time_step(...)``, cut to reach ``t_end`` exactly; a ``dt`` not above
   ``dt_floor`` is a collapse;
2. the Runge-Kutta step and :func:`.kernels.check_state`;
3. the open ends: mass form, merge particles that left and split the grown
   end cells (the end particles' masses took exactly the step's boundary
   inflow); lecture form, drop particles that left and insert inflow
   particles carrying the mass that came in (trapezoidal in time);
4. splits of stretched particles, then the depths from the masses (mass form)
   and the front nodes (shorelines over a bottom).

Over a bottom (a non-empty table ``bottom``, :mod:`.bottom`) the step also
returns the momentum the bottom's force gave (``sum_j S_j`` with the
Runge-Kutta weights), and the front nodes, placed with their wet neighbours,
do not limit the step.

On a failure the state before the step is returned with the failure code
(``FAILED_*``, or a :func:`.kernels.check_state` code). One call instead of
ten keeps the per-step overhead of the Python loop (argument unboxing, ~1 us
per numba call) small against the step itself (~70 ns per particle).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import kernels as K
from .management import drop_outside, insert_inflow, merge_outside, split_inflow, split_long_on
from .massform import depth_from_mass

FAILED_COLLAPSE = 5
FAILED_FEW_WET = 6


@njit(cache=True)
def _wet_count(m):
    count = 0
    for j in range(m.shape[0]):
        if m[j] > 0.0:
            count += 1
    return count


@njit(cache=True)
def advance(x, h, u, m, t, t_end, dt_floor, pending, cfl, max_length, a, b, left_bc, right_bc, g, nu, beta,
            kappa, fit, radius, kind, alpha, ng, limit, theta, pairwise, mass_form, scheme, bottom):
    """One step from time t (module docstring). ``pending`` (2 floats, updated in
    place) is the lecture form's inflow mass not yet given to an inserted
    particle at a and b; ``bottom`` the bottom's table (:mod:`.bottom`; empty on a
    flat bed). Returns ``(x, h, u, m, dt, code, inflow_mass, inflow_momentum,
    source_momentum, counts)``: the new state, the step, 0 or a failure code, the
    step's net boundary inflow of mass and momentum, the momentum the bottom's
    force gave, and ``counts`` = (linear fits, dropped or merged, inserted, split)."""
    counts = np.zeros(4, dtype=np.int64)
    dt, _ = K.time_step(x, h, u, g, cfl, nu, beta, kappa, bottom.shape[1] > 0)
    if not dt > dt_floor:
        return x, h, u, m, dt, FAILED_COLLAPSE, 0.0, 0.0, 0.0, counts
    if t + dt >= t_end * (1.0 - 1e-14):
        dt = t_end - t
    flux0 = K.boundary_flux(x, h, u, left_bc, right_bc, g)
    xn, hn, un, mn, fallbacks, step_inflow, source = K.rk_step(x, h, u, m, dt, a, b, left_bc, right_bc, g, nu, beta,
                                                               kappa, fit, radius, kind, alpha, ng, limit, theta,
                                                               pairwise, mass_form, scheme, bottom)
    code = K.check_state(xn, hn, un, mn, a, b, left_bc, right_bc)
    if code:
        return x, h, u, m, dt, code, 0.0, 0.0, 0.0, counts
    counts[0] = fallbacks
    flux1 = K.boundary_flux(xn, hn, un, left_bc, right_bc, g)
    inflow_p = 0.5 * dt * (flux0[2] + flux1[2] + flux0[3] + flux1[3])
    if mass_form:
        xn, hn, un, mn, k, removed = merge_outside(xn, hn, un, mn, a, b, left_bc, right_bc)
        inflow_m = step_inflow - removed
        counts[1] = k
        xn, hn, un, mn, k = split_inflow(xn, hn, un, mn, a, b, left_bc, right_bc)
        counts[2] = k
    else:
        in_left = 0.5 * dt * (flux0[0] + flux1[0])
        in_right = 0.5 * dt * (flux0[1] + flux1[1])
        inflow_m = in_left + in_right
        xn, hn, un, mn, k = drop_outside(xn, hn, un, mn, a, b, left_bc, right_bc)
        counts[1] = k
        xn, hn, un, mn, k, pending[0], pending[1] = insert_inflow(xn, hn, un, mn, a, b, left_bc, right_bc,
                                                                pending[0] + in_left, pending[1] + in_right)
        counts[2] = k
    xn, hn, un, mn, k = split_long_on(xn, hn, un, mn, a, b, left_bc, right_bc, max_length, radius, kind, alpha, ng,
                                      mass_form, bottom)
    counts[3] = k
    if mass_form:  # merges, insertions and splits change the cells
        depth_from_mass(xn, mn, hn, a, b)
        K.place_all_fronts(xn, hn, un, mn, True, bottom, g)
    elif k:
        K.place_all_fronts(xn, hn, un, mn, False, bottom, g)
    if _wet_count(mn) < 3:
        return xn, hn, un, mn, dt, FAILED_FEW_WET, inflow_m, inflow_p, source, counts
    return xn, hn, un, mn, dt, 0, inflow_m, inflow_p, source, counts
