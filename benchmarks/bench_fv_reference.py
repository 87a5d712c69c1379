"""Cost of the finite-volume baseline ``fv-reference``.

* Whole solves (one warm-up round, so numba compilation is never timed): the
  scalar Burgers shock at 3200 cells and the quartic bump at 1000, Sod at 800
  and 3200, the wet dam break at 800. The established code, PyClaw 5.14
  (classic Clawpack, Roe solvers with entropy fix, MC limiter, the same exact
  initial cell averages, claw.run() alone), fastest of 15 runs alternating
  with fv-reference on this machine under a load of 3-6: burgers-shock 3200
  0.058 s (20 ns per cell-step, L1 1.13e-4), quartic-bump 800 / 1000 0.0116 /
  0.0151 s (L1 2.75e-4 / 3.00e-4; a Roe solver for u^4/4 compiled for the
  comparison, Clawpack has none), sod 800 / 3200 0.037 / 0.55 s (issue 8,
  quieter: 0.034 / 0.40 s), dam-break-wet 800 0.019 s (depth L1 4.06e-3).
* The bottom path (hydrostatic reconstruction, :mod:`.kernels_bathymetry`):
  Thacker's bowl over one period at 800 cells (half of them dry most of the
  time) and the immersed lake at rest at 800 (every cell wet: the path's
  full cost per cell-step). Issue 19, CPU time (``time.process_time``, less
  sensitive to the shared machine's load than wall time) of whole solves,
  best of 15 per process, median of 7 processes alternating with the tree
  before the bottom path (7b27d28): burgers-shock 3200 7.0 -> 7.1, sod 800
  43.3 -> 42.9, dam-break-wet 800 32.2 -> 32.8 ns per cell-step (pair ratios
  0.96-1.05: unchanged); thacker-planar 800 30.0 ns.
* One MUSCL-Hancock + HLLC step of the Euler kernel at 2^17 cells (the kernel
  alone) on a flow that varies in every cell (no constant states whose
  branches predict well, as most of Sod's cells are).

``extra_info``: n, steps, particle_steps_per_s (cell-steps per second),
ns_per_cell_step, and the run's L1 error of every field (``l1_<field>``).
No assertion on time.
"""

from __future__ import annotations

import numpy as np
import pytest

import pmbench
from benchkit import bench_solve, fastest_seconds, skip_unless_benchmarking
from pmbench_plugins.fv_reference.grid import cell_edges, initial_state
from pmbench_plugins.fv_reference.schemes import EulerScheme

SOLVER = "fv-reference"
STEP_N = 1 << 17
ACTIVE_FLOW = {
    "name": "active-flow", "title": "smooth waves in every cell", "equations": "euler",
    "parameters": {"gamma": 1.4}, "domain": {"x": [0.0, 1.0], "boundary": "periodic"},
    "initial": {"kind": "expression", "rho": "1 + 0.2*sin(2*pi*64*x)", "u": "0.1*cos(2*pi*40*x)",
                "p": "1 + 0.1*sin(2*pi*24*x)"},
    "run": {"t_end": 1.0, "resolutions": [100]},
}
WHOLE_SOLVES = [("burgers-shock", 3200), ("quartic-bump", 1000), ("sod", 800), ("sod", 3200),
                ("dam-break-wet", 800), ("thacker-planar", 800), ("lake-at-rest-immersed", 800)]


@pytest.mark.parametrize("case,n", WHOLE_SOLVES)
def test_whole_solve(benchmark, case, n):
    res, _ = bench_solve(benchmark, case, SOLVER, n, rounds=3 if n >= 3200 else 7)
    seconds = fastest_seconds(benchmark, res.wall_s)
    benchmark.extra_info.update(ns_per_cell_step=1e9 * seconds / (n * res.steps))


def test_euler_step_large_n(benchmark):
    skip_unless_benchmarking(benchmark)
    case = pmbench.load_case(ACTIVE_FLOW)
    U = initial_state(case, cell_edges(case.domain, STEP_N))
    Unew = U.copy()
    params = {"limiter": "mc", "order": 2}
    scheme = EulerScheme(case, STEP_N, params, U)
    dt = 0.9 * scheme.dx / scheme.max_speed(U)
    inflow, out = np.zeros(3), np.zeros(6)
    status = {}

    def one_step():
        status["code"] = scheme.step(U, Unew, dt, inflow, out)

    benchmark.pedantic(one_step, rounds=20, iterations=1, warmup_rounds=1)
    assert status["code"] == 0
    seconds = fastest_seconds(benchmark, float("nan"))
    benchmark.extra_info.update(
        n=STEP_N, steps=1, particle_steps_per_s=STEP_N / seconds,
        ns_per_cell_step=1e9 * seconds / STEP_N, l1_rho=float("nan"),
    )
