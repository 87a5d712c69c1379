"""Exact solutions a case names itself (its ``[exact]`` table), for scenes
whose initial data only approximate the analytic problem (a point blast as an
energy deposit) or whose solution the data alone do not reveal.

``NAMED[kind]`` gives the equations it belongs to, its parameters (each a
:class:`~pmbench.params.Param`) and a builder ``(case, params) -> ExactSolution``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..params import Param, non_negative, positive


@dataclass(frozen=True)
class NamedExact:
    equations: str
    parameters: dict
    build: Callable
    description: str


def _sedov(case, p):
    from .sedov import SedovPlanarExact

    return SedovPlanarExact(case.system, case.parameters, case.domain, E0=p["E0"], rho0=p["rho0"],
                            p_ambient=p["p_ambient"])


def _thacker(case, p):
    import numpy as np

    from .base import ExactNotAvailable
    from .thacker import ThackerPlanarExact

    sol = ThackerPlanarExact(case.system, case.parameters, case.domain, h0=p["h0"], a=p["a"], x_c=p["x_c"], xi=p["xi"])
    x = np.linspace(*case.domain.x, 2001)
    bowl = sol.inner.bottom(x)
    if not np.allclose(case.system.bottom_at(case.parameters, x), bowl, rtol=0, atol=1e-12 * max(1.0, np.abs(bowl).max())):
        raise ExactNotAvailable("the case's bottom is not Thacker's bowl h0 ((x - x_c)^2/a^2 - 1)")
    return sol


NAMED: dict[str, NamedExact] = {
    "sedov-planar": NamedExact(
        "euler",
        {"E0": Param(None, "blast energy per unit area (half-space at a reflective wall, else the full line)", check=positive),
         "rho0": Param(1.0, "ambient density", check=positive),
         "p_ambient": Param(0.0, "ambient pressure (the similarity solution assumes it negligible)", check=non_negative)},
        _sedov, "the planar Sedov-Taylor blast wave (similarity solution)"),
    "thacker-planar": NamedExact(
        "shallow_water",
        {"h0": Param(None, "depth of the bowl's vertex below the rim level", check=positive),
         "a": Param(None, "half-width of the bowl at the rim level", check=positive),
         "x_c": Param(None, "position of the bowl's vertex"),
         "xi": Param(None, "displacement of the water lens from the vertex at t = 0")},
        _thacker, "Thacker's planar surface oscillating in a parabolic bowl"),
}
