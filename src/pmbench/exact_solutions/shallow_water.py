"""Exact Riemann solver for the 1D shallow-water equations (flat bed).

Equations::

    h_t + (h u)_x = 0
    (h u)_t + (h u^2 + g h^2 / 2)_x = 0,

with celerity ``c = sqrt(g h)``. The initial data are a left state for
``x < x0`` and a right state for ``x >= x0``; ``h = 0`` is a dry bed. The
solution is self-similar in ``xi = (x - x0)/t`` and follows Toro,
*Shock-Capturing Methods for Free-Surface Shallow Flows*, ch. 5:

* wet bed: the star depth ``h*`` is the root of
  ``f(h) = f_L(h) + f_R(h) + (u_R - u_L)`` with the depth functions

  - shock / bore (``h > h_K``): ``f_K = (h - h_K) sqrt(g (h + h_K)/(2 h h_K))``;
  - rarefaction (``h <= h_K``): ``f_K = 2 (sqrt(g h) - c_K)``;

  found by a safeguarded Newton iteration (two-rarefaction initial guess
  ``h = (c_L + c_R - (u_R - u_L)/2)^2/(4 g)``, bisection whenever a step leaves
  the bracket, relative change <= 1e-14);
  ``u* = (u_L + u_R)/2 + (f_R(h*) - f_L(h*))/2``;
  shock speeds ``S_L = u_L - c_L q_L``, ``S_R = u_R + c_R q_R`` with
  ``q_K = sqrt((h* + h_K) h* / (2 h_K^2))``;
* dry bed on the right: the left rarefaction (Ritter fan)
  ``u = (u_L + 2 c_L + 2 xi)/3``, ``c = (u_L + 2 c_L - xi)/3`` from
  ``u_L - c_L`` to the dry front ``u_L + 2 c_L``; dry bed on the left: the
  mirror image, front at ``u_R - 2 c_R``, head at ``u_R + c_R``;
* dry bed generated (``u_R - u_L >= 2 (c_L + c_R)``): both fans, with a dry
  region between the fronts ``u_L + 2 c_L`` and ``u_R - 2 c_R``.

Conventions:

* at the exact position of a discontinuity (bore, dry front) and at
  ``t == 0`` at ``x == x0`` the state to the **right** is returned;
* where the bed is dry ``h = 0`` and ``u = 0`` are returned (the velocity of
  no water is undefined; zero keeps the momentum density zero). A side given
  with ``h == 0`` is dry whatever its ``u``; at ``t == 0`` it is sampled as dry;
* a wave of zero strength (``h* == h_K``) is reported as a rarefaction of zero
  width. There is no contact wave (no passive scalar is carried).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .similarity import SelfSimilarSolution, safeguarded_newton


@dataclass(frozen=True)
class WaterState:
    """A constant state: depth, velocity, celerity ``c = sqrt(g h)``."""

    h: float
    u: float
    c: float

    @property
    def is_dry(self) -> bool:
        return self.h == 0.0


DRY = WaterState(0.0, 0.0, 0.0)


def _water_state(data: dict, g: float, side: str) -> WaterState:
    """Validated :class:`WaterState` from a dict with keys ``h``, ``u``."""
    try:
        h, u = float(data["h"]), float(data["u"])
    except KeyError as err:
        raise ValueError(f"{side} state: missing key {err.args[0]!r} (need h, u)") from None
    if not (math.isfinite(h) and math.isfinite(u)):
        raise ValueError(f"{side} state: h = {h}, u = {u} must be finite numbers")
    if h < 0.0:
        raise ValueError(f"{side} state: h must be >= 0 (got {h})")
    if h == 0.0:
        return DRY
    return WaterState(h, u, math.sqrt(g * h))


def depth_function(h: float, state: WaterState, g: float) -> tuple[float, float]:
    """Toro's ``f_K(h)`` and ``f_K'(h)`` for ``h > 0``.

    Shock (``h > h_K``): ``f = (h - h_K) G``, ``G = sqrt(g (h + h_K)/(2 h h_K))``,
    ``f' = G - g (h - h_K)/(4 h^2 G)``.
    Rarefaction (``h <= h_K``): ``f = 2 (sqrt(g h) - c_K)``, ``f' = sqrt(g/h)``.
    """
    if h > state.h:
        root = math.sqrt(0.5 * g * (h + state.h) / (h * state.h))
        return (h - state.h) * root, root - g * (h - state.h) / (4.0 * h * h * root)
    return 2.0 * (math.sqrt(g * h) - state.c), math.sqrt(g / h)


def star_depth(left: WaterState, right: WaterState, g: float) -> float:
    """The root ``h* > 0`` of ``f_L(h) + f_R(h) + u_R - u_L`` (wet case:
    ``f(0) = u_R - u_L - 2 (c_L + c_R) < 0``)."""
    du = right.u - left.u

    def f(h):
        fl, dfl = depth_function(h, left, g)
        fr, dfr = depth_function(h, right, g)
        return fl + fr + du, dfl + dfr

    guess = (0.5 * (left.c + right.c) - 0.25 * du) ** 2 / g
    hi = max(guess, left.h, right.h)
    while f(hi)[0] <= 0.0:
        hi *= 4.0
    return safeguarded_newton(f, 0.0, hi, guess)


def _constant_piece(state: WaterState):
    """Piece holding a constant state (dry: zeros)."""

    def piece(xi):
        ones = np.ones_like(xi)
        return state.h * ones, state.u * ones

    return piece


def _fan_piece(state: WaterState, g: float, sign: float):
    """Rarefaction fan of the left (``sign = +1``) or right (``sign = -1``) state:
    ``c = (sign (u_K - xi) + 2 c_K)/3``, ``u = xi + sign c``, ``h = c^2/g``
    (the Riemann invariant ``u + sign 2c`` is that of state K); ``u = 0`` where
    ``c = 0`` (exactly at a dry front), as in the dry region."""

    def piece(xi):
        c = np.maximum((sign * (state.u - xi) + 2.0 * state.c) / 3.0, 0.0)
        return c * c / g, np.where(c > 0.0, xi + sign * c, 0.0)

    return piece


class ShallowWaterRiemann(SelfSimilarSolution):
    """Exact solution of the shallow-water Riemann problem (gravity ``g``, flat bed).

    ``left`` and ``right`` are dicts with ``h`` (``>= 0``; 0 is a dry bed) and
    ``u``. Attributes after construction:

    * ``h_star``, ``u_star``: the star region (with a dry region between two
      fans ``h_star = 0``, ``u_star = nan``; with one side dry initially,
      ``h_star = 0`` and ``u_star`` the speed of the dry front);
    * ``left_wave``, ``right_wave``: ``"shock"`` or ``"rarefaction"`` (``None``
      for a side that is dry initially);
    * ``dry``: a dry region is present initially or generated;
    * ``dry_fronts``: the speeds of the dry fronts (empty if all wet).
    """

    fields = ("h", "u")

    def __init__(self, left: dict, right: dict, g: float, x0: float = 0.0):
        g = float(g)
        if not g > 0.0:
            raise ValueError(f"g must be > 0 (got {g})")
        self.g = g
        self.x0 = float(x0)
        self.left = _water_state(left, g, "left")
        self.right = _water_state(right, g, "right")
        self.dry_fronts: tuple[float, ...] = ()
        # waves (kind, speed) and the pieces between them: pieces[i] holds for
        # speeds[i-1] <= xi < speeds[i]
        self._start()
        L, R = self.left, self.right
        if L.is_dry or R.is_dry:
            self._solve_dry_side()
        elif R.u - L.u >= 2.0 * (L.c + R.c):
            self._solve_generated_dry()
        else:
            self._solve_wet()
        self.dry = bool(self.dry_fronts) or L.is_dry or R.is_dry
        self._finish()

    # --- construction ----------------------------------------------------------
    def _left_fan_to_dry(self) -> float:
        """Left rarefaction onto a dry bed; returns the front speed ``u_L + 2 c_L``."""
        L = self.left
        front = L.u + 2.0 * L.c
        self._pieces.append(_constant_piece(L))
        self._add("rarefaction_head", L.u - L.c, _fan_piece(L, self.g, +1.0))
        self._add("dry_front", front, _constant_piece(DRY))
        return front

    def _right_fan_from_dry(self) -> float:
        """Right rarefaction onto a dry bed; returns the front speed ``u_R - 2 c_R``."""
        R = self.right
        front = R.u - 2.0 * R.c
        self._add("dry_front", front, _fan_piece(R, self.g, -1.0))
        self._add("rarefaction_head", R.u + R.c, _constant_piece(R))
        return front

    def _solve_dry_side(self) -> None:
        L, R = self.left, self.right
        self.h_star = 0.0
        self.left_wave = None if L.is_dry else "rarefaction"
        self.right_wave = None if R.is_dry else "rarefaction"
        if L.is_dry and R.is_dry:
            self.u_star = math.nan
            self._pieces.append(_constant_piece(DRY))
        elif R.is_dry:
            self.dry_fronts = (self._left_fan_to_dry(),)
            self.u_star = self.dry_fronts[0]
        else:
            self._pieces.append(_constant_piece(DRY))
            self.dry_fronts = (self._right_fan_from_dry(),)
            self.u_star = self.dry_fronts[0]

    def _solve_generated_dry(self) -> None:
        self.h_star = 0.0
        self.u_star = math.nan
        self.left_wave = self.right_wave = "rarefaction"
        front_left = self._left_fan_to_dry()
        front_right = self._right_fan_from_dry()
        self.dry_fronts = (front_left, front_right)

    def _solve_wet(self) -> None:
        L, R, g = self.left, self.right, self.g
        h_star = star_depth(L, R, g)
        self.h_star = h_star
        self.u_star = 0.5 * (L.u + R.u) + 0.5 * (depth_function(h_star, R, g)[0] - depth_function(h_star, L, g)[0])
        self.left_wave = "shock" if h_star > L.h else "rarefaction"
        self.right_wave = "shock" if h_star > R.h else "rarefaction"
        star = WaterState(h_star, self.u_star, math.sqrt(g * h_star))

        self._pieces.append(_constant_piece(L))
        if self.left_wave == "shock":
            self._add("shock", L.u - L.c * self._shock_factor(L), _constant_piece(star))
        else:
            self._add("rarefaction_head", L.u - L.c, _fan_piece(L, g, +1.0))
            self._add("rarefaction_tail", self.u_star - star.c, _constant_piece(star))
        if self.right_wave == "shock":
            self._add("shock", R.u + R.c * self._shock_factor(R), _constant_piece(R))
        else:
            self._add("rarefaction_tail", self.u_star + star.c, _fan_piece(R, g, -1.0))
            self._add("rarefaction_head", R.u + R.c, _constant_piece(R))

    def _shock_factor(self, state: WaterState) -> float:
        """``q_K = sqrt((h* + h_K) h* / (2 h_K^2))``."""
        return math.sqrt(0.5 * (self.h_star + state.h) * self.h_star) / state.h


