"""The numba kernels of one time step: ghosts, right-hand side, Runge-Kutta (step size and checks: :mod:`.balance`).

Particles sorted by x carry ``x_j``, ``u_j``, a depth ``h_j`` and a mass ``m_j``.
With ``u_x``, ``h_x`` from the moving-least-squares fits (:mod:`.slopes`) over the
particles and the ghosts beyond the ends, and the pair quantities of
:func:`.pairs.pair_force` (interface pressure ``p*``, viscous pressure ``Pi``,
mass flux ``F`` towards the left particle of each pair, all from limited
interface reconstructions):

    dx_j/dt = u_j,

depth (parameter ``depth``)

* ``"lecture"``: h is a field carried by the particle, the masses are fixed and
  only reported: ``dh_j/dt = -h_j u_x(x_j) + (F_{j+1/2} - F_{j-1/2}) / dx_j``
  (dx_j the Voronoi length). Not conservative: ``sum h dx`` drifts, bores
  run at slightly wrong speeds;
* ``"mass"`` (default): the mass is the state, ``dm_j/dt = F_{j+1/2} - F_{j-1/2}``
  (plus, for the end particle at an open end, the boundary mass flux
  ``h u`` through that end), and the depth is ``h_j = m_j / V_j``
  (:mod:`.massform`). ``sum m_j`` changes exactly by the boundary inflow; the
  exchanged mass carries the mean velocity of its pair
  (``du_j += F (u_{j+1} - u_j) / (2 m_j)`` for each pair), so the exchange
  conserves momentum too;

velocity (parameter ``momentum``)

* ``"lecture"``: ``du_j/dt = -g h_x(x_j) + (Pi_{j-1/2} - Pi_{j+1/2}) / m_j``: the
  pressure force is not conservative, and the bore speed depends on the
  dissipation (a bore smeared over few particles does not satisfy the jump
  condition of momentum);
* ``"pairwise"`` (default): ``du_j/dt = (P_{j-1/2} - P_{j+1/2}) / m_j`` with
  ``P = p* + Pi`` at each interface: every pair force is antisymmetric, so
  ``sum m u`` changes only through the ends, and the bores satisfy both jump
  conditions whatever the dissipation. At a front node ``P = 0`` (free
  surface). On uniform particles with three-point fits the interface
  pressures difference to a fourth-order-consistent ``p_x`` (linearised symbol
  ``i (3/2 sin theta - 1/4 sin 2 theta) / dx``, at most 1.58/dx), second order
  where the limiter is inactive.

With ``depth = "mass"`` and ``momentum = "pairwise"`` the scheme is exactly
conservative in mass and momentum (a Lagrangian finite-volume-like scheme
whose reconstruction is the MLS fit). On the wet dam break at n = 800 on
uniform particles it had L1(h) = 0.0101 (MC limiter, linear field), against
0.0181 for the lecture form with its best dissipation (nu = 2, kappa = 0.1,
unlimited; with the Rusanov values 1/2, 1/2 of the default it gives 0.035,
its bore lagging), and it makes ``sw-two-shocks`` converge (0.0083 at
n = 800, order 1.1, against 0.034 and order ~0.5). Conserving only the mass is not enough: the mass form
with the lecture momentum gives 0.017-0.021, and a mass exchange that does not
carry its momentum 0.012 at best.

Ghosts (``ng`` at each end, rebuilt at every stage: 2 for the three-point fits):

* outflow: at ``x_end -+ k gap_end`` (the end gap), carrying the end
  particle's state (zero gradient: the far-field state while no wave has
  reached the boundary);
* reflective: the mirror images ``2 a - x_k``, ``h_k``, ``-u_k`` of the first
  particles (likewise at b);
* none beyond a wet/dry front node (``h = 0`` at the end): the fits there are
  one-sided, and the node's velocity is not used in the fits of u.

The pairs (ghost, end particle) carry the boundary pressure and dissipation;
in the mass form they exchange no mass (the boundary flux does that). The
pair loop (:func:`_pair_rates`) accumulates ``m du/dt`` and divides once per
particle at the end of :func:`rhs`.

Over a bottom b(x) (a non-empty ``bottom`` table, :mod:`.bottom`) the fits and
the interface reconstructions are those of the free surface ``eta = h + b``
(the ghosts carry the surface of the particles they copy), the interface
depths are the surface less the bottom there, never below 0, and each
particle's water feels the bottom's force ``S_j`` (:func:`_bottom_forces`,
:func:`.bottom.cell_source`): the pressures and the sources cancel exactly
for a lake at rest (the argument is in :mod:`.bottom`). The lecture momentum
form's ``-g h_x`` becomes ``-g eta_x``. The fronts are shorelines
(:func:`place_all_fronts`), and each pair's mass flux is capped so that no
mass goes negative (:func:`_pair_rates`). ``sum m u`` then changes by the ends
and by ``sum_j S_j``, which :func:`rk_step` integrates with the Runge-Kutta
weights for the history's ``source_momentum``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .balance import OUTFLOW, REFLECTIVE, boundary_flux, cell_lengths, check_state, time_step, totals  # noqa: F401
from .bottom import bottom_at, bottom_points, cell_source, extend_values
from .front import place_fronts, place_fronts_mass, place_fronts_on_bottom
from .massform import depth_from_mass
from .pairs import pair_force
from .slopes import slopes, slopes_of

SSP_RK2, SSP_RK3 = 2, 3


@njit(cache=True)
def extend(x, h, u, a, b, left_bc, right_bc, ng):
    """Arrays with ``ng`` ghosts before and after the particles (fewer where the
    particles are too few to mirror, none beyond a front node); returns
    ``(xe, he, ue, first)`` with the particles at ``first .. first + n - 1``."""
    n = x.shape[0]
    nl = ng
    nr = ng
    if h[0] <= 0.0:
        nl = 0
    elif left_bc == REFLECTIVE and nl > n:
        nl = n
    if h[n - 1] <= 0.0:
        nr = 0
    elif right_bc == REFLECTIVE and nr > n:
        nr = n
    if n < 2:
        nl = 0
        nr = 0
    xe = np.empty(n + nl + nr)
    he = np.empty(n + nl + nr)
    ue = np.empty(n + nl + nr)
    for j in range(n):
        xe[nl + j] = x[j]
        he[nl + j] = h[j]
        ue[nl + j] = u[j]
    if nl > 0:
        gap = x[1] - x[0]
        for k in range(1, nl + 1):  # ghost k at index nl - k
            if left_bc == REFLECTIVE:
                xe[nl - k] = 2.0 * a - x[k - 1]
                he[nl - k] = h[k - 1]
                ue[nl - k] = -u[k - 1]
            else:
                xe[nl - k] = x[0] - k * gap
                he[nl - k] = h[0]
                ue[nl - k] = u[0]
    if nr > 0:
        gap = x[n - 1] - x[n - 2]
        for k in range(1, nr + 1):
            if right_bc == REFLECTIVE:
                xe[nl + n - 1 + k] = 2.0 * b - x[n - k]
                he[nl + n - 1 + k] = h[n - k]
                ue[nl + n - 1 + k] = -u[n - k]
            else:
                xe[nl + n - 1 + k] = x[n - 1] + k * gap
                he[nl + n - 1 + k] = h[n - 1]
                ue[nl + n - 1 + k] = u[n - 1]
    return xe, he, ue, nl


@njit(cache=True)
def rhs(x, h, u, m, a, b, left_bc, right_bc, g, nu, beta, kappa, fit, radius, kind, alpha, ng, limit, theta, pairwise,
        mass_form, bottom, flux_cap, dx, dq, du):
    """Fill ``dx, dq, du`` with the time derivatives (``dq = dh/dt``, or ``dm/dt``
    with ``mass_form``; module docstring); returns the number of linear MLS
    fallbacks, in the mass form the mass flux into the domain, and the bottom's
    total force ``sum_j S_j`` (0 on a flat bottom, an empty ``bottom`` table).
    ``flux_cap`` > 0 caps each pair's mass flux at ``flux_cap`` times the
    donor's mass (:func:`_pair_rates`; 0: no cap)."""
    n = x.shape[0]
    xe, he, ue, first = extend(x, h, u, a, b, left_bc, right_bc, ng)
    ne = xe.shape[0]
    hx = np.empty(ne)
    ux = np.empty(ne)
    sh = np.empty(ne)
    su = np.empty(ne)
    sloped = bottom.shape[1] > 0
    bp = np.empty(n if sloped else 0)
    bm = np.empty(max(n - 1, 0) if sloped else 0)
    b_a = b_b = 0.0
    if sloped:  # fits and interfaces of the free surface eta = h + b (bottom.py)
        bottom_points(bottom, x, bp, bm)
        b_a = bottom_at(bottom, a)
        b_b = bottom_at(bottom, b)
        ee = extend_values(h + bp, first, ne, left_bc, right_bc, REFLECTIVE)
        fallbacks = slopes_of(xe, ee, he, ue, fit, radius, kind, alpha, limit, theta, hx, ux, sh, su)
    else:
        ee = he
        fallbacks = slopes(xe, he, ue, fit, radius, kind, alpha, limit, theta, hx, ux, sh, su)
    for j in range(n):
        if h[j] > 0.0:
            dx[j] = u[j]
            dq[j] = 0.0 if mass_form else -h[j] * ux[first + j]
            du[j] = 0.0 if pairwise else -g * hx[first + j] * m[j]  # m du/dt until the end (hx: of eta)
        else:  # a front node is placed, not integrated (front.py)
            dx[j] = 0.0
            dq[j] = 0.0
            du[j] = 0.0
    inflow = 0.0
    if mass_form and n > 0:  # the mass through an open end enters / leaves the end particle
        if left_bc == OUTFLOW and m[0] > 0.0:
            dq[0] += h[0] * u[0]
            inflow += h[0] * u[0]
        if right_bc == OUTFLOW and m[n - 1] > 0.0:
            dq[n - 1] -= h[n - 1] * u[n - 1]
            inflow -= h[n - 1] * u[n - 1]
    if nu > 0.0 or kappa > 0.0 or pairwise:
        _pair_rates(xe, ee, he, ue, sh, su, first, n, m, g, nu, beta, kappa, pairwise, mass_form, sloped, bm, b_a,
                    b_b, flux_cap, dq, du)
    source = _bottom_forces(x, h, m, sh, first, a, b, b_a, b_b, bp, bm, g, pairwise, du) if sloped else 0.0
    for j in range(n):  # du held m du/dt
        if h[j] > 0.0:
            du[j] /= m[j]
    return fallbacks, inflow, source


