"""Continuity equation ``rho_t + (v(x) rho)_x = 0`` with a given velocity field.

Field ``rho``; conserved total ``mass = int rho dx``; flux ``v(x) rho``.
Parameters: ``velocity`` (an expression in x, positive on the domain) and
optionally ``velocity_dx`` (its derivative; differentiated symbolically from
``velocity`` when absent).
"""

from __future__ import annotations

import numpy as np

from ..expressions import Expression
from .base import EquationSystem, Param, positive


class Continuity(EquationSystem):
    name = "continuity"
    fields = ("rho",)
    conserved = ("mass",)
    parameters = {
        "velocity": Param(None, "velocity field v(x), an expression in x, positive on the domain"),
        "velocity_dx": Param("", "its derivative v'(x); taken symbolically from velocity when empty"),
    }

    def check_state_value(self, field, value, params):
        return positive(value)

    @staticmethod
    def velocity(params) -> Expression:
        return params["velocity"]

    @staticmethod
    def velocity_dx(params) -> Expression:
        d = params.get("velocity_dx")
        if isinstance(d, Expression):
            return d
        return params["velocity"].derivative()

    def conserved_densities(self, q, params, x=None):
        return {"mass": np.asarray(q["rho"], dtype=float)}

    def primitive(self, U, params, x=None):
        return {"rho": np.asarray(U["mass"], dtype=float)}

    def flux(self, q, params, x=None):
        return {"mass": self.velocity(params)(x) * q["rho"]}

    def max_speed(self, q, params, x=None):
        return np.abs(self.velocity(params)(x))
