"""Thacker's planar free surface oscillating in a parabolic bowl (1D, no friction).

Shallow water over a bottom ``b(x)``::

    h_t + (h u)_x = 0
    (h u)_t + (h u^2 + g h^2/2)_x = -g h b'(x),

with the parabolic bowl (vertex at ``x_c``, depth ``h0`` below the rim level
0, half-width ``a`` at that level)

    b(x) = h0 ((x - x_c)^2/a^2 - 1).

**Exact solution** (Thacker, J. Fluid Mech. 107 (1981) 499-508; the 1D case
of SWASHES, Delestre et al., Int. J. Numer. Meth. Fluids 72 (2013) 269-300,
§4.2.1 "Planar surface in a parabola without friction"). Seek a lens of water
of constant shape moving as a whole:

    h(x, t) = max(0, h0 (1 - (x - X(t))^2/a^2)),   u(x, t) = X'(t) where h > 0.

Mass: ``h_t + u h_x + h u_x = -X' h_x + X' h_x + 0 = 0``. Momentum (with mass,
``u_t + u u_x + g (h + b)_x = 0``): the free surface
``eta = h + b = (h0/a^2) ((x - x_c)^2 - (x - X)^2)`` is planar, with slope
``eta_x = 2 h0 (X - x_c)/a^2``, so ``X'' + (2 g h0/a^2)(X - x_c) = 0``:

    X(t) = x_c + xi cos(omega t),   u = -xi omega sin(omega t),
    omega = sqrt(2 g h0)/a,          period 2 pi/omega.

The shorelines are ``X(t) -/+ a``; they move with the water, ``dX/dt = u``,
and the dry bed around them (``h = 0``, ``u = 0`` returned there) stays dry.
The mass ``int h dx = (4/3) a h0`` is constant; the surface is the tilted line
``eta`` between the shorelines and the bottom outside.

**Shift convention.** ``xi`` is the displacement of the water lens from the
bottom's vertex at ``t = 0`` (when the water is at rest). SWASHES writes
``h = -h0 (((x - L/2)/a + B/(a omega) cos(omega t))^2 - 1)``, ``u = B sin(omega t)``
with ``L = 4``, ``a = 1``, ``h0 = 0.5``, ``g = 9.81``, ``B = omega/2``, i.e.
``x_c = L/2 = 2`` and ``xi = -B/omega = -1/2``: at ``t = 0`` the lens is
shifted half a bowl-radius to the left (shorelines 0.5 and 2.5), ``omega =
3.1321``, period ``2.00606`` and SWASHES' final time 5 periods = 10.0303.
(SWASHES' §4.2.3, "planar surface in a paraboloid", is the 2D analogue.)
"""

from __future__ import annotations

import math

import numpy as np

from .base import ExactNotAvailable, ExactSolution, Wave
from .similarity import check_time


class ThackerPlanar:
    """``ThackerPlanar(h0, a, g, x_c, xi)``: ``sample(x, t) -> {h, u}``,
    ``waves(t)`` the two shorelines (``"dry_front"``), ``bottom(x)``,
    ``bottom_slope(x)``, ``free_surface(x, t)``; attributes ``omega``,
    ``period``, ``mass``. :meth:`swashes` gives SWASHES' §4.2.1 parameters."""

    fields = ("h", "u")

    def __init__(self, h0: float = 0.5, a: float = 1.0, g: float = 9.81, x_c: float = 2.0, xi: float = -0.5):
        self.h0, self.a, self.g = float(h0), float(a), float(g)
        self.x_c, self.xi = float(x_c), float(xi)
        if not (self.h0 > 0.0 and self.a > 0.0 and self.g > 0.0):
            raise ValueError(f"need h0, a, g > 0 (got {h0}, {a}, {g})")
        self.omega = math.sqrt(2.0 * self.g * self.h0) / self.a
        self.period = 2.0 * math.pi / self.omega
        self.mass = 4.0 / 3.0 * self.a * self.h0

    @classmethod
    def swashes(cls, g: float = 9.81) -> "ThackerPlanar":
        """SWASHES §4.2.1: L = 4, a = 1, h0 = 0.5, B = omega/2, so x_c = 2, xi = -B/omega = -1/2."""
        return cls(h0=0.5, a=1.0, g=g, x_c=2.0, xi=-0.5)

    def centre(self, t: float) -> float:
        """``X(t) = x_c + xi cos(omega t)``, the middle of the water lens."""
        return self.x_c + self.xi * math.cos(self.omega * check_time(t))

    def velocity(self, t: float) -> float:
        """``u = X'(t) = -xi omega sin(omega t)`` (the same at every wet point)."""
        return -self.xi * self.omega * math.sin(self.omega * check_time(t))

    def shorelines(self, t: float) -> tuple[float, float]:
        X = self.centre(t)
        return X - self.a, X + self.a

    def bottom(self, x):
        x = np.asarray(x, dtype=float)
        return self.h0 * (((x - self.x_c) / self.a) ** 2 - 1.0)

    def bottom_slope(self, x):
        return 2.0 * self.h0 * (np.asarray(x, dtype=float) - self.x_c) / self.a**2

    def sample(self, x, t: float) -> dict[str, np.ndarray]:
        x = np.asarray(x, dtype=float)
        s = (x - self.centre(t)) / self.a
        h = np.maximum(0.0, self.h0 * (1.0 - s * s))
        u = np.where(h > 0.0, self.velocity(t), 0.0)
        return {"h": h, "u": u}

    def free_surface(self, x, t: float):
        """``eta = h + b``: the tilted plane between the shorelines, the bottom outside."""
        return self.sample(x, t)["h"] + self.bottom(x)

    def waves(self, t: float) -> list[Wave]:
        lo, hi = self.shorelines(t)
        u = self.velocity(t)
        return [Wave("dry_front", lo, u), Wave("dry_front", hi, u)]


class ThackerPlanarExact(ExactSolution):
    """:class:`ThackerPlanar` on a case's domain (``g`` from ``params``); exact
    while the wet lens, which sweeps ``[x_c - |xi| - a, x_c + |xi| + a]``,
    stays inside the domain (the ends stay dry, so their boundary condition
    does not matter)."""

    def __init__(self, system, params, domain, h0: float = 0.5, a: float = 1.0, x_c: float = 2.0, xi: float = -0.5):
        super().__init__(system, params, domain)
        self.inner = ThackerPlanar(h0, a, params["g"], x_c, xi)
        lo, hi = domain.x
        reach = abs(xi) + a
        if domain.periodic or x_c - reach < lo or x_c + reach > hi:
            raise ExactNotAvailable(f"the oscillating water [{x_c - reach:g}, {x_c + reach:g}] leaves the domain [{lo:g}, {hi:g}]")

    def sample(self, x, t):
        return self.inner.sample(x, t)

    def waves(self, t):
        return self.inner.waves(t)