@njit(cache=True)
def _bottom_forces(x, h, m, sh, first, a, b, b_a, b_b, bp, bm, g, pairwise, du):
    """Add the bottom's force ``S_j`` (:func:`.bottom.cell_source`, with the limited
    surface slope) to ``du`` (``m du/dt`` here) in the pairwise form and return
    ``sum_j S_j``; in the lecture form ``-g eta_x`` already holds it, and what is
    returned is its bottom part ``sum_j -g m_j [b]_cell / V_j``. The cell edges:
    towards a wet neighbour the midpoint, towards a front node the node, at an
    array end the domain end (bottoms ``bm``, ``bp``, ``b_a``, ``b_b``)."""
    n = x.shape[0]
    total = 0.0
    for j in range(n):
        if not h[j] > 0.0:
            continue
        el = a
        bl = b_a
        if j > 0:
            wet = h[j - 1] > 0.0
            el = 0.5 * (x[j - 1] + x[j]) if wet else x[j - 1]
            bl = bm[j - 1] if wet else bp[j - 1]
        er = b
        br = b_b
        if j < n - 1:
            wet = h[j + 1] > 0.0
            er = 0.5 * (x[j] + x[j + 1]) if wet else x[j + 1]
            br = bm[j] if wet else bp[j + 1]
        if pairwise:
            force = cell_source(h[j], x[j], bp[j], sh[first + j], el, bl, er, br, m[j], g)
            du[j] += force
        else:
            force = -g * m[j] * (br - bl) / (er - el)
        total += force
    return total


