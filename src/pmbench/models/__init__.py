"""Equation systems, one module each: fields, conserved totals, fluxes.

``SYSTEMS[name]`` is the system object for a case's ``equations``.
"""

from .base import EquationSystem, StateError
from .continuity import Continuity
from .euler import Euler
from .fluxes import FLUXES, Flux
from .scalar import Scalar
from .shallow_water import ShallowWater

SYSTEMS: dict[str, EquationSystem] = {
    s.name: s for s in (Continuity(), Scalar(), ShallowWater(), Euler())
}

__all__ = ["SYSTEMS", "EquationSystem", "StateError", "Flux", "FLUXES"]
