"""Compressible Euler equations of an ideal gas.

``rho_t + (rho u)_x = 0``, ``(rho u)_t + (rho u^2 + p)_x = 0``,
``E_t + (u (E + p))_x = 0`` with ``E = p/(gamma-1) + rho u^2/2``.
Fields ``rho``, ``u``, ``p``; conserved totals ``mass``, ``momentum``,
``energy``; parameter ``gamma``. The momentum scale is ``int rho (|u| + c) dx``
(c the sound speed) so that a flow at rest still has a meaningful scale.
"""

from __future__ import annotations

import numpy as np

from .base import EquationSystem, Param, positive


class Euler(EquationSystem):
    name = "euler"
    fields = ("rho", "u", "p")
    conserved = ("mass", "momentum", "energy")
    parameters = {"gamma": Param(1.4, "ratio of specific heats gamma (> 1)", check=lambda v: None if v > 1 else "a number greater than 1")}

    def check_state_value(self, field, value, params):
        return positive(value) if field in ("rho", "p") else None

    def conserved_densities(self, q, params, x=None):
        rho = np.asarray(q["rho"], dtype=float)
        u = np.asarray(q["u"], dtype=float)
        p = np.asarray(q["p"], dtype=float)
        return {"mass": rho, "momentum": rho * u, "energy": p / (params["gamma"] - 1.0) + 0.5 * rho * u * u}

    def primitive(self, U, params, x=None):
        rho = np.asarray(U["mass"], dtype=float)
        m = np.asarray(U["momentum"], dtype=float)
        E = np.asarray(U["energy"], dtype=float)
        with np.errstate(all="ignore"):
            u = np.where(rho > 0, m / np.where(rho > 0, rho, 1.0), 0.0)
        return {"rho": rho, "u": u, "p": (params["gamma"] - 1.0) * (E - 0.5 * rho * u * u)}

    def flux(self, q, params, x=None):
        rho = np.asarray(q["rho"], dtype=float)
        u = np.asarray(q["u"], dtype=float)
        p = np.asarray(q["p"], dtype=float)
        E = p / (params["gamma"] - 1.0) + 0.5 * rho * u * u
        return {"mass": rho * u, "momentum": rho * u * u + p, "energy": u * (E + p)}

    def scale_densities(self, q, params, x=None):
        rho = np.asarray(q["rho"], dtype=float)
        u = np.asarray(q["u"], dtype=float)
        p = np.asarray(q["p"], dtype=float)
        c = np.sqrt(params["gamma"] * np.maximum(p, 0.0) / np.where(rho > 0, rho, 1.0))
        U = self.conserved_densities(q, params)
        return {"mass": np.abs(rho), "momentum": rho * (np.abs(u) + c), "energy": np.abs(U["energy"])}

    def max_speed(self, q, params, x=None):
        rho = np.asarray(q["rho"], dtype=float)
        p = np.asarray(q["p"], dtype=float)
        return np.abs(q["u"]) + np.sqrt(params["gamma"] * np.maximum(p, 0.0) / np.where(rho > 0, rho, 1.0))
