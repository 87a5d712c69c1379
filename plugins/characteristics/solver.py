"""The ``characteristics`` solver: particles on the characteristics of the
continuity equation or of a scalar conservation law (DESIGN.md, family 1).

Continuity (``rho_t + (v(x) rho)_x = 0``): ``dx_j/dt = v(x_j)``,
``drho_j/dt = -v'(x_j) rho_j`` by classical RK4 (:mod:`.continuity`).
Scalar law (``u_t + f(u)_x = 0``): ``dx_j/dt = f'(u_j)``, ``du_j/dt = 0``,
moved exactly until neighbours meet (:mod:`.scalar`). No particle management:
when characteristics cross the run ends as ``failed`` with the crossing time
-- the method's textbook failure.
"""

from __future__ import annotations

import pmbench

from .continuity import solve_continuity
from .placement import FANS, PLACEMENTS
from .reconstruct import KINDS
from .scalar import solve_scalar

# Default cfl. RK4's particle error is C dt^4 t with dt ~ cfl h / v_max; for
# continuity-sine-velocity C ~ 40 (fitted where the error is cleanly O(dt^4), see
# tests/test_characteristics.py), so cfl = 0.5 gives 1.5e-10 at n = 200 (the issue asks
# <= 1e-8). Both that error and the cubic reconstruction's scale as h^4 at fixed cfl,
# so at 0.5 the time error stays ~1% of the cubic field error at every n.
DEFAULT_CFL = 0.5


class CharacteristicsSolver(pmbench.Solver):
    name = "characteristics"
    family = "characteristics"
    equations = ("continuity", "scalar")
    # RK4 on the characteristic ODE never makes particles cross on this case, even at one
    # step for the whole run: the map shows accuracy falling as cfl^4, not a blow-up (scalar
    # laws move exactly, so there the crossing time does not depend on cfl at all).
    stability_defaults = {"case": "continuity-sine-velocity", "param": "cfl", "values": [0.5, 2.0, 8.0, 32.0], "n": [50, 100, 200]}
    parameters = {
        "cfl": pmbench.Param(
            DEFAULT_CFL,
            "step = cfl x the shortest time a particle needs to reach its neighbour (RK4 accuracy; scalar laws move exactly)",
            check=lambda v: None if 1e-6 <= v <= 1e3 else "a number from 1e-6 to 1e3",
        ),
        "placement": pmbench.Param("uniform", "initial particles: uniform spacing, or equal arc length of the initial field", choices=PLACEMENTS),
        "reconstruct": pmbench.Param("linear", "field between particles: linear, or monotone cubic Hermite", choices=KINDS),
        "fan": pmbench.Param("resolved", "a jump that opens a rarefaction: seeded with particles spaced ~h at t_end, or its two states only", choices=FANS),
    }

    def supports(self, case) -> bool:
        """Continuity or scalar cases on periodic or open (outflow/inflow) domains; a reflective
        wall has no meaning for particles that only follow characteristics."""
        return case.equations in self.equations and "reflective" not in (case.domain.left, case.domain.right)

    def solve(self, case, n: int, **params) -> pmbench.Result:
        if n < 2:
            return pmbench.Result(t=0.0, x=[], fields={}, status="failed", reason=f"n must be at least 2, got {n}")
        run = solve_continuity if case.equations == "continuity" else solve_scalar
        return run(case, int(n), float(params["cfl"]), params["placement"], params["reconstruct"], params["fan"])
