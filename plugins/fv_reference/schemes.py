"""One scheme object per equation system: it owns the work arrays and the
system's physics (see :mod:`.stepper`), calls the step kernel once per time
step, and turns conserved averages into the primitive fields of a Result.

Every scheme has ``rows`` (the conserved totals, in row order),
``sources`` (the totals a source term changes, whose integrated source the
step reports after the totals; none but over a sloping bottom), ``max_speed(U)``, ``march(U, inflow, out, clock, rows, max_steps,
dt_collapse) -> status`` (many steps), ``step(U, Unew, dt, inflow, out) ->
status`` (one) and ``fields(U) -> {field: interior values}``.
"""

from __future__ import annotations

import numpy as np

from . import kernels_bathymetry, kernels_continuity, kernels_euler, kernels_scalar, kernels_shallow_water, stepper
from .bathymetry import build_bed
from .boundaries import BOUNDARIES
from .grid import GHOSTS, cell_edges, face_positions
from .limiters import LIMITERS
from .scalar_points import critical_points, speed_extremum_points


class _Scheme:
    def __init__(self, case, n, params, U):
        self.rows = tuple(case.system.conserved)
        self.sources = ()
        m, N = U.shape
        self.n = n
        self.dx = (case.domain.x[1] - case.domain.x[0]) / n
        self.left = BOUNDARIES[case.domain.left]
        self.right = BOUNDARIES[case.domain.right]
        self.limiter = LIMITERS[params["limiter"]]
        self.order = int(params["order"])
        self.W = np.zeros((m, N))
        self.WL = np.zeros((m, N))
        self.WR = np.zeros((m, N))
        self.F = np.zeros((m, N))
        self.low = np.zeros(N, dtype=np.int64)
        self.scratch = np.zeros((m, N))  # the new state of a step
        self.sign = np.ones(m)  # ghost mirror signs: the velocity rows flip at a wall
        self.physics = None

    def interior(self, U):
        return U[:, GHOSTS:GHOSTS + self.n]

    def max_speed(self, U):
        return stepper.speed(self.physics, U, self.left)

    def march(self, U, inflow, out, clock, rows, max_steps, dt_collapse):
        """Steps in one kernel call (see :func:`.stepper.run_steps`); U holds the state reached."""
        return stepper.march(self.physics, U, self.scratch, self.W, self.WL, self.WR, self.F, self.low, self.dx,
                             self.limiter, self.order, self.left, self.right, self.sign, inflow, out, clock, rows,
                             max_steps, dt_collapse)

    def step(self, U, Unew, dt, inflow, out):
        return stepper.step(self.physics, U, Unew, self.W, self.WL, self.WR, self.F, self.low, dt, self.dx,
                            self.limiter, self.order, self.left, self.right, self.sign, inflow, out)


class EulerScheme(_Scheme):
    """MUSCL-Hancock in (rho, u, p) with HLLC fluxes."""


    def __init__(self, case, n, params, U):
        super().__init__(case, n, params, U)
        self.gamma = float(case.parameters["gamma"])
        self.physics = kernels_euler.EulerPhysics(self.gamma)
        self.sign = np.array([1.0, -1.0, 1.0])

    def fields(self, U):
        r, q, e = (np.array(row) for row in self.interior(U))
        u = q / r
        return {"rho": r, "u": u, "p": (self.gamma - 1.0) * (e - 0.5 * q * u)}


class ShallowWaterScheme(_Scheme):
    """MUSCL-Hancock in (h, u) with the exact or HLL flux and dry-bed handling: a
    depth at or below ``dry_tol * max h0`` counts as dry (velocity 0 there).
    Over a flat bottom :mod:`.kernels_shallow_water`; over any other the
    well-balanced hydrostatic reconstruction of :mod:`.kernels_bathymetry` on
    the bed of :mod:`.bathymetry`, which reports the bottom force it applied."""


    def __init__(self, case, n, params, U):
        super().__init__(case, n, params, U)
        hmax = float(np.max(self.interior(U)[0]))
        self.dry = float(params["dry_tol"]) * (hmax if hmax > 0 else 1.0)
        g, flux = float(case.parameters["g"]), kernels_shallow_water.FLUXES[params["flux"]]
        if case.system.flat(case.parameters):
            self.physics = kernels_shallow_water.ShallowWaterPhysics(g, self.dry, flux)
        else:
            self.bed = build_bed(case, cell_edges(case.domain, n), self.left, self.right)
            self.physics = kernels_bathymetry.make_physics(g, self.dry, flux, self.bed)
            self.sources = ("momentum",)
        self.sign = np.array([1.0, -1.0])

    def fields(self, U):
        h, q = (np.array(row) for row in self.interior(U))
        wet = h > self.dry
        u = np.where(wet, q / np.where(wet, h, 1.0), 0.0)
        return {"h": h, "u": u}


class ScalarScheme(_Scheme):
    """MUSCL-Hancock in u with the exact Godunov flux of any flux in
    :mod:`pmbench.models.fluxes`; a reflective end is a wall (zero flux), its
    ghost the mirror image with u kept."""


    def __init__(self, case, n, params, U):
        super().__init__(case, n, params, U)
        flux = case.flux
        u = self.interior(U)[0]
        lo, hi = float(u.min()), float(u.max())
        critical = np.ascontiguousarray(critical_points(flux, lo, hi), dtype=float)
        shape = kernels_scalar.GENERAL
        if len(critical) == 1:
            shape = {"convex": kernels_scalar.CONVEX, "concave": kernels_scalar.CONCAVE}.get(flux.shape, shape)
        self.physics = kernels_scalar.ScalarPhysics(
            int(flux.kind), float(flux.a), shape, critical,
            np.ascontiguousarray(speed_extremum_points(flux, lo, hi), dtype=float))

    def fields(self, U):
        return {"u": np.array(self.interior(U)[0])}


class ContinuityScheme(_Scheme):
    """MUSCL-Hancock for ``rho_t + (v(x) rho)_x = 0`` with v at the cell faces
    (evaluated once) and the upwind flux ``v rho_upwind``."""


    def __init__(self, case, n, params, U):
        super().__init__(case, n, params, U)
        velocity = case.parameters["velocity"]
        vface = np.asarray(velocity(face_positions(case.domain, n)), dtype=float)
        self.physics = kernels_continuity.ContinuityPhysics(np.ascontiguousarray(vface))

    def fields(self, U):
        return {"rho": np.array(self.interior(U)[0])}


SCHEMES = {
    "euler": EulerScheme,
    "shallow_water": ShallowWaterScheme,
    "scalar": ScalarScheme,
    "continuity": ContinuityScheme,
}
