"""Stability maps: the outcome of a solver over a grid of (cfl or dt) x n.

``stability.csv`` holds one row per (case, solver, param, value, n) with the
status, the reason and the time reached; the report colours the grid by
outcome with the failure reasons in a legend. A solver may declare its own
default map as an attribute::

    stability_defaults = {"case": "sod", "param": "cfl", "values": [0.1, 0.3, 0.6, 1.2], "n": [100, 200, 400]}

otherwise a solver with a ``cfl`` parameter gets a map on its first
supported standard case at 0.5, 1, 2 and 4 times its default cfl.
"""

from __future__ import annotations

import re

from .params import ParameterError
from .runner import DEFAULT_TIMEOUT, case_parameters, make_task, run_matrix
from .solver import parameter_table, stability_defaults, supports
from .store import ResultStore

STABILITY_FILE = "stability.csv"
DEFAULT_NS = (100, 200, 400)


def reason_class(reason: str) -> str:
    """A failure reason without its numbers ('non-finite values in rho at t = 0.1' -> 'non-finite values in rho')."""
    text = re.sub(r"\s*(at|after|before)\s+t\s*=\s*[-+0-9.eE]+", "", reason or "")
    text = re.sub(r"[-+]?\d+(\.\d+)?([eE][-+]?\d+)?", "#", text)
    return text.strip(" .;,") or "failed"


def map_tasks(case, solver, param, values, ns, timeout=DEFAULT_TIMEOUT):
    """One task per (value, n), the swept parameter in the row's ``param``/``value`` columns."""
    if param not in parameter_table(solver):
        raise ParameterError(f"solver {solver.name} has no parameter '{param}' to sweep")
    tasks = []
    for value in values:
        params = case_parameters(case, solver, "", {param: value})
        for n in sorted(ns, reverse=True):
            tasks.append(make_task(case, solver, n, params, "", timeout, profile=False,
                                   annotations={"param": param, "value": float(params[param])}))
    return tasks


def stability_map(registry, case, solver, param, values, ns, out_dir, jobs=None, timeout=DEFAULT_TIMEOUT,
                  progress=None, store=None, executor=None, memory_mb=None):
    """Run one stability map and add its rows to ``out_dir/stability.csv``."""
    case = registry.case(case)
    solver = registry.solver(solver)
    tasks = map_tasks(case, solver, param, values, ns, timeout)
    own = store is None
    store = store or ResultStore(out_dir, filename=STABILITY_FILE, profiles=False)
    run_matrix(tasks, store, registry, jobs=jobs, progress=progress, executor=executor, memory_mb=memory_mb)
    if own:
        store.flush()
    return store


def _up_to_finest(ns, case) -> list:
    """The map's resolutions, extended by the case's default resolutions above them (up to its finest)."""
    ns = sorted(set(int(n) for n in ns))
    if case is None:
        return ns
    return ns + [int(n) for n in sorted(case.run.resolutions) if n > ns[-1]]


def default_plan(solver, cases):
    """(case name, param, values, ns) of a solver's default map, or None; the
    resolutions reach the case's finest default n."""
    decl = stability_defaults(solver)
    if decl:
        ns = _up_to_finest(decl.get("n", DEFAULT_NS), cases.get(decl["case"]))
        return decl["case"], decl.get("param", "cfl"), list(decl["values"]), ns
    table = parameter_table(solver)
    if "cfl" not in table:
        return None
    for name in sorted(cases):
        if supports(solver, cases[name]):
            c = float(table["cfl"].default)
            return name, "cfl", [0.5 * c, c, 2 * c, 4 * c], _up_to_finest(DEFAULT_NS, cases[name])
    return None


def default_maps(registry, out_dir, jobs=None, progress=None, timeout=DEFAULT_TIMEOUT, fresh=False, solvers=None,
                 executor=None, memory_mb=None):
    """The small map per solver that ``pmbench run --all`` includes, all in one matrix."""
    store = ResultStore(out_dir, fresh=fresh, filename=STABILITY_FILE, profiles=False)
    tasks = []
    for name in sorted(solvers or registry.solvers):
        solver = registry.solvers[name]
        p = default_plan(solver, registry.cases)
        if p is None or p[0] not in registry.cases:
            continue
        case, param, values, ns = p
        tasks += map_tasks(registry.cases[case], solver, param, values, ns, timeout)
    run_matrix(tasks, store, registry, jobs=jobs, progress=progress, executor=executor, memory_mb=memory_mb)
    store.flush()
    return store
