"""Computing and storing reference solutions (see
:mod:`pmbench.exact_solutions.reference` for what they are and where they live):
a case's ``reference`` solver at n and at n/2, once per content key."""

from __future__ import annotations

import io
import sys

import numpy as np

from .atomic import atomic_write_bytes
from .exact_solutions.base import ExactNotAvailable
from .exact_solutions.reference import ReferenceSolution, load, path_of, remember

REFERENCE_TIMEOUT = 1800.0


def _run(case, solver, n: int, params: dict):
    from .runner.timed import execute

    res = execute(case, solver, n, params, REFERENCE_TIMEOUT, repeat=False)
    if not res.ok:
        raise ExactNotAvailable(f"the reference run ({solver.name}, n = {n}) failed: {res.reason}")
    return res


def compute(case, registry=None) -> dict:
    """Run the reference at n and n/2; the arrays stored for it."""
    from .registry import load_registry
    from .runner.plan import case_parameters

    registry = registry or load_registry()
    ref = case.reference
    solver = registry.solver(ref["solver"])
    params = case_parameters(case, solver, "", ref.get("params") or {})
    fine = _run(case, solver, ref["n"], params)
    half = _run(case, solver, max(2, ref["n"] // 2), params)
    data = {"x": np.asarray(fine.x, dtype=float), "t": float(fine.t), "n": int(ref["n"])}
    if fine.cell_edges is not None:
        data["cell_edges"] = np.asarray(fine.cell_edges, dtype=float)
    for f in case.fields:
        data[f"field_{f}"] = np.asarray(fine.fields[f], dtype=float)
    sol = ReferenceSolution(case, data)
    a, b = case.domain.x
    grid = np.linspace(a, b, max(20_000, 8 * ref["n"]) + 1)
    mid = 0.5 * (grid[1:] + grid[:-1])
    got, want = half.reconstruct(mid), sol.sample(mid, fine.t)
    for f in case.fields:
        data[f"self_l1_{f}"] = float(np.sum(np.abs(got[f] - want[f])) * (grid[1] - grid[0]))
    return data


def ensure(case, registry=None, say=None) -> dict:
    """The stored reference of a case, computed and stored first if missing."""
    data = load(case)
    if data is not None:
        return data
    path = path_of(case)
    (say or (lambda line: print(f"pmbench: {line}", file=sys.stderr)))(
        f"computing the reference solution of {case.name} ({case.reference['solver']}, n = {case.reference['n']}) "
        f"once; it is kept in {path.parent}")
    data = compute(case, registry)
    buf = io.BytesIO()
    np.savez_compressed(buf, **{k: np.asarray(v) for k, v in data.items()})
    atomic_write_bytes(path, buf.getvalue())
    remember(case, data)
    return data