@njit(cache=True)
def _pair_rates(xe, ee, he, ue, sh, su, first, n, m, g, nu, beta, kappa, pairwise, mass_form, sloped, bm, b_a, b_b,
                flux_cap, dq, du):
    """Add every pair's force (to ``du``, which holds ``m du/dt`` here) and mass
    exchange (to ``dq``) for the pairs with at least one particle (module
    docstring). The interface depths are the reconstructed surface ``ee`` (h on
    a flat bottom) less the bottom at the interface: ``bm`` between particles,
    ``b_a``, ``b_b`` for a ghost pair (the cell edge at the domain end). With
    ``flux_cap = 1/(2 dt)`` a pair's mass flux is at most ``flux_cap`` times its
    donor's mass: a particle gives at most half its mass through each of its
    two sides in a forward-Euler stage of length dt, so no mass goes negative
    (each SSP stage is such a step)."""
    ne = xe.shape[0]
    lo = max(first - 1, 0)
    hi = min(first + n, ne - 1)  # pairs (k, k+1), k = lo .. hi - 1, one of them a particle
    c_next = math.sqrt(g * max(he[lo], 0.0))
    for k in range(lo, hi):
        c_k = c_next
        c_next = math.sqrt(g * max(he[k + 1], 0.0))
        if he[k] <= 0.0 or he[k + 1] <= 0.0:
            continue  # nothing across a front node (its pressure is zero)
        half = 0.5 * (xe[k + 1] - xe[k])
        h_left = he[k] + half * sh[k]
        h_right = he[k + 1] - half * sh[k + 1]
        if sloped:  # the surface less the bottom, never below it (hydrostatic reconstruction)
            bf = b_a if k < first else (b_b if k + 1 >= first + n else bm[k - first])
            h_left = max(ee[k] + half * sh[k] - bf, 0.0)
            h_right = max(ee[k + 1] - half * sh[k + 1] - bf, 0.0)
        force, flux = pair_force(h_left, h_right,
                                 ue[k] + half * su[k], ue[k + 1] - half * su[k + 1],
                                 0.5 * (he[k] + he[k + 1]), 0.5 * (c_k + c_next), g, nu, beta, kappa, pairwise)
        left = k - first  # the pair's particles (a ghost or an array end has none)
        right = left + 1
        has_left = left >= 0 and k > 0
        has_right = right < n and k + 1 < ne - 1
        if mass_form and left >= 0 and right < n:  # particle-particle pairs exchange mass
            if flux_cap > 0.0:
                most = flux_cap * (m[right] if flux > 0.0 else m[left])
                flux = min(max(flux, -most), most)
            carried = 0.5 * flux * (ue[k + 1] - ue[k])  # the mass moves at the pair's mean u
            if has_left:
                dq[left] += flux
                du[left] += carried - force
            if has_right:
                dq[right] -= flux
                du[right] += carried + force
            continue
        if has_left:
            du[left] -= force
            if not mass_form:
                dq[left] += flux / (0.5 * (xe[k + 1] - xe[k - 1]))
        if has_right:
            du[right] += force
            if not mass_form:
                dq[right] -= flux / (0.5 * (xe[k + 2] - xe[k]))


