"""What neighbouring particles exchange (numba): interface depths, pressure, viscous pressure, mass.

For the pair (j, j+1) with gap ``d = x_{j+1} - x_j``, the depth and velocity
are reconstructed at the interface from each side with the MLS slopes
(:mod:`.slopes`), limited (``limiter``: ``none``; ``minmod``, the default, with
``theta``; ``mc``, the monotonized central limiter)::

    h_L = h_j + sigma_j d/2,      h_R = h_{j+1} - sigma_{j+1} d/2     (likewise u),

``sigma_j = minmod(f_x, theta Dl, theta Dr)`` with the one-sided difference
quotients ``Dl, Dr`` and theta = 1.5 (default; 1 the classical minmod, 2 mc:
on the wet dam break at n = 800, graded R = 2 with RK3, theta = 1.5 gives 4%
less L1 than mc, 11% less averaged over n = 770..830, and theta = 1 40% more;
it also helps sw-two-shocks and sw-two-rarefactions, and costs the dry dam
break 3%). The limiter leaves the
MLS slope alone where the data are monotone and not too steep and sets it to
zero at extrema and at grid-scale jumps, so that a bore is seen as a jump
(without it, the MLS slopes follow the bore's few-particle profile, the
dissipation below sees a small residual and the bore overshoots). The
*residual jumps* ``du* = u_R - u_L``, ``dh* = h_R - h_L`` are O(d^3) where the
solution is smooth and not at an extremum, the full jump at a bore. With
``hbar`` and ``cbar = sqrt(g h)`` the means of the pair:

* pressure (``momentum = "pairwise"``): ``p* = g (h_L^2 + h_R^2) / 4``, the
  mean of the two reconstructed pressures ``g h^2/2``;
* viscous pressure (``viscosity`` nu, ``viscosity_quadratic`` beta):
  ``Pi = nu hbar (-cbar du* + beta du*^2 [du* < 0])``. For nu = 1/2 its linear
  part is the dissipation of the Rusanov (local Lax-Friedrichs) flux of the
  Lagrangian system ``tau_t - u_m = 0``, ``u_t + p_m = 0`` (tau = 1/h, m the
  mass coordinate, wave speed ``h c``): ``-(h c / 2) (u_R - u_L)``; beta adds
  the quadratic (Monaghan / von Neumann-Richtmyer) part for strong bores;
* mass (depth) flux (``depth_diffusion`` kappa): ``F = kappa cbar dh*``. For
  kappa = 1/2 it is the Rusanov dissipation of the same system's tau
  equation: there the interface moves with ``(u_L + u_R)/2 - (p_R - p_L)/(2 h c)``,
  and the last term, ``-c dh* / (2 h)`` to first order, changes the two
  particles' depths as the mass flux ``h c dh* / (2 h) = c dh* / 2`` would. It
  also removes the odd-even depth mode that centred fits cannot see.

Both dissipative terms vanish like d^3 in smooth monotone flow; no pair is
formed with a front node (``h = 0``), whose pressure is zero (free surface).

:func:`pair_force` is the one place where a pair's force and mass exchange are
computed from its interface states. Over a bottom b(x) the states it is
given are the free surface's: ``h_L = eta_j + sigma_j d/2 - b_f`` (likewise
``h_R``, never below 0; ``sigma`` the limited slope of eta, ``b_f`` the bottom
at the interface), so ``p*`` is the pressure of the reconstructed surface and
``dh* = h_R - h_L`` its residual jump; for a lake at rest both sides give
``eta0 - b_f``, no viscous pressure, no mass flux, and ``p* = g h_f^2/2`` is
balanced exactly by the bottom's force on the two cells
(:func:`.bottom.cell_source`; the discrete argument is in :mod:`.bottom`).
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def face_pressure(h_left, h_right, g):
    """``p* = g (h_L^2 + h_R^2) / 4`` of the reconstructed interface depths (negative ones cut to 0)."""
    hl = max(h_left, 0.0)
    hr = max(h_right, 0.0)
    return 0.25 * g * (hl * hl + hr * hr)


@njit(cache=True)
def pair_terms(du_res, hbar, cbar, dh_res, nu, beta, kappa):
    """``(Pi, F)``: the viscous pressure and the mass flux (towards the left
    particle) of one pair from its residual jumps, with ``hbar``, ``cbar`` the
    pair's mean depth and celerity (module docstring)."""
    pi = -nu * hbar * cbar * du_res
    if du_res < 0.0:
        pi += beta * nu * hbar * du_res * du_res
    return pi, kappa * cbar * dh_res


@njit(cache=True)
def pair_force(h_left, h_right, u_left, u_right, hbar, cbar, g, nu, beta, kappa, pairwise):
    """``(P, F)`` of one pair from its interface states: the pressure the pair
    exchanges, ``P = p* + Pi`` (``pairwise``; the lecture form's pressure force
    is ``-g h_x`` at the particles, so there ``P = Pi``), pushing the left
    particle to the left and the right one to the right, and the mass flux F
    towards the left particle. Over a bottom the depths are those of the free
    surface at the interface (module docstring): a level surface gives equal
    depths, ``Pi = F = 0`` and ``P = g h_f^2/2``, which the bottom's force on
    each of the two cells cancels (:mod:`.bottom`, steps 2-4)."""
    pi, flux = pair_terms(u_right - u_left, hbar, cbar, h_right - h_left, nu, beta, kappa)
    if pairwise:
        pi += face_pressure(h_left, h_right, g)
    return pi, flux
