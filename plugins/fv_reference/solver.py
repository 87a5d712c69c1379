"""The ``fv-reference`` solver: set-up, the time limit, the history and the
Result in plain Python; the steps themselves in blocks of hundreds per
kernel call (:func:`.stepper.run_steps`: a call per step would cost more
than the step at a thousand cells).

Time step: ``dt = cfl dx / s_max`` with ``s_max`` the largest wave speed of
the current state (adaptive), or the fixed ``dt`` parameter; the last step is
shortened to land on ``t_end``. A run that would need more than
``MAX_STEPS`` steps (a fixed dt, or an adaptive one at the current speed)
fails at once with the count in the reason instead of running unbounded.
History (:mod:`.history`, bounded memory): at t = 0 and after every step (every
2^k-th step on very long runs, and always the last), the totals
``sum_i U_i dx`` and the cumulative boundary inflow
``inflow = sum_steps dt (F_left face - F_right face)``, so that
``total(t) - total(0) - inflow(t)`` is round-off on any domain; over a
sloping bottom also ``source_momentum = sum_steps dt sum_k s_k``, the bottom
force the scheme applied (:mod:`.kernels_bathymetry`), so that
``momentum(t) - momentum(0) - inflow(t) - source(t)`` is round-off.
Events: ``first_order_cells``, the sum over steps of the cells the positivity
fallback reconstructed piecewise constant. Diagnostics: ``cfl_max`` (the
largest ``dt s_max / dx`` taken) and ``ns_per_cell_step`` (wall time of the
time loop per cell and step). A failure (non-finite, negative density,
pressure or depth that the fallback could not avoid, a collapsed time step)
is a failed Result with the last valid state and the time of the failing step.
"""

from __future__ import annotations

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
BLOCK_STEPS = 4096         # steps per kernel call at most ...
BLOCK_CELL_STEPS = 1 << 20  # ... and about this many cell-steps (10-40 ms between time-limit checks)