@njit(cache=True)
def place_all_fronts(x, h, u, m, mass_form, bottom, g):
    """The front nodes' rule: over a bottom the shoreline (:func:`.front.place_fronts_on_bottom`),
    on a flat bed the celerity line (mass form or not)."""
    if bottom.shape[1] > 0:
        place_fronts_on_bottom(x, h, u, m, bottom, mass_form, g)
    elif mass_form:
        place_fronts_mass(x, h, u, m)
    else:
        place_fronts(x, h, u, m)


@njit(cache=True)
def _stage_done(x1, q1, u1, h, m, a, b, mass_form, bottom, g):
    """``(h1, m1)`` after a stage from the integrated q1 (h, or m with
    ``mass_form``: the depth then from the masses), front nodes placed."""
    if mass_form:
        h1 = np.empty_like(q1)
        depth_from_mass(x1, q1, h1, a, b)
        place_all_fronts(x1, h1, u1, q1, True, bottom, g)
        return h1, q1
    place_all_fronts(x1, q1, u1, m, False, bottom, g)
    return q1, m


@njit(cache=True)
def rk_step(x, h, u, m, dt, a, b, left_bc, right_bc, g, nu, beta, kappa, fit, radius, kind, alpha, ng, limit,
            theta, pairwise, mass_form, scheme, bottom):
    """One SSP Runge-Kutta step, 2 or 3 stages, written with increments
    (``y1 = y + dt k1``; RK2: ``y' = y + dt (k1 + k2)/2``; RK3: ``y2 = y + dt (k1 + k2)/4``,
    ``y' = y + dt (k1 + k2 + 4 k3)/6``: the Shu-Osher convex combinations
    rearranged, so that a state whose rates vanish is kept to the last bit).
    Returns the new ``(x, h, u, m)``, the number of linear fallbacks over the
    stages, the mass that came in through the open ends in the mass form
    (integrated with the same weights, so ``sum m`` changes by exactly it) and
    likewise the momentum the bottom's force gave (``sum_j S_j``, 0 on a flat bed).
    The integrated depth variable q is h, or with ``mass_form`` the mass m."""
    n = x.shape[0]
    kx1 = np.empty(n)
    kq1 = np.empty(n)
    ku1 = np.empty(n)
    kx2 = np.empty(n)
    kq2 = np.empty(n)
    ku2 = np.empty(n)
    q = m if mass_form else h
    cap = 0.5 / dt if bottom.shape[1] > 0 and dt > 0.0 else 0.0  # positive masses over a bottom (_pair_rates)
    fb, f1, s1 = rhs(x, h, u, m, a, b, left_bc, right_bc, g, nu, beta, kappa, fit, radius, kind, alpha, ng, limit,
                     theta, pairwise, mass_form, bottom, cap, kx1, kq1, ku1)
    x1 = x + dt * kx1
    q1 = q + dt * kq1
    u1 = u + dt * ku1
    h1, m1 = _stage_done(x1, q1, u1, h, m, a, b, mass_form, bottom, g)
    fb2, f2, s2 = rhs(x1, h1, u1, m1, a, b, left_bc, right_bc, g, nu, beta, kappa, fit, radius, kind, alpha, ng,
                      limit, theta, pairwise, mass_form, bottom, cap, kx2, kq2, ku2)
    fb += fb2
    w = 0.5 if scheme == SSP_RK2 else 0.25
    x1 = np.empty(n)
    q1 = np.empty(n)
    u1 = np.empty(n)
    for j in range(n):  # k1 + k2, kept in the k1 arrays
        kx1[j] += kx2[j]
        kq1[j] += kq2[j]
        ku1[j] += ku2[j]
        x1[j] = x[j] + w * dt * kx1[j]
        q1[j] = q[j] + w * dt * kq1[j]
        u1[j] = u[j] + w * dt * ku1[j]
    h1, m1 = _stage_done(x1, q1, u1, h, m, a, b, mass_form, bottom, g)
    if scheme == SSP_RK2:
        return x1, h1, u1, m1, fb, 0.5 * dt * (f1 + f2), 0.5 * dt * (s1 + s2)
    fb3, f3, s3 = rhs(x1, h1, u1, m1, a, b, left_bc, right_bc, g, nu, beta, kappa, fit, radius, kind, alpha, ng,
                      limit, theta, pairwise, mass_form, bottom, cap, kx2, kq2, ku2)
    fb += fb3
    x1 = np.empty(n)
    q1 = np.empty(n)
    u1 = np.empty(n)
    for j in range(n):
        x1[j] = x[j] + dt * (kx1[j] + 4.0 * kx2[j]) / 6.0
        q1[j] = q[j] + dt * (kq1[j] + 4.0 * kq2[j]) / 6.0
        u1[j] = u[j] + dt * (ku1[j] + 4.0 * ku2[j]) / 6.0
    h1, m1 = _stage_done(x1, q1, u1, h, m, a, b, mass_form, bottom, g)
    return x1, h1, u1, m1, fb, dt * (f1 + f2 + 4.0 * f3) / 6.0, dt * (s1 + s2 + 4.0 * s3) / 6.0
