"""Shallow water ``h_t + (hu)_x = 0``, ``(hu)_t + (hu^2 + g h^2/2)_x = 0``.

Fields ``h`` (depth, >= 0: dry bed allowed) and ``u``; conserved totals
``mass = int h dx`` and ``momentum = int h u dx``; parameter ``g``. Energy is an
entropy here (dissipated at bores), so it is not a conserved total.
"""

from __future__ import annotations

import numpy as np

from .base import EquationSystem, Param, non_negative, positive


class ShallowWater(EquationSystem):
    name = "shallow_water"
    fields = ("h", "u")
    conserved = ("mass", "momentum")
    parameters = {"g": Param(9.81, "gravitational acceleration g", check=positive)}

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
