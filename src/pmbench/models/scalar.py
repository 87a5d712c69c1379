"""Scalar conservation law ``u_t + f(u)_x = 0``.

Field ``u``; conserved total ``mass = int u dx`` (the 'area' of Farjoun and
Seibold); flux ``f(u)`` by name (:mod:`pmbench.models.fluxes`). Parameters:
``flux`` (burgers | lwr | quartic | buckley_leverett) and ``M`` (the
Buckley-Leverett mobility ratio, default 0.5).
"""

from __future__ import annotations

import numpy as np

from .base import EquationSystem, Param
from .fluxes import FLUXES, Flux


def _check_flux(v):
    return None if v in FLUXES else "one of " + ", ".join(FLUXES)


class Scalar(EquationSystem):
    name = "scalar"
    fields = ("u",)
    conserved = ("mass",)
    parameters = {
        "flux": Param("burgers", "flux f(u): " + ", ".join(f"{k} {v.formula}" for k, v in FLUXES.items()), check=_check_flux),
        "M": Param(0.5, "Buckley-Leverett mobility ratio M in u^2/(u^2 + M(1-u)^2)", check=lambda v: None if v > 0 else "a positive number"),
    }

    @staticmethod
    def flux_of(params) -> Flux:
        name = params.get("flux", "burgers")
        return Flux(name, float(params.get("M", 0.5)) if name == "buckley_leverett" else 0.0)

    def check_state_value(self, field, value, params):
        r = FLUXES[params.get("flux", "burgers")].u_range
        if r is not None and not (r[0] <= value <= r[1]):
            return f"a number in [{r[0]:g}, {r[1]:g}] for the {params.get('flux')} flux"
        return None

    def conserved_densities(self, q, params, x=None):
        return {"mass": np.asarray(q["u"], dtype=float)}

    def primitive(self, U, params, x=None):
        return {"u": np.asarray(U["mass"], dtype=float)}

    def flux(self, q, params, x=None):
        return {"mass": self.flux_of(params).f(np.asarray(q["u"], dtype=float))}

    def max_speed(self, q, params, x=None):
        return np.abs(self.flux_of(params).df(np.asarray(q["u"], dtype=float)))
