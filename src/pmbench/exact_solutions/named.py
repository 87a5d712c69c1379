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


NAMED: dict[str, NamedExact] = {
    "sedov-planar": NamedExact(
        "euler",
        {"E0": Param(None, "blast energy per unit area (half-space at a reflective wall, else the full line)", check=positive),
         "rho0": Param(1.0, "ambient density", check=positive),
         "p_ambient": Param(0.0, "ambient pressure (the similarity solution assumes it negligible)", check=non_negative)},
        _sedov, "the planar Sedov-Taylor blast wave (similarity solution)"),
}
