"""Solver family 3: meshfree moving-least-squares particles for shallow water (``mls-shallow-water``).

Lagrangian particles for ``h_t + (h u)_x = 0``, ``u_t + u u_x + g h_x = 0``.
The lecture's form of the method is

    dx_j/dt = u_j,   dh_j/dt = -h_j u_x(x_j),   du_j/dt = -g h_x(x_j),

with ``u_x``, ``h_x`` from weighted quadratic least-squares fits over the
neighbours in the sorted order (:mod:`.mls`). It is reachable with
``depth = "lecture"``, ``momentum = "lecture"``; the default is its
conservative form (:mod:`.kernels`):

* ``depth = "mass"``: the particle masses are the state and the depth is
  ``h_j = m_j / V_j`` (V_j the particle's cell, :mod:`.massform`); the masses
  change only by exchanges between neighbours and the flux through open
  ends, so mass is conserved to round-off;
* ``momentum = "pairwise"``: ``du_j/dt = (P_{j-1/2} - P_{j+1/2}) / m_j`` with the
  interface pressure from the MLS-reconstructed depths on each side, so
  every force is a pair force and momentum is conserved too.

The MLS fits stay the heart of the method: they give the slopes of the
interface reconstruction. The conservative form has the lecture form's
accuracy on smooth flow (second order, 3x smaller error on the smooth hump
of the tests) and fixes what the lecture form cannot: with a
non-conservative depth or pressure force, a bore smeared over a few
particles does not satisfy the jump conditions, and its speed depends on the
dissipation (sw-two-shocks lost 0.27% of its mass, its bores lagged by 1% and
L1 stalled at 0.034 at n = 800; now first order).

Fits (:mod:`.slopes`). The default ``fit = "three-point"`` is the quadratic
least-squares fit over each particle and its two neighbours in the sorted
order, in closed form: the MLS fit of radius 1.6 holds just those three
points on smoothly graded particles, and a parabola through three points
needs no weights, search or solve (``fit = "radius"`` keeps the general fit).

Dissipation (:mod:`.pairs`). The lecture's equations alone have none: at a
bore the particles oscillate until two of them collide (the ``inviscid``
variant of ``dam-break-wet`` shows it). Each pair of neighbours exchanges a
viscous pressure ``Pi`` (``viscosity``) and a mass flux ``F``
(``depth_diffusion``) proportional to the residual jumps of its limited
interface reconstruction (generalized minmod, ``theta = 1.5``); the defaults
``1/2, 1/2`` are the Rusanov (local Lax-Friedrichs) dissipation of the
Lagrangian system, and the residual jumps vanish like dx^3 in smooth
monotone flow.

Start-up (:mod:`.initial`). A jump sampled on particles is the start of a
fan that is only a few particles wide for a while; the error made then is
carried to the end (on the wet dam break L1 does not change from t = 0.05
to t = 2). The particles are therefore graded towards the jumps of the
initial data (``grading = 2.5``: the spacing at the jump 1/2.5 of the far
one, growing at ``grading_rate = 0.0125`` per unit distance), n unchanged.

Bores (:mod:`.reconstruct`). A bore is captured in two to three gaps, as by
the finite-volume baseline; drawn linearly between the particles that
costs ``|[h]| x 1.5`` gaps of L1. The solver's field (``postprocess``, the
counterpart of conservative-particles' Remark 18) shows it as a jump placed
by mass conservation; the particles are not changed.

Cost (:mod:`.advance`, :func:`.kernels.time_step`). A step is one numba call
(step size, SSP-RK2: two right-hand sides, checks, management); the step is
``cfl s / w`` with the Galilean-invariant speed ``c + |du|`` of Lagrangian
particles and the larger of the two dissipation rates (cfl 0.8; SSP-RK2 is
stable to 1.0 with the Rusanov dissipation). What each change gives on
``dam-break-wet`` at n = 800 (L1(h); CPU time of the solve, medians of five
alternating runs on the 2-core development machine; fv-reference: 0.0039 in
289 steps, 10 ms):

==================================================  ======  =====  ======
form                                                L1(h)   steps  CPU ms
==================================================  ======  =====  ======
lecture (first default, cfl 0.4)                    0.0181  1601
conservative, uniform particles (cfl 0.4, MC)       0.0101  1066
conservative, graded R = 2 (second default)         0.0077  2041    740
+ step limit c + abs(du), larger rate; one call     0.0077  1537    414
+ three-point fits in closed form                   0.0077  1515    103
+ cfl 0.9                                           0.0077   639     46
+ bores shown as jumps placed by mass               0.0053   639     50
+ limiter minmod theta = 1.5 (was MC, theta = 2)    0.0050   640     51
+ grading R = 2.5, rate 0.0125 (was 2, 0.025)       0.0042   778     57
+ SSP-RK2, cfl 0.8 (default)                        0.0036   879     50
default, linear field (postprocess = false)         0.0069   879     50
default, uniform particles                          0.0066   538     34
==================================================  ======  =====  ======

The cost per particle-step went from 450 ns to about 70 ns (the old fits
were three quarters of it); the bore post-processing is most of the L1
gain, the limiter, the grading and RK2's damping of the overshoot behind
the bore the rest. Per unit of work (L1 x sqrt(steps) at equal n) R = 2 to 3
are within 10% of each other; R = 2.5, rate 0.0125 is the least sensitive to
where the particles sit at the bore at t_end (over n = 770..830 its L1
scaled to n = 800 stays within 1%, R = 2 at rate 0.025 within 10%). More
viscosity (nu = 0.75-1) lowers L1 by 5-10% but its step limit takes 1.5-2
times the steps; stronger grading (R = 3-4) is better per particle, not per
unit of work; cfl 1.0-1.2 runs as accurately but leaves no margin to the
linear bound. Before this, what had not helped: the radius, weights and
constants of the dissipation and the time step (within 2%), a
non-conservative pressure form ``-(p_x)/h``, the mass form with the lecture's
momentum (0.017-0.021: the bore speed then depends on the dissipation),
equal-mass particles (spacing ~ 1/h: 0.0114, a finer fan but a coarser
bore), and the literal mass form without an exchange term (0.24: with
three-point fits, depths from ``m_j / ((x_{j+1} - x_{j-1})/2)`` split the
particles into two decoupled sublattices, even and odd; the mass exchange
couples them).

Mass, reported two ways. ``history["mass"]`` is the integral of the
reconstruction ``int h dx`` (the harness's ``drift_mass`` is its drift, net
boundary inflow subtracted); the diagnostics add ``drift_mass_particles``
(``sum m_j``) and ``mass_inconsistency`` (``sum |h_j dx_j - m_j| / sum m_j``).
In the mass form both drifts are round-off (the cells tile the domain away
from dry fronts; the bore post-processing keeps the integral); in the lecture form the integral drifts by O(dx) and the
particle masses follow the inflow only up to whole particles.

Dry bed. Particles that are dry at t = 0 carry no mass and are dropped;
each wet/dry edge gets a massless front node with ``h = 0`` placed where the
celerity of the last wet particles extrapolates to zero (:mod:`.front`); the
fits see h = 0 there and its pressure is zero; particles stretched by the
fan are split (``split``) so the front keeps being resolved; the
reconstruction is dry beyond the node. A negative or non-finite depth ends
the run as ``failed`` with the time.

Bottom (:mod:`.bottom`). Over a bottom b(x) (the case's ``[parameters].bottom``)
the fits and interface reconstructions are those of the free surface
``eta = h + b``, the interface depths are the surface less the bottom there,
and each particle's water feels the bottom's force ``-g int h b' dx`` over its
cell for its own linear surface: for a lake at rest the pressures and these
forces cancel exactly, next to a shoreline too (the discrete argument is in
:mod:`.bottom`). The fronts are shorelines, where the line through the last
two surface values meets the bottom, blended into the flat bed's celerity
line for the tip of a dam-break fan (:mod:`.front`). The history's
``source_momentum`` is the force the scheme applied, ``mass`` is ``sum m``.
Measured (``pmbench.solve``, n = 100, 200, 400, 800; Thacker after one period,
shorelines against ``ThackerPlanar.shorelines`` relative to their 1 m travel):

=====================  ========================================  ====================================
case                   L1(h)                                     other
=====================  ========================================  ====================================
lake-at-rest-immersed  0 (all n)                                 |u| <= 2e-15, eta - eta0 = 0
lake-at-rest-emerged   <= 2e-16                                  |u| <= 4e-14, |eta - eta0| <= 2e-16
thacker-planar         3.0e-3, 1.4e-5, 3.5e-6, 8.8e-7            shorelines 9e-3, 5e-5, 1e-5, 3e-6
=====================  ========================================  ====================================

(n = 100 puts Thacker's shores on particles, so its last wet cells start a
whole gap from the shore; from n = 200 the order is 2.) Mass drifts by
round-off in all of them. A dam break onto a dry slope of 0.1 (up or down)
puts its tip within 3% (uphill) and 1.3% (downhill) of the exact
``x_f = 2 c0 t - g b' t^2/2`` at n = 1600, first order. A particle-step costs
1.5 to 2 times the flat bed's (one step 1.6x at n = 10^3-10^4; the solves
at n = 800: 100-130 ns against dam-break-wet's 67; the bottom at particles
and interfaces from the table, the sources, the shoreline roots). Thin
supercritical sheets over a bump with few particles, or steep run-up at
high n, can still end as a failed result (particles closing in).
"""

import pmbench

from .solver import MLSShallowWater


@pmbench.hookimpl
def pmbench_register_solvers(register):
    register(MLSShallowWater())
