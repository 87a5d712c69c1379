"""Lake at rest: still water over a bottom ``b(x)``.

Shallow water with a bottom, ``h_t + (h u)_x = 0``,
``(h u)_t + (h u^2 + g h^2/2)_x = -g h b'(x)``, is solved for all t by

    h(x) = max(0, eta0 - b(x)),   u = 0,

since where wet ``(g h^2/2)_x = g h h_x = -g h b'`` (``h + b = eta0``) and
where dry both sides vanish. A scheme that keeps it ("well balanced", the
C-property) balances the discrete pressure gradient against the discrete
bottom source. Where the bottom rises above ``eta0`` the bed is dry; the
shorelines ``b(x) = eta0`` stay put (``"dry_front"`` of speed 0), and a kink
of the bottom is a kink of h (``"kink"``).

SWASHES (Delestre et al., Int. J. Numer. Meth. Fluids 72 (2013) 269-300)
§3.1 "Lake at rest" on ``[0, 25]`` with the bump
``b(x) = max(0, 0.2 - 0.05 (x - 10)^2)`` (non-zero on ``8 < x < 12``, kinks
at 8 and 12, top 0.2 at x = 10), ``g = 9.81``, ``q = 0``:

* §3.1.1 immersed bump: ``eta0 = 0.5`` (h from 0.3 over the top to 0.5);
* §3.1.2 emerged bump: ``eta0 = 0.1``; the bump stands out of the water
  between the shorelines ``10 -/+ sqrt(2)`` (``0.2 - 0.05 s^2 = 0.1``).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from .base import ExactSolution, Wave
from .similarity import check_time

SWASHES_LAKE_DOMAIN = (0.0, 25.0)
SWASHES_BUMP_KINKS = (8.0, 12.0)


def swashes_bump(x):
    """SWASHES §3.1 bump ``b = max(0, 0.2 - 0.05 (x - 10)^2)``."""
    x = np.asarray(x, dtype=float)
    return np.maximum(0.0, 0.2 - 0.05 * (x - 10.0) ** 2)


def swashes_bump_slope(x):
    """``b'(x) = -0.1 (x - 10)`` on ``8 < x < 12``, 0 elsewhere (one-sided values at the kinks are not taken)."""
    x = np.asarray(x, dtype=float)
    return np.where(np.abs(x - 10.0) < 2.0, -0.1 * (x - 10.0), 0.0)


def find_shorelines(eta0: float, bottom, x_range, n_scan: int = 4097) -> tuple[float, ...]:
    """Points of ``x_range`` where ``b(x) = eta0`` and the bed changes from wet to dry:
    sign changes of ``eta0 - b`` on a grid of ``n_scan`` points, refined by Brent's method
    to 1e-14 (a root where the bottom only touches ``eta0`` without crossing is not a shoreline)."""
    lo, hi = (float(v) for v in x_range)
    xs = np.linspace(lo, hi, n_scan)
    d = eta0 - np.asarray(bottom(xs), dtype=float)

    def depth(x):
        return eta0 - float(np.asarray(bottom(np.array([x])))[0])

    found = []
    for i in range(n_scan - 1):
        if d[i] == 0.0 and 0 < i and d[i - 1] * d[i + 1] < 0.0:
            found.append(float(xs[i]))
        elif d[i] * d[i + 1] < 0.0:
            found.append(brentq(depth, xs[i], xs[i + 1], xtol=1e-14, rtol=4 * np.finfo(float).eps))
    return tuple(found)


class LakeAtRest:
    """``LakeAtRest(eta0, bottom, x_range, kinks=())``: still water at level ``eta0``.

    ``bottom`` maps an array of x to b(x); ``x_range`` is where shorelines are
    looked for; ``kinks`` the bottom's known non-smooth points. ``sample(x, t)``
    gives ``h = max(0, eta0 - b)``, ``u = 0``; ``waves(t)`` the shorelines
    (``"dry_front"``, speed 0) and the kinks (``"kink"``); ``free_surface(x)``
    is ``max(eta0, b)``.
    """

    fields = ("h", "u")

    def __init__(self, eta0: float, bottom, x_range=SWASHES_LAKE_DOMAIN, kinks=()):
        self.eta0 = float(eta0)
        self.bottom = bottom
        self.x_range = tuple(float(v) for v in x_range)
        self.kinks = tuple(float(k) for k in kinks)
        self.shorelines = find_shorelines(self.eta0, bottom, self.x_range)

    @classmethod
    def swashes_immersed(cls) -> "LakeAtRest":
        """SWASHES §3.1.1: eta0 = 0.5 over the bump."""
        return cls(0.5, swashes_bump, SWASHES_LAKE_DOMAIN, SWASHES_BUMP_KINKS)

    @classmethod
    def swashes_emerged(cls) -> "LakeAtRest":
        """SWASHES §3.1.2: eta0 = 0.1, shorelines at 10 -/+ sqrt(2)."""
        return cls(0.1, swashes_bump, SWASHES_LAKE_DOMAIN, SWASHES_BUMP_KINKS)

    def sample(self, x, t: float) -> dict[str, np.ndarray]:
        check_time(t)
        x = np.asarray(x, dtype=float)
        h = np.maximum(0.0, self.eta0 - np.asarray(self.bottom(x), dtype=float))
        return {"h": h, "u": np.zeros(x.shape)}

    def free_surface(self, x):
        return np.maximum(self.eta0, np.asarray(self.bottom(np.asarray(x, dtype=float)), dtype=float))

    def waves(self, t: float) -> list[Wave]:
        check_time(t)
        out = [Wave("dry_front", x, 0.0) for x in self.shorelines]
        out += [Wave("kink", x, 0.0) for x in self.kinks if not any(math.isclose(x, s) for s in self.shorelines)]
        return sorted(out, key=lambda w: w.x)


class LakeAtRestExact(ExactSolution):
    """:class:`LakeAtRest` on a case's domain (shorelines looked for in the domain)."""

    def __init__(self, system, params, domain, eta0: float, bottom, kinks=()):
        super().__init__(system, params, domain)
        self.inner = LakeAtRest(eta0, bottom, domain.x, kinks)

    def sample(self, x, t):
        return self.inner.sample(x, t)

    def waves(self, t):
        return self.inner.waves(t)
