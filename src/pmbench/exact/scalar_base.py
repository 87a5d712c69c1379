"""What the exact solutions of the scalar law ``u_t + f(u)_x = 0`` share
(:mod:`.scalar_riemann`, :mod:`.lax_oleinik`): the flux from a name, the checks
of states and times, and breakpoints on the whole line.

Orientation. Both solutions reduce to a *convex* problem: with a sign
``s = +-1`` put ``v = s u`` and ``phi(v) = s f(s v)``; then
``v_t + phi(v)_x = 0`` and ``phi'(v) = f'(s v)`` is the same characteristic
speed. The Riemann problem takes ``s = sign(u_R - u_L)`` (so that
``v_L < v_R``; the upper concave envelope of ``f`` becomes the lower convex
envelope of ``phi``); Lax-Oleinik takes ``s = +1`` for a convex flux and
``s = -1`` for a concave one (LWR: ``phi(w) = w + w^2``).
"""

from __future__ import annotations

import numpy as np

from ..models.fluxes import Flux
from .base import ExactSolution


def as_flux(flux) -> Flux:
    """A :class:`Flux` from a Flux or a flux name (Buckley-Leverett: M = 0.5)."""
    if isinstance(flux, Flux):
        return flux
    if isinstance(flux, str):
        return Flux(flux, 0.5 if flux == "buckley_leverett" else 0.0)
    raise TypeError(f"expected a Flux or a flux name, got {type(flux).__name__}")


def check_states(flux: Flux, values, what: str) -> None:
    """ValueError unless the values are finite and inside the flux's state range."""
    r = flux.u_range
    vals = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(vals)):
        raise ValueError(f"{what} must be finite numbers")
    if r is not None and (vals.min() < r[0] or vals.max() > r[1]):
        raise ValueError(f"{what} must lie in [{r[0]:g}, {r[1]:g}] for the {flux.name} flux")


def check_time(t) -> float:
    """t as a float, ValueError unless t >= 0."""
    t = float(t)
    if not t >= 0:
        raise ValueError(f"the time must be a non-negative number, got {t!r}")
    return t


class LineBreakpoints:
    """``breakpoints`` that also work without a domain (the real line)."""

    def breakpoints(self, t: float) -> np.ndarray:
        if self.domain is not None:
            return ExactSolution.breakpoints(self, t)
        return np.unique(np.asarray([w.x for w in self.waves(t)], dtype=float))
