"""The solver protocol: everything pmbench asks of a solver, in one place.

A solver is any object with these attributes (subclassing :class:`Solver`
is a convenience that fills in the optional ones, not a requirement):

Required
    ``name``
        unique, used on the command line and in every table (``"sph"``).
    ``family``
        the method family it belongs to (``"sph"``, ``"finite-volume"``);
        solvers of one family share a colour and an expected cost exponent.
    ``equations``
        a tuple of the systems it solves (``("euler",)``; see
        :data:`pmbench.models.SYSTEMS`).
    ``parameters``
        ``{name: Param(default, "one-line meaning", choices=..., check=...)}``.
        pmbench resolves and checks every value **before** anything runs
        (solver defaults -> the case's ``[solver.<name>]`` table -> the
        variant's table -> ``--param``): an unknown name or a bad value is one
        sentence and exit code 2, never a failed row. ``solve`` then receives
        the complete set as keyword arguments.
    ``solve(case, n, **params) -> Result``
        one run at resolution ``n`` (particles or cells). A failure of the
        method is a returned ``Result(status="failed", reason="... at t = ...")``;
        an exception is caught by the harness and recorded the same way.
        Long loops call :func:`pmbench.check_time` once per step.

Optional (defaults in :class:`Solver`)
    ``supports(case) -> bool``
        whether it runs on a case (default: ``case.equations in equations``).
    ``warmup_n``
        the resolution of the untimed warm-up run that compiles the numba
        kernels before the timed one (default :data:`WARMUP_N`).
    ``stability_defaults``
        the stability map ``pmbench run --all`` draws for this solver,
        ``{"case": ..., "param": "cfl", "values": [...], "n": [...]}``
        (default: none; a solver with a ``cfl`` parameter then gets a map over
        0.5-4x its default on its first supported case).
    ``expected_cost_exponent``
        ``(kind, p)``: how its wall time should grow with n, ``kind`` either
        ``"per step"`` or ``"total"`` (default: that of its family in
        :data:`FAMILY_COST`, else ``("per step", 1.0)``).
"""

from __future__ import annotations

from typing import Any

from .params import Param, ParameterError, as_param, params_key, resolve  # noqa: F401  (re-exported)

WARMUP_N = 32
FAMILY_COST = {
    "characteristics": ("per step", 1.0),
    "conservative-particles": ("total", 1.1),  # event-driven, n log n over 10^3..10^6
    "mls": ("per step", 1.0),
    "sph": ("per step", 1.0),
    "finite-volume": ("per step", 1.0),
}


class Solver:
    """Base class with the protocol's optional parts filled in."""

    name: str = ""
    family: str = ""
    equations: tuple[str, ...] = ()
    parameters: dict[str, Param] = {}
    warmup_n: int = WARMUP_N
    stability_defaults: dict | None = None
    expected_cost_exponent: tuple[str, float] | None = None

    def supports(self, case) -> bool:
        return case.equations in self.equations

    def solve(self, case, n: int, **params):  # pragma: no cover - the contract
        raise NotImplementedError


# --- reading the protocol from any object ------------------------------------------

def parameter_table(solver) -> dict[str, Param]:
    """The solver's parameters as ``{name: Param}`` whichever form it declared."""
    return {key: as_param(spec) for key, spec in dict(getattr(solver, "parameters", {}) or {}).items()}


def supports(solver, case) -> bool:
    fn = getattr(solver, "supports", None)
    if callable(fn):
        return bool(fn(case))
    return case.equations in tuple(solver.equations)


def warmup_n(solver) -> int:
    return int(getattr(solver, "warmup_n", WARMUP_N) or WARMUP_N)


def stability_defaults(solver) -> dict | None:
    return getattr(solver, "stability_defaults", None) or None


def expected_cost_exponent(solver) -> tuple[str, float]:
    decl = getattr(solver, "expected_cost_exponent", None)
    if decl is not None:
        return tuple(decl) if isinstance(decl, (tuple, list)) else ("per step", float(decl))
    return FAMILY_COST.get(getattr(solver, "family", ""), ("per step", 1.0))


def problem_with(solver) -> str | None:
    """What makes an object unusable as a solver (one phrase), or None."""
    for attr in ("name", "family", "equations", "solve"):
        if not hasattr(solver, attr):
            return f"it has no attribute '{attr}'"
    if not isinstance(solver.name, str) or not solver.name:
        return "its name is not a non-empty string"
    if isinstance(solver.equations, str):
        return "its equations must be a tuple of system names, not a string"
    if not callable(solver.solve):
        return "its solve is not callable"
    try:
        parameter_table(solver)
    except Exception as exc:
        return f"its parameters are malformed ({type(exc).__name__}: {exc})"
    return None


# --- parameters ----------------------------------------------------------------------

def resolve_parameters(solver, *layers) -> dict:
    """The solver's full parameter set: defaults, then each layer, a dict of
    overrides or a ``(where, overrides)`` pair (``where`` prefixes messages)."""
    pairs = [("", layer) if isinstance(layer, dict) else layer for layer in layers]
    return resolve(parameter_table(solver), pairs, solver.name)


def changed_parameters(solver, params: dict) -> dict[str, Any]:
    """The parameters that differ from the solver's defaults."""
    table = parameter_table(solver)
    return {k: v for k, v in params.items() if k not in table or table[k].default != v}
