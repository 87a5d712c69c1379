"""The contract of an exact solution.

An :class:`ExactSolution` gives the primitive fields at any (x, t), its wave
structure at time t (:class:`Wave`: shocks, contacts, rarefaction edges, dry
fronts, with positions), and exact cell averages of the conserved densities,
integrated piecewise between the wave positions (see
:mod:`pmbench.quadrature`). Subclasses implement :meth:`sample` and
:meth:`waves`; :meth:`cell_averages` and :meth:`smooth_breakpoints` come from
here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..quadrature import cell_integrals

WAVE_KINDS = ("shock", "contact", "rarefaction_head", "rarefaction_tail", "dry_front", "kink")


class ExactNotAvailable(Exception):
    """No exact solution is known for this case at this time (the message says why)."""


@dataclass(frozen=True)
class Wave:
    """A feature of the exact solution at a given time: ``kind`` is one of
    :data:`WAVE_KINDS`; ``x`` its position; ``speed`` its speed (nan if not constant)."""

    kind: str
    x: float
    speed: float = float("nan")

    @property
    def discontinuous(self) -> bool:
        return self.kind in ("shock", "contact")


class ExactSolution:
    """Base class. ``system`` and ``params`` are the case's equation system
    (:mod:`pmbench.models`) and its parameters; ``domain`` the case's Domain."""

    def __init__(self, system, params, domain):
        self.system = system
        self.params = params
        self.domain = domain

    @property
    def fields(self) -> tuple[str, ...]:
        return self.system.fields

    def sample(self, x, t: float) -> dict[str, np.ndarray]:
        """Primitive fields at the points x at time t."""
        raise NotImplementedError

    def waves(self, t: float) -> list[Wave]:
        """Wave features at time t, sorted by position."""
        raise NotImplementedError

    def breakpoints(self, t: float) -> np.ndarray:
        """Positions where the solution or its derivative may be non-smooth at time t."""
        pts = [w.x for w in self.waves(t)]
        a, b = self.domain.x
        if self.domain.periodic:
            pts = [a + (p - a) % (b - a) for p in pts]
        return np.unique(np.asarray(pts, dtype=float))

    def conserved(self, x, t: float) -> dict[str, np.ndarray]:
        """Conserved densities U at (x, t)."""
        return self.system.conserved_densities(self.sample(x, t), self.params, x)

    def cell_averages(self, edges, t: float, order: int = 10) -> dict[str, np.ndarray]:
        """Exact averages of the conserved densities over the cells
        ``[edges[i], edges[i+1]]`` (keys: the system's conserved totals)."""
        edges = np.asarray(edges, dtype=float)
        sums = cell_integrals(lambda x: self.conserved(x, t), edges, self.breakpoints(t), order)
        dx = np.diff(edges)
        return {k: v / dx for k, v in sums.items()}

    def cell_average_primitive(self, edges, t: float) -> dict[str, np.ndarray]:
        """The primitive fields of the exact conserved cell averages (what a
        finite-volume scheme's cell values are compared with)."""
        avg = self.cell_averages(edges, t)
        centres = 0.5 * (np.asarray(edges[1:]) + np.asarray(edges[:-1]))
        return self.system.primitive(avg, self.params, centres)
