"""The ``fv-reference`` solver: orchestration of the time loop (plain Python,
one kernel call per step).

Time step: ``dt = cfl dx / s_max`` with ``s_max`` the largest wave speed of
the current state (adaptive), or the fixed ``dt`` parameter; the last step is
shortened to land on ``t_end``. A run that would need more than
``MAX_STEPS`` steps (a fixed dt, or an adaptive one at the current speed)
fails at once with the count in the reason instead of running unbounded.
History (:mod:`.history`, bounded memory): at t = 0 and after every step (every
2^k-th step on very long runs, and always the last), the totals
``sum_i U_i dx`` and the cumulative boundary inflow
``inflow = sum_steps dt (F_left face - F_right face)``, so that
``total(t) - total(0) - inflow(t)`` is round-off on any domain.
Events: ``first_order_cells``, the sum over steps of the cells the positivity
fallback reconstructed piecewise constant. Diagnostics: ``cfl_max`` (the
largest ``dt s_max / dx`` taken) and ``ns_per_cell_step`` (wall time of the
time loop per cell and step). A failure (non-finite, negative density,
pressure or depth that the fallback could not avoid, a collapsed time step)
is a failed Result with the last valid state and the time of the failing step.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd

import pmbench

from . import status as st
from .grid import GHOSTS, cell_edges, initial_state
from .history import History
from .kernels_shallow_water import FLUXES as SHALLOW_WATER_FLUXES
from .limiters import LIMITERS
from .schemes import SCHEMES

DT_COLLAPSE = 1e-12  # relative to t_end: an adaptive step below this is a failure
MAX_STEPS = 10 ** 7  # a run needing more steps fails at once (at 1e3 cells: hours)


class FVReference(pmbench.Solver):
    name = "fv-reference"
    family = "finite-volume"
    equations = ("continuity", "scalar", "shallow_water", "euler")
    warmup_n = 32
    # MUSCL-Hancock is stable up to CFL 1 in 1D: the map brackets it
    stability_defaults = {"case": "sod", "param": "cfl", "values": [0.45, 0.9, 1.0, 1.1, 1.5], "n": [100, 200, 400]}
    parameters = {
        "limiter": pmbench.Param("mc", "slope limiter of the MUSCL reconstruction", choices=tuple(LIMITERS)),
        "cfl": pmbench.Param(0.9, "Courant number of the adaptive time step (MUSCL-Hancock is stable up to 1)"),
        "dt": pmbench.Param(0.0, "fixed time step; 0 = adaptive from cfl"),
        "order": pmbench.Param(2, "2 = MUSCL-Hancock, 1 = first-order Godunov (piecewise constant)", choices=(1, 2)),
        "dry_tol": pmbench.Param(1e-10, "shallow water: a depth below dry_tol * max initial depth is dry"),
        "flux": pmbench.Param("exact", "shallow water: face flux, the exact Riemann solution (Godunov) or HLL",
                              choices=tuple(SHALLOW_WATER_FLUXES)),
    }

    def solve(self, case, n, **params):
        if n < 2:
            raise pmbench.ParameterError(f"fv-reference needs at least 2 cells, got n = {n}")
        if not params["cfl"] > 0 or not params["dt"] >= 0 or not params["dry_tol"] >= 0:
            raise pmbench.ParameterError("fv-reference needs cfl > 0, dt >= 0 and dry_tol >= 0")
        edges = cell_edges(case.domain, n)
        centres = 0.5 * (edges[1:] + edges[:-1])
        t_end = float(case.run.t_end)
        fixed_dt = float(params["dt"])
        U = initial_state(case, edges)
        Unew = U.copy()
        scheme = SCHEMES[case.equations](case, n, params, U)
        m = len(scheme.rows)
        dx = scheme.dx
        cfl = float(params["cfl"])
        out = np.zeros(st.OUT_TOTALS + 2 * m)  # the kernels' output; the last m entries:
        inflow = out[st.OUT_TOTALS + m:]          # the cumulative inflow, a view the kernels add to
        record = out[st.OUT_TOTALS:]              # what the history keeps: m totals, m inflows
        out[st.OUT_TOTALS:st.OUT_TOTALS + m] = U[:, GHOSTS:GHOSTS + n].sum(axis=1) * dx
        history = History(2 * m)
        history.record(0.0, record)
        smax = scheme.max_speed(U)
        t, steps, demoted, cfl_max = 0.0, 0, 0, 0.0

        def failed(reason):
            record[:m] = U[:, GHOSTS:GHOSTS + n].sum(axis=1) * dx  # the last valid state's totals
            return pmbench.Result(t=t, x=centres, fields=scheme.fields(U), status="failed", reason=reason,
                                  steps=steps, events={"first_order_cells": demoted},
                                  history=self._history(scheme, history.finish(t, record)), cell_edges=edges)

        if fixed_dt > 0 and t_end / fixed_dt > MAX_STEPS:
            return failed(f"the fixed dt = {fixed_dt:.3g} needs {t_end / fixed_dt:.3g} steps to reach "
                          f"t_end = {t_end:g}, more than {MAX_STEPS:.0e}, at t = 0")
        t0 = time.perf_counter()
        while t < t_end:
            pmbench.check_time(t)
            dt = fixed_dt if fixed_dt > 0 else (cfl * dx / smax if smax > 0 else math.inf)
            last = t + dt * (1.0 + 1e-9) >= t_end  # no sliver of a last step
            if last:
                dt = t_end - t
            elif fixed_dt == 0 and dt < DT_COLLAPSE * t_end:
                return failed(f"time step collapsed (dt = {dt:.3g}) at t = {t:.6g}")
            elif steps + (t_end - t) / dt > MAX_STEPS:
                return failed(f"the time step dt = {dt:.3g} would need more than {MAX_STEPS:.0e} steps "
                              f"to reach t_end = {t_end:g}, at t = {t:.6g}")
            code = scheme.step(U, Unew, dt, inflow, out)
            if code != st.OK:
                where = int(out[st.OUT_BAD_CELL])
                at = f" in the cell at x = {centres[where]:.6g}" if 0 <= where < n else ""
                return failed(f"{st.REASONS.get(code, 'step failed')}{at} at t = {t + dt:.6g}")
            cfl_max = max(cfl_max, dt * smax / dx)
            U, Unew = Unew, U
            t = t_end if last else t + dt
            steps += 1
            smax = out[st.OUT_SPEED]
            demoted += int(out[st.OUT_DEMOTED])
            history.record(t, record)
        loop_s = time.perf_counter() - t0
        return pmbench.Result(
            t=t_end, x=centres, fields=scheme.fields(U), steps=steps,
            events={"first_order_cells": demoted},
            history=self._history(scheme, history.finish(t, record)), cell_edges=edges,
            diagnostics={"cfl_max": cfl_max,
                         "ns_per_cell_step": 1e9 * loop_s / (n * steps) if steps else float("nan")},
        )

    @staticmethod
    def _history(scheme, rows):
        """``t``, the totals and the cumulative inflows (see :mod:`.history`)."""
        m = len(scheme.rows)
        frame = {"t": rows[:, 0].copy()}
        for i, r in enumerate(scheme.rows):
            frame[r] = rows[:, 1 + i].copy()
        for i, r in enumerate(scheme.rows):
            frame[f"inflow_{r}"] = rows[:, 1 + m + i].copy()
        return pd.DataFrame(frame)
