"""Exact planar Sedov-Taylor blast wave (point explosion in a cold gas).

Problem: an ideal gas (ratio of specific heats ``gamma``) at rest with density
``rho0`` and zero pressure; at ``t = 0`` an energy ``E0`` (per unit area) is
released on the plane ``x = x0``. The Euler equations (see :mod:`.euler`) have
no length or time scale but ``E0/rho0``, so the front is at

    r_s(t) = xi0 (E0 t^2 / rho0)^(1/3),     D = dr_s/dt = 2 r_s / (3 t),

and the flow behind it is self-similar in ``lambda = |x - x0| / r_s(t)``:

    rho = rho0 R(lambda),   u = sign(x - x0) D U(lambda),   p = rho0 D^2 P(lambda).

**Similarity equations.** Substituting into the Euler equations (mass,
momentum, entropy ``(d/dt + u d/dx)(p rho^-gamma) = 0``) with
``dlambda/dt = -lambda D/r_s``, ``dD/dt = -(j/2) D^2/r_s`` gives, with
``W = U - lambda`` and ``j = 1`` (planar; 2, 3 for cylinders and spheres,
used only to cross-check against published constants)::

    W R' + R (U' + (j-1) U/lambda) = 0
    W U' - (j/2) U + P'/R = 0
    W (P'/P - gamma R'/R) = j

solved for the derivatives:
``U' (W^2 R - gamma P) = j U W R/2 - P (j - gamma (j-1) U/lambda)``,
``R' = -R (U' + (j-1) U/lambda)/W``, ``P' = P (j - gamma (U' + (j-1) U/lambda))/W``.

**Front (Rankine-Hugoniot, strong shock into p = 0).** Just behind the front
``rho2 = rho0 (gamma+1)/(gamma-1)``, ``u2 = 2 D/(gamma+1)``,
``p2 = 2 rho0 D^2/(gamma+1)``, i.e. ``R(1) = (gamma+1)/(gamma-1)``,
``U(1) = P(1) = 2/(gamma+1)``. The equations are integrated from
``lambda = 1`` inwards in ``s = ln lambda`` (DOP853, rtol 1e-13) with
``ln R`` and ``V = U/lambda`` as unknowns, which stay O(1) at the centre.
The centre is a singular point: ``V -> 1/gamma``, ``R ~ lambda^(j/(gamma-1))``
(``R ~ lambda^2.5`` planar, gamma = 1.4), ``P -> P_c``, with relative
corrections O(lambda^(j/(gamma-1) + 2)); but the neighbouring solutions
``U = lambda/gamma + c`` (``u(0) != 0``) leave it like ``lambda^-j``, so
round-off would grow towards it. The integration therefore stops at
``lambda = 1e-4`` (where that growth is ~1e-10) and these limits are used
below. The density vanishes, the temperature is infinite and the pressure is
finite, ``p_c = rho0 D^2 P_c``; ``x = x0`` gives ``rho = 0``, ``u = 0``,
``p = p_c``.

**Energy and xi0.** The energy between the centre and the front is
``int_0^r_s (rho u^2/2 + p/(gamma-1)) dx = rho0 D^2 r_s J`` with
``J = int_0^1 (R U^2/2 + P/(gamma-1)) dlambda``; with ``D = 2 r_s/(3t)`` it is
``(4/9) J rho0 r_s^3/t^2``, constant in time as it must be. ENERGY CONVENTION
(``convention``):

* ``"half-space"`` (default): E0 is the energy in ``x > x0`` -- a wall at
  ``x0`` and the gas on one side (a 1D code with a reflective boundary at the
  blast), ``E0 = (4/9) J rho0 r_s^3/t^2``, ``xi0 = (9/(4 J))^(1/3)``;
* ``"full-line"``: E0 is the energy on the whole line (symmetric blast, half
  on each side), ``xi0 = (9/(8 J))^(1/3)``.

For gamma = 1.4: ``J = 1.2121713``, ``xi0 = 1.2289650`` (half-space) and
``0.9754302`` (full line); ``alpha = E0 t^2/(rho0 r_s^3) = 0.5387428`` in the
half-space convention. ExactPack's standard planar case (Kamm & Timmes,
LA-UR-07-2849; ExactPack ``solvers/sedov``: ``E0 = 0.0673185``, "shock at
r = 0.5 at t = 1", energy integrated over ``0 <= r <= r_shock`` with
``dV = dr``) is the half-space convention: it gives ``r_s(1) = 0.499940``
(the full-line convention would need twice that energy); the published
constant is 3.6e-4 low in E0 (1.2e-4 in ``r_s``), while the same equations
reproduce the published spherical constant 0.851072 to 2e-7.

Conventions: for ``x`` beyond the front the ambient state
``(rho0, 0, p_ambient)`` is returned; at a front exactly the state to the
right (as in :mod:`.euler`); ``x < x0`` is the mirror image (``u`` odd). At
``t = 0`` the ambient state is returned everywhere (the energy is a point
mass at ``x0``). ``p_ambient > 0`` is only added ahead of the front: the
self-similar solution is the limit ``p_ambient / p2 -> 0``.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.integrate import solve_ivp

from .base import ExactNotAvailable, ExactSolution, Wave
from .similarity import check_time

ODE_RTOL = 1e-13
ODE_ATOL = 1e-14
LAMBDA_MIN = 1e-4  # below it the centre power laws are used
CONVENTIONS = ("half-space", "full-line")


class SedovProfile:
    """The dimensionless similarity profile ``R, U, P`` of ``lambda`` in [0, 1]
    for ``gamma`` and geometry ``j`` (1 planar, 2 cylindrical, 3 spherical).

    Attributes: ``energy_integral`` ``J_j = int_0^1 (R U^2/2 + P/(gamma-1)) lambda^(j-1) dlambda``,
    ``mass_integral`` ``int_0^1 R lambda^(j-1) dlambda`` (= 1/j: the swept mass),
    ``centre_pressure`` ``P_c = P(0)``. Geometries 2 and 3 are here to check
    the equations against published constants: their integrals are as accurate
    as the planar ones, their values near the centre less so (round-off grows
    like ``lambda^-j`` towards it).
    """

    def __init__(self, gamma: float, j: int = 1):
        self.gamma, self.j = float(gamma), int(j)
        if not self.gamma > 1.0:
            raise ValueError(f"gamma must be > 1 (got {gamma})")
        if self.j not in (1, 2, 3):
            raise ValueError(f"geometry j must be 1, 2 or 3 (got {j})")
        g = self.gamma
        y0 = [math.log((g + 1.0) / (g - 1.0)), 2.0 / (g + 1.0), 2.0 / (g + 1.0), 0.0, 0.0]
        self.s_min = math.log(LAMBDA_MIN)
        sol = solve_ivp(self._rhs, (0.0, self.s_min), y0, method="DOP853", rtol=ODE_RTOL,
                        atol=ODE_ATOL, dense_output=True)
        if sol.status != 0:
            raise RuntimeError(f"Sedov similarity integration failed: {sol.message}")
        self._dense = sol.sol
        ln_r, v, p, mass, energy = sol.y[:, -1]
        # below LAMBDA_MIN: R ~ lambda^(j/(gamma-1)), V and P constant (module docstring)
        self.density_exponent = self.j / (g - 1.0)
        self._last = (ln_r, v, p)
        self.centre_pressure = p
        lam = LAMBDA_MIN
        self.mass_integral = mass + math.exp(ln_r) * lam**self.j / (self.j + self.density_exponent)
        self.energy_integral = energy + p / (g - 1.0) * lam**self.j / self.j

    def _rhs(self, s, y):
        """d/ds of (ln R, V = U/lambda, P, mass integral, energy integral), s = ln lambda.

        With ``U = lambda V`` and ``W = lambda (V - 1)`` every term stays O(1)
        at the centre: ``U'`` from the solved system, ``d ln R/ds = -(U' + (j-1) V)/(V - 1)``,
        ``dV/ds = U' - V``, and ``dP/ds = lambda^2 R (j V/2 - (V-1) U')`` (the
        momentum equation, free of the cancellation in the entropy form).
        """
        ln_r, v, p = y[0], y[1], y[2]
        g, j = self.gamma, self.j
        lam = math.exp(s)
        r = math.exp(ln_r)
        lam2r = lam * lam * r
        du = (0.5 * j * v * (v - 1.0) * lam2r - p * (j - g * (j - 1) * v)) / ((v - 1.0) ** 2 * lam2r - g * p)
        weight = lam**j  # lambda^(j-1) dlambda = lambda^j ds
        u = lam * v
        return [-(du + (j - 1) * v) / (v - 1.0), du - v, lam2r * (0.5 * j * v - (v - 1.0) * du),
                -weight * r, -weight * (0.5 * r * u * u + p / (g - 1.0))]

    def __call__(self, lam):
        """``(R, U, P)`` at ``lambda`` in [0, 1] (arrays of lam's shape)."""
        lam = np.asarray(lam, dtype=float)
        R, V, P = (np.empty(lam.shape) for _ in range(3))
        far = lam >= LAMBDA_MIN
        if np.any(far):
            ln_r, v, p = self._dense(np.log(lam[far]))[:3]
            R[far], V[far], P[far] = np.exp(ln_r), v, p
        near = ~far
        if np.any(near):
            ln_r, v, p = self._last
            R[near] = np.exp(ln_r) * (lam[near] / LAMBDA_MIN) ** self.density_exponent
            V[near], P[near] = v, p
        return R, lam * V, P


@lru_cache(maxsize=16)
def sedov_profile(gamma: float, j: int = 1) -> SedovProfile:
    """The (cached) similarity profile for ``gamma`` and geometry ``j``."""
    return SedovProfile(gamma, j)


def shock_constant(gamma: float, convention: str = "half-space") -> float:
    """``xi0`` in ``r_s = xi0 (E0 t^2/rho0)^(1/3)`` (planar) for the energy convention."""
    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be one of {CONVENTIONS} (got {convention!r})")
    sides = 1.0 if convention == "half-space" else 2.0
    return (9.0 / (4.0 * sides * sedov_profile(float(gamma), 1).energy_integral)) ** (1.0 / 3.0)


class SedovPlanar:
    """Planar Sedov blast: ``SedovPlanar(gamma, rho0, E0, convention, x0, p_ambient)``.

    ``sample(x, t)`` gives ``rho, u, p``; ``waves(t)`` the two fronts
    ``x0 -/+ r_s`` (kind ``"shock"``, speeds ``-/+ D``) and the centre ``x0``
    (``"kink"``: ``rho ~ |x - x0|^(1/(gamma-1))`` is not smooth there).
    Attributes: ``xi0``, ``profile`` (:class:`SedovProfile`).
    """

    fields = ("rho", "u", "p")

    def __init__(self, gamma: float = 1.4, rho0: float = 1.0, E0: float = 1.0,
                 convention: str = "half-space", x0: float = 0.0, p_ambient: float = 0.0):
        self.gamma, self.rho0, self.E0 = float(gamma), float(rho0), float(E0)
        self.x0, self.p_ambient = float(x0), float(p_ambient)
        if not (self.rho0 > 0.0 and self.E0 > 0.0 and self.p_ambient >= 0.0):
            raise ValueError(f"need rho0 > 0, E0 > 0, p_ambient >= 0 (got {rho0}, {E0}, {p_ambient})")
        self.convention = convention
        self.xi0 = shock_constant(self.gamma, convention)
        self.profile = sedov_profile(self.gamma, 1)

    def shock_radius(self, t: float) -> float:
        """``r_s(t) = xi0 (E0 t^2/rho0)^(1/3)``."""
        t = check_time(t)
        return self.xi0 * (self.E0 * t * t / self.rho0) ** (1.0 / 3.0)

    def shock_speed(self, t: float) -> float:
        """``D = dr_s/dt = 2 r_s/(3 t)`` (infinite at t = 0)."""
        t = check_time(t)
        return math.inf if t == 0.0 else 2.0 * self.shock_radius(t) / (3.0 * t)

    def time_of_radius(self, r: float) -> float:
        """The time at which the front is at distance ``r`` from x0."""
        return (float(r) / self.xi0) ** 1.5 * math.sqrt(self.rho0 / self.E0)

    def post_shock_state(self, t: float) -> dict[str, float]:
        """Rankine-Hugoniot state just behind the front (distance to x0 below r_s)."""
        g, D = self.gamma, self.shock_speed(t)
        return {"rho": self.rho0 * (g + 1.0) / (g - 1.0), "u": 2.0 * D / (g + 1.0), "p": 2.0 * self.rho0 * D * D / (g + 1.0)}

    def centre_pressure(self, t: float) -> float:
        """``p_c = rho0 D^2 P_c`` at ``x = x0``."""
        D = self.shock_speed(t)
        return self.rho0 * D * D * self.profile.centre_pressure

    def sample(self, x, t: float) -> dict[str, np.ndarray]:
        t = check_time(t)
        x = np.asarray(x, dtype=float)
        rho = np.full(x.shape, self.rho0)
        u = np.zeros(x.shape)
        p = np.full(x.shape, self.p_ambient)
        if t == 0.0:
            return {"rho": rho, "u": u, "p": p}
        rs, D = self.shock_radius(t), self.shock_speed(t)
        d = x - self.x0
        lam = np.abs(d) / rs
        inside = (lam < 1.0) | ((d < 0.0) & (lam == 1.0))  # the right state at a front
        if np.any(inside):
            R, U, P = self.profile(lam[inside])
            rho[inside] = self.rho0 * R
            u[inside] = np.sign(d[inside]) * D * U
            p[inside] = self.rho0 * D * D * P
        return {"rho": rho, "u": u, "p": p}

    def waves(self, t: float) -> list[Wave]:
        rs, D = self.shock_radius(t), self.shock_speed(t)
        return [Wave("shock", self.x0 - rs, -D), Wave("kink", self.x0, 0.0), Wave("shock", self.x0 + rs, D)]


def sedov_initial_energy_density(E0: float, width: float, convention: str = "half-space") -> float:
    """Energy per unit length to put in the deposit so that it holds E0 in the convention.

    A code approximates the point blast by a uniform internal energy density
    ``e`` in ``[x0, x0 + width]`` (half-space: next to a reflective wall at
    ``x0``; e.g. the first cell, ``width = dx``, or the first particles) or in
    ``[x0 - width, x0 + width]`` (full line). Returns ``e = E0/width``
    (half-space) or ``E0/(2 width)`` (full line). In the deposit the gas is at
    rest with ``rho = rho0``, pressure ``p = (gamma - 1) e`` and specific
    internal energy ``e/rho0`` (a particle of mass ``m`` carries ``m e/rho0``);
    elsewhere ``p = p_ambient`` (small, > 0 if the code needs it). The flow
    forgets the deposit once ``r_s >> width``: the front position is off by
    O(width), so a width of one cell costs first order, as a shock does anyway.
    """
    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be one of {CONVENTIONS} (got {convention!r})")
    if not (E0 > 0.0 and width > 0.0):
        raise ValueError(f"need E0 > 0 and width > 0 (got {E0}, {width})")
    return E0 / width if convention == "half-space" else E0 / (2.0 * width)


class SedovPlanarExact(ExactSolution):
    """:class:`SedovPlanar` on a case's domain. ``gamma`` from ``params``; the
    blast at ``x0`` (default: the left end). A blast at a reflective end is the
    half-space problem, one inside the domain the full line; the solution is
    exact while the fronts stay inside the domain (else :class:`ExactNotAvailable`)."""

    def __init__(self, system, params, domain, E0: float, rho0: float = 1.0, p_ambient: float = 0.0,
                 x0: float | None = None, convention: str | None = None):
        super().__init__(system, params, domain)
        a, b = domain.x
        x0 = a if x0 is None else float(x0)
        at_wall = (x0 == a and domain.left == "reflective") or (x0 == b and domain.right == "reflective")
        if domain.periodic or not (a <= x0 <= b) or (x0 in (a, b) and not at_wall):
            raise ExactNotAvailable(f"a Sedov blast at x = {x0:g} needs a reflective wall there or to lie inside the domain")
        if convention is None:
            convention = "half-space" if at_wall else "full-line"
        self.inner = SedovPlanar(params["gamma"], rho0, E0, convention, x0, p_ambient)

    def _check(self, t):
        rs = self.inner.shock_radius(t)
        a, b = self.domain.x
        x0 = self.inner.x0
        for end, dist in ((a, x0 - a), (b, b - x0)):
            if 0.0 < dist < rs:
                raise ExactNotAvailable(f"the Sedov front reaches the boundary x = {end:g} before t = {t:g}")

    def sample(self, x, t):
        self._check(t)
        return self.inner.sample(x, t)

    def waves(self, t):
        self._check(t)
        a, b = self.domain.x
        return [w for w in self.inner.waves(t) if a <= w.x <= b]
