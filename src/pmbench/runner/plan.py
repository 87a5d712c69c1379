"""The task plan: which (case, solver, variant, n) runs, with which parameters.

Parameters are resolved and checked here, once, before anything runs:
the solver's defaults, then the case's ``[solver.<name>]`` table, then the
variant's table, then the user's ``--param`` values (each applied to the
solvers that have that parameter). A name no selected solver has, or a value
a solver does not admit, raises :class:`~pmbench.params.ParameterError`
(one sentence; the CLI's exit code 2).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..params import ParameterError, params_key
from ..registry import UnknownName
from ..solver import changed_parameters, parameter_table, resolve_parameters

DEFAULT_TIMEOUT = 120.0


@dataclass
class Task:
    """One cell of the run matrix (picklable; solved in a worker process)."""

    case: object
    solver: str
    n: int
    params: dict
    variant: str = ""
    timeout: float | None = DEFAULT_TIMEOUT
    profile: bool = True
    annotations: dict = field(default_factory=dict)  # extra columns for the row (e.g. a swept parameter)
    key_params: str = ""  # params_key of the parameters that differ from the solver's defaults

    def key(self) -> tuple:
        return (self.case.name, self.solver, self.variant, int(self.n), self.key_params)

    @property
    def label(self) -> str:
        v = f"[{self.variant}]" if self.variant else ""
        return f"{self.case.name} {self.solver}{v} n={self.n}"


def case_parameters(case, solver, variant: str = "", extra: dict | None = None) -> dict:
    """The solver's full parameter set for a case: defaults, the case's
    ``[solver.<name>]`` overrides and variant, then ``extra`` (``--param``)."""
    settings = dict(case.settings(solver.name))
    if variant not in settings:
        raise UnknownName(f"{case.source}: solver {solver.name} has no variant '{variant}' in this case")
    where = f"{case.source}: [solver.{solver.name}{'.variants.' + variant if variant else ''}]."
    return resolve_parameters(solver, (where, settings[variant]), ("--param ", extra or {}))


def check_user_parameters(solvers, extra: dict) -> None:
    """Every ``--param`` name belongs to at least one of the solvers, and its
    value is admissible for each solver that has it."""
    for key, value in (extra or {}).items():
        owners = [s for s in solvers if key in parameter_table(s)]
        if not owners:
            names = ", ".join(s.name for s in solvers) or "none"
            raise ParameterError(f"--param {key}: none of the selected solvers ({names}) has a parameter '{key}'")
        for s in owners:
            resolve_parameters(s, ("--param ", {key: value}))


def make_task(case, solver, n: int, params: dict, variant: str = "", timeout=DEFAULT_TIMEOUT, profile=True,
              annotations=None) -> Task:
    return Task(case, solver.name, int(n), params, variant, timeout, profile, dict(annotations or {}),
                params_key(changed_parameters(solver, params)))


def plan(registry, cases, solver_names=None, ns=None, extra_params=None, full: bool = False,
         timeout=DEFAULT_TIMEOUT, variants: bool = True) -> list[Task]:
    """The tasks for every (case, supporting solver, variant, n), largest n first;
    a profile is stored at the finest n, and at every n of a case without an
    analytic solution (for its self-convergence order)."""
    from ..exact_solutions import has_exact_solution

    chosen = [registry.solver(s) for s in (solver_names or sorted(registry.solvers))]
    check_user_parameters(chosen, extra_params or {})
    tasks = []
    for case in cases:
        every_n = not has_exact_solution(case)  # profiles at every n, for the self-convergence order
        for solver in chosen:
            from ..solver import supports

            if not supports(solver, case):
                continue
            table = parameter_table(solver)
            extra = {k: v for k, v in (extra_params or {}).items() if k in table}
            resolutions = list(ns or (case.run.full_resolutions if full and case.run.full_resolutions
                                      else case.run.resolutions))
            labels = [lab for lab, _ in case.settings(solver.name)] if variants else [""]
            finest = max(resolutions)
            for label in labels:
                params = case_parameters(case, solver, label, extra)
                for n in sorted(resolutions, reverse=True):
                    # the report draws profiles at the finest n only
                    tasks.append(make_task(case, solver, n, params, label, timeout, profile=every_n or n == finest))
    return tasks
