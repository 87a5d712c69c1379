"""Exact Riemann solver for the 1D Euler equations of an ideal gas.

Equations::

    rho_t + (rho u)_x = 0
    (rho u)_t + (rho u^2 + p)_x = 0
    E_t + (u (E + p))_x = 0,        E = p/(gamma - 1) + rho u^2 / 2,

with sound speed ``c = sqrt(gamma p / rho)``. The initial data are a left state
for ``x < x0`` and a right state for ``x >= x0``. The solution is self-similar
in ``xi = (x - x0)/t`` and follows Toro, *Riemann Solvers and Numerical Methods
for Fluid Dynamics*, ch. 4:

* the star pressure ``p*`` is the root of
  ``f(p) = f_L(p) + f_R(p) + (u_R - u_L)`` with the pressure functions

  - shock (``p > p_K``): ``f_K = (p - p_K) sqrt(A_K/(p + B_K))``,
    ``A_K = 2/((gamma+1) rho_K)``, ``B_K = (gamma-1)/(gamma+1) p_K``;
  - rarefaction (``p <= p_K``):
    ``f_K = 2 c_K/(gamma-1) ((p/p_K)^((gamma-1)/(2 gamma)) - 1)``;

  found by a safeguarded Newton iteration (two-rarefaction initial guess,
  bisection whenever a step leaves the bracket, relative change <= 1e-14);
* ``u* = (u_L + u_R)/2 + (f_R(p*) - f_L(p*))/2``; the star densities from the
  shock adiabat or the isentrope;
* vacuum: if ``u_R - u_L >= 2 (c_L + c_R)/(gamma-1)`` (pressure positivity
  condition violated) two rarefactions separate from a vacuum between the
  fronts ``u_L + 2 c_L/(gamma-1)`` and ``u_R - 2 c_R/(gamma-1)``; an initial
  vacuum on one side (``rho = 0`` there) gives a single rarefaction whose tail
  is the vacuum front.

Conventions:

* at the exact position of a discontinuity (shock, contact, vacuum front) and
  at ``t == 0`` at ``x == x0`` the state to the **right** is returned;
* in a vacuum ``rho = 0``, ``p = 0`` and ``u = 0`` are returned (the velocity
  of a vacuum is undefined; zero keeps the momentum and energy densities
  zero), also exactly at a vacuum front. A side given with ``rho == 0`` is a
  vacuum whatever its ``u`` and ``p``; at ``t == 0`` it is sampled as the
  vacuum above;
* a wave of zero strength (``p* == p_K``) is reported as a rarefaction of zero
  width (so a uniform state still lists its head/tail/contact waves);
* cold gas (``p = 0``, ``rho > 0``) is allowed: it has c = 0 and is crossed by
  shocks only (e.g. the Noh problem).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .similarity import SelfSimilarSolution, safeguarded_newton


@dataclass(frozen=True)
class GasState:
    """A constant state of the gas: density, velocity, pressure, sound speed."""

    rho: float
    u: float
    p: float
    c: float

    @property
    def is_vacuum(self) -> bool:
        return self.rho == 0.0


VACUUM = GasState(0.0, 0.0, 0.0, 0.0)


def _gas_state(data: dict, gamma: float, side: str) -> GasState:
    """Validated :class:`GasState` from a dict with keys ``rho``, ``u``, ``p``."""
    try:
        rho, u, p = (float(data[k]) for k in ("rho", "u", "p"))
    except KeyError as err:
        raise ValueError(f"{side} state: missing key {err.args[0]!r} (need rho, u, p)") from None
    for name, value in (("rho", rho), ("u", u), ("p", p)):
        if not math.isfinite(value):
            raise ValueError(f"{side} state: {name} = {value} is not a finite number")
    if rho < 0.0 or p < 0.0:
        raise ValueError(f"{side} state: rho and p must be >= 0 (got rho = {rho}, p = {p})")
    if rho == 0.0:
        return VACUUM
    return GasState(rho, u, p, math.sqrt(gamma * p / rho))


def pressure_function(p: float, state: GasState, gamma: float) -> tuple[float, float]:
    """Toro's ``f_K(p)`` and ``f_K'(p)`` for ``p > 0``.

    Shock (``p > p_K``): ``f = (p - p_K) sqrt(A/(p + B))``,
    ``f' = sqrt(A/(p + B)) (1 - (p - p_K)/(2 (p + B)))``.
    Rarefaction (``p <= p_K``): ``f = 2 c_K/(gamma-1) ((p/p_K)^z - 1)``,
    ``f' = (p/p_K)^(-(gamma+1)/(2 gamma)) / (rho_K c_K)``, ``z = (gamma-1)/(2 gamma)``.
    """
    if p > state.p:
        a = 2.0 / ((gamma + 1.0) * state.rho)
        b = (gamma - 1.0) / (gamma + 1.0) * state.p
        root = math.sqrt(a / (p + b))
        return (p - state.p) * root, root * (1.0 - (p - state.p) / (2.0 * (p + b)))
    ratio = p / state.p
    z = (gamma - 1.0) / (2.0 * gamma)
    f = 2.0 * state.c / (gamma - 1.0) * (ratio**z - 1.0)
    return f, ratio ** (-(gamma + 1.0) / (2.0 * gamma)) / (state.rho * state.c)


def two_rarefaction_pressure(left: GasState, right: GasState, gamma: float) -> float:
    """``p_TR = ((c_L + c_R - (gamma-1)/2 (u_R - u_L)) / (c_L/p_L^z + c_R/p_R^z))^(1/z)``,
    exact when both waves are rarefactions (nan if a side has ``p = 0`` or it overflows)."""
    if left.p <= 0.0 or right.p <= 0.0:
        return math.nan
    z = (gamma - 1.0) / (2.0 * gamma)
    num = left.c + right.c - 0.5 * (gamma - 1.0) * (right.u - left.u)
    try:  # a power 1/z = 2 gamma/(gamma - 1) overflows for gamma near 1
        return (num / (left.c / left.p**z + right.c / right.p**z)) ** (1.0 / z)
    except (OverflowError, ZeroDivisionError):
        return math.nan


def star_pressure(left: GasState, right: GasState, gamma: float) -> float:
    """The root ``p* > 0`` of ``f_L(p) + f_R(p) + u_R - u_L`` (non-vacuum case:
    ``f(0) = u_R - u_L - 2 (c_L + c_R)/(gamma-1) < 0``)."""
    du = right.u - left.u

    def f(p):
        fl, dfl = pressure_function(p, left, gamma)
        fr, dfr = pressure_function(p, right, gamma)
        return fl + fr + du, dfl + dfr

    guess = two_rarefaction_pressure(left, right, gamma)
    if not (guess > 0.0 and math.isfinite(guess)):
        pvrs = 0.5 * (left.p + right.p) - 0.125 * du * (left.rho + right.rho) * (left.c + right.c)
        guess = max(pvrs, 0.5 * (left.p + right.p), 1e-300)
    hi = max(guess, left.p, right.p, 1e-300)
    while f(hi)[0] <= 0.0:
        hi *= 4.0
    return safeguarded_newton(f, 0.0, hi, guess)


def shock_density(p_star: float, state: GasState, gamma: float) -> float:
    """Density behind a shock: ``rho_K (p* + G p_K)/(G p* + p_K)``, ``G = (gamma-1)/(gamma+1)``."""
    g6 = (gamma - 1.0) / (gamma + 1.0)
    return state.rho * (p_star + g6 * state.p) / (g6 * p_star + state.p)


def shock_mass_flux(p_star: float, state: GasState, gamma: float) -> float:
    """Mass flux through a shock, ``Q_K = sqrt((p* + B_K)/A_K)``; shock speeds
    ``S_L = u_L - Q_L/rho_L``, ``S_R = u_R + Q_R/rho_R``."""
    return math.sqrt(0.5 * state.rho * ((gamma + 1.0) * p_star + (gamma - 1.0) * state.p))


# --- the pieces of the self-similar solution, as functions of xi ---------------

def _constant_piece(state: GasState):
    """Piece holding a constant state (vacuum: zeros)."""

    def piece(xi):
        ones = np.ones_like(xi)
        return state.rho * ones, state.u * ones, state.p * ones

    return piece


def _fan_piece(state: GasState, gamma: float, sign: float):
    """Rarefaction fan of the left (``sign = +1``) or right (``sign = -1``) state:
    ``c = 2/(gamma+1) (c_K + sign (gamma-1)/2 (u_K - xi))``, ``u = xi + sign c``,
    ``rho = rho_K (c/c_K)^(2/(gamma-1))``, ``p = p_K (c/c_K)^(2 gamma/(gamma-1))``
    (the Riemann invariant ``u + sign 2c/(gamma-1)`` and the entropy are those of state K);
    ``u = 0`` where ``c = 0`` (exactly at a vacuum front), as in the vacuum."""

    def piece(xi):
        c = 2.0 / (gamma + 1.0) * (state.c + sign * 0.5 * (gamma - 1.0) * (state.u - xi))
        c = np.maximum(c, 0.0)
        ratio = c / state.c
        u = np.where(c > 0.0, xi + sign * c, 0.0)
        return state.rho * ratio ** (2.0 / (gamma - 1.0)), u, state.p * ratio ** (2.0 * gamma / (gamma - 1.0))

    return piece


class EulerRiemann(SelfSimilarSolution):
    """Exact solution of the Euler Riemann problem (ideal gas, ratio of specific heats ``gamma``).

    ``left`` and ``right`` are dicts with ``rho``, ``u``, ``p`` (``rho >= 0``,
    ``p >= 0``; ``rho == 0`` is a vacuum). Attributes after construction:

    * ``p_star``, ``u_star``, ``rho_star_left``, ``rho_star_right``: the star
      region (with a vacuum ``p_star = rho_star_* = 0``; ``u_star`` is the
      speed of the vacuum front if one side is vacuum initially, nan for a
      generated vacuum or vacuum on both sides);
    * ``left_wave``, ``right_wave``: ``"shock"`` or ``"rarefaction"`` (``None``
      for a side that is vacuum initially);
    * ``vacuum``: a vacuum is present initially or generated;
    * ``vacuum_fronts``: the speeds of the vacuum fronts (empty without vacuum).
    """

    fields = ("rho", "u", "p")

    def __init__(self, left: dict, right: dict, gamma: float, x0: float = 0.0):
        gamma = float(gamma)
        if not gamma > 1.0:
            raise ValueError(f"gamma must be > 1 (got {gamma})")
        self.gamma = gamma
        self.x0 = float(x0)
        self.left = _gas_state(left, gamma, "left")
        self.right = _gas_state(right, gamma, "right")
        self.vacuum_fronts: tuple[float, ...] = ()
        # the solution as a list of waves (kind, speed) and the pieces between them:
        # pieces[i] holds for speeds[i-1] <= xi < speeds[i]
        self._start()
        if self.left.is_vacuum or self.right.is_vacuum:
            self._solve_initial_vacuum()
        elif self._vacuum_generated():
            self._solve_generated_vacuum()
        else:
            self._solve_star_region()
        self.vacuum = bool(self.vacuum_fronts) or self.left.is_vacuum or self.right.is_vacuum
        self._finish()

    # --- construction ----------------------------------------------------------
    def _vacuum_generated(self) -> bool:
        """Pressure positivity condition violated: ``u_R - u_L >= 2 (c_L + c_R)/(gamma-1)``
        (except the trivial cold case ``c_L = c_R = 0``, ``u_R = u_L``)."""
        critical = 2.0 * (self.left.c + self.right.c) / (self.gamma - 1.0)
        du = self.right.u - self.left.u
        return du > critical or (du == critical and critical > 0.0)

    def _left_fan_into_vacuum(self) -> float:
        """Waves of the left rarefaction into vacuum; returns the front speed ``u_L + 2 c_L/(gamma-1)``."""
        L, g = self.left, self.gamma
        front = L.u + 2.0 * L.c / (g - 1.0)
        self._pieces.append(_constant_piece(L))
        self._add("rarefaction_head", L.u - L.c, _fan_piece(L, g, +1.0))
        self._add("dry_front", front, _constant_piece(VACUUM))
        return front

    def _right_fan_from_vacuum(self) -> float:
        """Waves of the right rarefaction into vacuum; returns the front speed ``u_R - 2 c_R/(gamma-1)``."""
        R, g = self.right, self.gamma
        front = R.u - 2.0 * R.c / (g - 1.0)
        self._add("dry_front", front, _fan_piece(R, g, -1.0))
        self._add("rarefaction_head", R.u + R.c, _constant_piece(R))
        return front

    def _set_vacuum_star(self, u_star: float = math.nan) -> None:
        self.p_star = 0.0
        self.u_star = u_star
        self.rho_star_left = 0.0
        self.rho_star_right = 0.0

    def _solve_initial_vacuum(self) -> None:
        L, R = self.left, self.right
        self._set_vacuum_star()
        self.left_wave = None if L.is_vacuum else "rarefaction"
        self.right_wave = None if R.is_vacuum else "rarefaction"
        if L.is_vacuum and R.is_vacuum:
            self._pieces.append(_constant_piece(L))
        elif R.is_vacuum:
            self.vacuum_fronts = (self._left_fan_into_vacuum(),)
            self.u_star = self.vacuum_fronts[0]
        else:
            self._pieces.append(_constant_piece(L))
            self.vacuum_fronts = (self._right_fan_from_vacuum(),)
            self.u_star = self.vacuum_fronts[0]

    def _solve_generated_vacuum(self) -> None:
        self._set_vacuum_star()
        self.left_wave = self.right_wave = "rarefaction"
        front_left = self._left_fan_into_vacuum()
        front_right = self._right_fan_from_vacuum()
        self.vacuum_fronts = (front_left, front_right)

    def _solve_star_region(self) -> None:
        L, R, g = self.left, self.right, self.gamma
        critical = 2.0 * (L.c + R.c) / (g - 1.0)
        du = R.u - L.u
        # du == critical here only in the cold case c_L = c_R = 0, u_L = u_R: p* = 0
        p_star = 0.0 if du == critical else star_pressure(L, R, g)
        f_left = pressure_function(p_star, L, g)[0] if p_star > 0 else -2.0 * L.c / (g - 1.0)
        f_right = pressure_function(p_star, R, g)[0] if p_star > 0 else -2.0 * R.c / (g - 1.0)
        self.p_star = p_star
        self.u_star = 0.5 * (L.u + R.u) + 0.5 * (f_right - f_left)
        self.left_wave = "shock" if p_star > L.p else "rarefaction"
        self.right_wave = "shock" if p_star > R.p else "rarefaction"
        self.rho_star_left = self._star_density(L)
        self.rho_star_right = self._star_density(R)
        star_left = GasState(self.rho_star_left, self.u_star, p_star, self._star_sound_speed(self.rho_star_left))
        star_right = GasState(self.rho_star_right, self.u_star, p_star, self._star_sound_speed(self.rho_star_right))

        self._pieces.append(_constant_piece(L))
        if self.left_wave == "shock":
            self._add("shock", L.u - shock_mass_flux(p_star, L, g) / L.rho, _constant_piece(star_left))
        else:
            self._add("rarefaction_head", L.u - L.c, _fan_piece(L, g, +1.0))
            self._add("rarefaction_tail", self.u_star - star_left.c, _constant_piece(star_left))
        self._add("contact", self.u_star, _constant_piece(star_right))
        if self.right_wave == "shock":
            self._add("shock", R.u + shock_mass_flux(p_star, R, g) / R.rho, _constant_piece(R))
        else:
            self._add("rarefaction_tail", self.u_star + star_right.c, _fan_piece(R, g, -1.0))
            self._add("rarefaction_head", R.u + R.c, _constant_piece(R))

    def _star_density(self, state: GasState) -> float:
        """``rho*_K``: shock adiabat if ``p* > p_K``, else isentrope ``rho_K (p*/p_K)^(1/gamma)``."""
        if self.p_star == state.p:
            return state.rho
        if self.p_star > state.p:
            return shock_density(self.p_star, state, self.gamma)
        return state.rho * (self.p_star / state.p) ** (1.0 / self.gamma)

    def _star_sound_speed(self, rho: float) -> float:
        return math.sqrt(self.gamma * self.p_star / rho) if rho > 0.0 else 0.0