class FVReference(pmbench.Solver):
    name = "fv-reference"
    family = "finite-volume"
    equations = ("continuity", "scalar", "shallow_water", "euler")
    warmup_n = 32
    # MUSCL-Hancock is stable up to CFL 1 in 1D: the map brackets it
    stability_defaults = {"case": "sod", "param": "cfl", "values": [0.45, 0.9, 1.0, 1.1, 1.5], "n": [100, 200, 400]}
    parameters = {
        "limiter": pmbench.Param("mc", "slope limiter of the MUSCL reconstruction", choices=tuple(LIMITERS)),
        "cfl": pmbench.Param(0.9, "Courant number of the adaptive time step (MUSCL-Hancock is stable up to 1)",
                             check=lambda v: None if 1e-6 <= v <= 100 else "a Courant number from 1e-6 to 100"),
        "dt": pmbench.Param(0.0, "fixed time step; 0 = adaptive from cfl",
                            check=lambda v: None if v == 0 or 1e-30 <= v <= 1e30 else "0 (adaptive) or a step from 1e-30 to 1e30"),
        "order": pmbench.Param(2, "2 = MUSCL-Hancock, 1 = first-order Godunov (piecewise constant)", choices=(1, 2)),
        "dry_tol": pmbench.Param(1e-10, "shallow water: a depth below dry_tol * max initial depth is dry",
                                 check=lambda v: None if 0 <= v < 1 else "a fraction from 0 to 1"),
        "flux": pmbench.Param("exact", "shallow water: face flux, the exact Riemann solution (Godunov) or HLL",
                              choices=tuple(SHALLOW_WATER_FLUXES)),
    }

    def supports(self, case) -> bool:
        """Every system, shallow water over any bottom (well balanced, :mod:`.kernels_bathymetry`)."""
        return case.equations in self.equations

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
        scheme = SCHEMES[case.equations](case, n, params, U)
        m = len(scheme.rows)
        e = len(scheme.sources)
        out = np.zeros(st.OUT_TOTALS + m + e)  # the step kernel's output (see status)
        inflow = np.zeros(m + e)  # the cumulative boundary inflows and sources, which the kernel adds to
        history = History(2 * m + e)
        totals = U[:, GHOSTS:GHOSTS + n].sum(axis=1) * scheme.dx
        history.extend(np.concatenate(([0.0], totals, inflow))[None, :])
        clock = np.zeros(st.CLOCK_SIZE)
        clock[st.CLOCK_T_END] = t_end
        clock[st.CLOCK_DT_FIXED] = fixed_dt
        clock[st.CLOCK_CFL] = float(params["cfl"])
        clock[st.CLOCK_SPEED] = scheme.max_speed(U)
        block = np.empty((max(1, min(BLOCK_STEPS, BLOCK_CELL_STEPS // n)), 1 + 2 * m + e))

        def result(status="ok", reason=""):
            steps = int(clock[st.CLOCK_STEPS])
            return pmbench.Result(
                t=float(clock[st.CLOCK_T]), x=centres, fields=scheme.fields(U), status=status, reason=reason,
                steps=steps, events={"first_order_cells": int(clock[st.CLOCK_DEMOTED])},
                history=self._history(scheme, history.rows()), cell_edges=edges,
                diagnostics={"cfl_max": float(clock[st.CLOCK_CFL_MAX])} if status == "ok" else {})

        if fixed_dt > 0 and t_end / fixed_dt > MAX_STEPS:
            return result("failed", f"the fixed dt = {fixed_dt:.3g} needs {t_end / fixed_dt:.3g} steps to reach "
                                    f"t_end = {t_end:g}, more than {MAX_STEPS:.0e}, at t = 0")
        t0 = time.perf_counter()
        while clock[st.CLOCK_T] < t_end:
            pmbench.check_time(float(clock[st.CLOCK_T]))
            before = int(clock[st.CLOCK_STEPS])
            code = scheme.march(U, inflow, out, clock, block, MAX_STEPS, DT_COLLAPSE * t_end)
            history.extend(block[:int(clock[st.CLOCK_STEPS]) - before])
            if code != st.OK:
                return result("failed", self._reason(code, clock, out, centres))
        loop_s = time.perf_counter() - t0
        res = result()
        steps = res.steps
        res.diagnostics["ns_per_cell_step"] = 1e9 * loop_s / (n * steps) if steps else float("nan")
        return res

    @staticmethod
    def _reason(code, clock, out, centres):
        t, dt = float(clock[st.CLOCK_T]), float(clock[st.CLOCK_DT])
        if code == st.DT_COLLAPSED:
            return f"time step collapsed (dt = {dt:.3g}) at t = {t:.6g}"
        if code == st.TOO_MANY_STEPS:
            return (f"the time step dt = {dt:.3g} would need more than {MAX_STEPS:.0e} steps to reach "
                    f"t_end = {clock[st.CLOCK_T_END]:g}, at t = {t:.6g}")
        where = int(out[st.OUT_BAD_CELL])
        at = f" in the cell at x = {centres[where]:.6g}" if 0 <= where < len(centres) else ""
        return f"{st.REASONS.get(code, 'step failed')}{at} at t = {t + dt:.6g}"

    @staticmethod
    def _history(scheme, rows):
        """``t``, the totals, the cumulative inflows and sources (see :mod:`.history`)."""
        m = len(scheme.rows)
        frame = {"t": rows[:, 0].copy()}
        for i, r in enumerate(scheme.rows):
            frame[r] = rows[:, 1 + i].copy()
        for i, r in enumerate(scheme.rows):
            frame[f"inflow_{r}"] = rows[:, 1 + m + i].copy()
        for i, r in enumerate(scheme.sources):
            frame[f"source_{r}"] = rows[:, 1 + 2 * m + i].copy()
        return pd.DataFrame(frame)
