"""From a Result to what is stored: the ``results.csv`` row (status, timings,
errors, drifts, diagnostics) and the profile the report draws (particles,
reconstruction and exact solution on a plotting grid, a zoom on the
sharpest feature, the history of the totals).

Metrics never lose a row: a case whose exact solution cannot be evaluated
for the given state gives a failed row saying so ("no exact solution for
this state: ..."), an unexpected error in the metrics a ``metrics_error``
column.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from ..exact_solutions import ExactNotAvailable, exact_solution
from ..metrics import drift_history, errors
from ..params import params_key
from ..result import Result
from ..solver import changed_parameters

PROFILE_POINTS = 2000
ZOOM_POINTS = 800


def _rate(res: Result) -> float:
    wall = res.timing.get("wall_s_min", res.wall_s) if res.timing else res.wall_s
    return res.particle_steps / wall if wall > 0 and res.steps > 0 else float("nan")


def result_row(case, solver, res: Result, variant: str = "", key_params: str | None = None) -> dict:
    """The results.csv row of a run; ``solver`` is the solver object, or only its
    name (a task whose solver did not load), then with ``key_params`` given."""
    named = isinstance(solver, str)
    row = dict(
        case=case.name,
        solver=solver if named else solver.name,
        variant=variant,
        n=int(res.n),
        status=res.status,
        reason=res.reason,
        t=float(res.t) if isinstance(res.t, (int, float)) else float("nan"),
        wall_s=float(res.wall_s),
        wall_s_min=float(res.timing.get("wall_s_min", res.wall_s)),
        wall_s_spread=float(res.timing.get("wall_s_spread", float("nan"))),
        repeats=int(res.timing.get("repeats", 1)),
        peak_mb=float(res.timing.get("peak_mb", float("nan"))),
        steps=int(res.steps) if isinstance(res.steps, (int, np.integer)) else 0,
        particle_steps_per_s=_rate(res),
        family="" if named else str(getattr(solver, "family", "")),
        equations=case.equations,
        params=key_params if key_params is not None else params_key(changed_parameters(solver, res.params)),
        events=json.dumps({str(k): int(v) for k, v in (res.events or {}).items()
                           if isinstance(v, (int, float, np.integer, np.floating)) and math.isfinite(v)},
                          sort_keys=True),
    )
    row["timed_out"] = res.status == "failed" and str(res.reason).startswith("time limit")
    try:
        row.update(errors(case, res))
    except ExactNotAvailable as exc:
        row.update(status="failed", reason=f"no exact solution for this state: {exc}")
    except (ArithmeticError, ValueError, FloatingPointError) as exc:
        if res.ok:
            row.update(status="failed", reason=f"no exact solution for this state: {type(exc).__name__}: {exc}")
    except Exception as exc:  # metrics must not lose the row
        row["metrics_error"] = f"{type(exc).__name__}: {exc}"
    first = case.fields[0]
    if f"ref_l1_{first}" in row:
        row["at_reference_accuracy"] = bool(row.get(f"l1_{first}", float("nan")) <= row[f"ref_l1_{first}"])
    return row


def profile_of(case, res: Result, points: int = PROFILE_POINTS) -> dict:
    """What the report needs to draw a run: particles, reconstruction and exact
    solution on a plotting grid, a zoom on the sharpest feature, the history."""
    out: dict[str, Any] = {"t": float(res.t if math.isfinite(res.t) else case.run.t_end), "status": res.status}
    a, b = case.domain.x
    xg = np.linspace(a, b, points)
    out["grid_x"] = xg
    try:
        sol = exact_solution(case)
        ex = sol.sample(xg, case.run.t_end)
        waves = sol.waves(case.run.t_end)
        for f, v in ex.items():
            out[f"exact_{f}"] = v
        out["wave_x"] = np.array([w.x for w in waves], dtype=float)
        out["wave_kind"] = [w.kind for w in waves]
    except ExactNotAvailable:
        sol, waves = None, []
    if len(res.x):
        out["particle_x"] = np.asarray(res.x, dtype=float)
        for f, v in res.fields.items():
            out[f"particle_{f}"] = np.asarray(v, dtype=float)
        if res.cell_edges is not None:
            out["cell_edges"] = np.asarray(res.cell_edges, dtype=float)
        if res.ok:
            for f, v in res.reconstruct(xg).items():
                out[f"recon_{f}"] = v
    sharp = ([w for w in waves if w.kind == "shock"] or [w for w in waves if w.kind == "contact"]
             or [w for w in waves if w.kind == "dry_front"] or waves)
    walls = [xw for xw, end in ((a, case.domain.left), (b, case.domain.right)) if end == "reflective"]
    shores = [w for w in waves if w.kind == "dry_front"]
    if sharp or walls:
        # a shoreline is where shallow-water methods fail, a wall where gas dynamics does
        # (wall heating); otherwise the sharpest wave
        centre = shores[0].x if shores else walls[0] if walls else sharp[0].x
        out["zoom_what"] = ("the shoreline" if shores else "the wall" if walls
                            else f"the {sharp[0].kind.replace('_', ' ')}")
        half = 0.04 * (b - a)
        xz = np.linspace(max(a, centre - half), min(b, centre + half), ZOOM_POINTS)
        out["zoom_x"] = xz
        if sol is not None:
            for f, v in sol.sample(xz, case.run.t_end).items():
                out[f"zoomexact_{f}"] = v
        if res.ok and len(res.x):
            for f, v in res.reconstruct(xz).items():
                out[f"zoomrecon_{f}"] = v
    if case.equations == "shallow_water" and not case.system.flat(case.parameters):
        # the report draws the free surface eta = h + b over the bottom b
        for key, xs in (("grid", xg), ("zoom", out.get("zoom_x")), ("particle", out.get("particle_x"))):
            if xs is not None:
                out[f"bottom_{key}"] = case.system.bottom_at(case.parameters, xs)
    hist = res.history
    if hist is not None and len(hist):
        for c in hist.columns:
            out[f"hist_{c}"] = hist[c].to_numpy(dtype=float)
        try:
            dh = drift_history(case, res, sol)
            for c in dh.columns:  # t and drift_<total>
                out[f"drifthist_{c.removeprefix('drift_')}"] = dh[c].to_numpy(dtype=float)
        except Exception:
            pass
    return out
