"""The contract of an equation system: its primitive fields, conserved totals,
parameters, admissible states, conserved densities and physical fluxes.

Every system is a 1D conservation law ``U_t + F(U)_x = 0`` (the continuity
equation with a given ``v(x)`` included). The harness measures conservation as
``drift_<total> = (Q(t) - Q(0) - inflow(0, t)) / scale`` where ``Q = int U dx``,
``inflow = int_0^t (F(U(a, s)) - F(U(b, s))) ds`` through the two ends of the
domain and ``scale = int scale_density(U0) dx`` (see :meth:`scale_densities`).
"""

from __future__ import annotations


import numpy as np

from ..params import Param, non_negative, positive  # noqa: F401  (the systems' parameters)


class StateError(ValueError):
    """A state that the system does not admit; the message names the field."""


class EquationSystem:
    """Base class; subclasses set the class attributes and implement the maps."""

    name: str = ""
    fields: tuple[str, ...] = ()
    conserved: tuple[str, ...] = ()
    parameters: dict[str, Param] = {}

    # --- parameters and states ------------------------------------------------
    def check_state_value(self, field: str, value: float, params: dict) -> str | None:
        """Return what is wrong with ``field = value`` (e.g. 'a positive number'), or None."""
        return None

    def conserved_densities(self, q: dict[str, np.ndarray], params: dict, x=None) -> dict[str, np.ndarray]:
        """The conserved densities U(q) for primitive fields q."""
        raise NotImplementedError

    def primitive(self, U: dict[str, np.ndarray], params: dict, x=None) -> dict[str, np.ndarray]:
        """The primitive fields from conserved densities (inverse of :meth:`conserved_densities`)."""
        raise NotImplementedError

    def flux(self, q: dict[str, np.ndarray], params: dict, x=None) -> dict[str, np.ndarray]:
        """The physical flux F(U) of each conserved density, from primitive fields q at points x."""
        raise NotImplementedError

    def scale_densities(self, q: dict[str, np.ndarray], params: dict, x=None) -> dict[str, np.ndarray]:
        """Non-negative densities whose integrals set the scale of each total's drift."""
        U = self.conserved_densities(q, params, x)
        return {k: np.abs(v) for k, v in U.items()}

    def max_speed(self, q: dict[str, np.ndarray], params: dict, x=None) -> np.ndarray:
        """The largest characteristic speed |lambda| at each point."""
        raise NotImplementedError
