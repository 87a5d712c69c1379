"""Shallow water over a bottom ``b(x)``: ``h_t + (hu)_x = 0``,
``(hu)_t + (hu^2 + g h^2/2)_x = -g h b'(x)``.

Fields ``h`` (depth, >= 0: dry bed allowed) and ``u``; the free surface
``eta = h + b`` is derived. Totals ``mass = int h dx`` (conserved) and
``momentum = int h u dx`` (conserved only over a flat bottom; over a sloping
one a solver reports the integrated source ``-g int h b' dx`` in its history
as ``source_momentum``, and the drift is measured net of it). Parameters ``g``
and ``bottom`` (an expression in x, default 0; its derivative is taken
symbolically). Energy is an entropy here (dissipated at bores), so it is not
a conserved total.
"""

from __future__ import annotations

import numpy as np

from .base import EquationSystem, Param, non_negative, positive


class ShallowWater(EquationSystem):
    name = "shallow_water"
    fields = ("h", "u")
    conserved = ("mass", "momentum")
    parameters = {
        "g": Param(9.81, "gravitational acceleration g", check=positive),
        "bottom": Param("0", "bottom elevation b(x), an expression in x (the free surface is h + b)"),
    }

    @staticmethod
    def flat(params) -> bool:
        """Whether the bottom is flat (a constant expression)."""
        b = params.get("bottom")
        return b is None or isinstance(b, str) or b.is_constant

    @staticmethod
    def bottom_at(params, x) -> np.ndarray:
        b = params.get("bottom")
        x = np.asarray(x, dtype=float)
        return np.zeros(x.shape) if b is None or isinstance(b, str) else b(x)

    def check_state_value(self, field, value, params):
        return non_negative(value) if field == "h" else None

    def conserved_densities(self, q, params, x=None):
        h = np.asarray(q["h"], dtype=float)
        return {"mass": h, "momentum": h * np.asarray(q["u"], dtype=float)}

    def primitive(self, U, params, x=None):
        h = np.asarray(U["mass"], dtype=float)
        hu = np.asarray(U["momentum"], dtype=float)
        with np.errstate(all="ignore"):
            u = np.where(h > 0, hu / np.where(h > 0, h, 1.0), 0.0)
        return {"h": h, "u": u}

    def flux(self, q, params, x=None):
        h = np.asarray(q["h"], dtype=float)
        u = np.asarray(q["u"], dtype=float)
        g = params["g"]
        return {"mass": h * u, "momentum": h * u * u + 0.5 * g * h * h}

    def scale_densities(self, q, params, x=None):
        h = np.asarray(q["h"], dtype=float)
        u = np.asarray(q["u"], dtype=float)
        c = np.sqrt(params["g"] * np.maximum(h, 0.0))
        return {"mass": np.abs(h), "momentum": h * (np.abs(u) + c)}

    def max_speed(self, q, params, x=None):
        h = np.asarray(q["h"], dtype=float)
        return np.abs(q["u"]) + np.sqrt(params["g"] * np.maximum(h, 0.0))
