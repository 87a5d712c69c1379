"""Cost of the MLS shallow-water particle method (pytest-benchmark; never asserts on time).

* one whole time step (:func:`.advance.advance`: step size, one SSP-RK3 step
  of three right-hand sides, checks, open ends, splits) on the dam-break-wet
  particles at n = 10^3, 10^4 and, when benchmarking, 10^5: the work per step
  is O(n) (neighbours by sorted order, fits in closed form), the time grows
  like n while the arrays fit in the caches and faster beyond (a step writes
  about 30 temporaries of length n: ~45 ns per particle-step at 10^4, ~125
  at 10^5 on the 2-core development machine, the same +80 ns the old fits
  had under their 345);
* the whole dam-break-wet solve at n = 800 and 1600 (and 3200 when
  benchmarking), with its L1(h);
* over a bottom: one whole step on the lake-at-rest-immersed particles at
  n = 10^3 and 10^4 (against the flat dam-break-wet step above, the cost of
  the free-surface form: the bottom at the particles and interfaces from its
  table, the sources), and the whole thacker-planar solve at n = 800 (1600
  when benchmarking), with its L1(h) and mass drift.

``extra_info``: ``n``, ``steps``, ``particle_steps_per_s``, for the steps the
cost exponent against the next smaller size, for the solves ``l1_h``/``l1_u``
and the mass drift.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

import pmbench
from benchkit import CostExponent, bench_solve, fastest_seconds, skip_unless_benchmarking
from pmbench_plugins.mls_shallow_water.advance import advance
from pmbench_plugins.mls_shallow_water.solver import RK_ARGUMENTS, MLSShallowWater, start, step_arguments

SOLVER = "mls-shallow-water"
CASE = "dam-break-wet"
LAKE = "lake-at-rest-immersed"
BOWL = "thacker-planar"
_per_step = CostExponent()
_per_step_bottom = CostExponent()


def step_runner(n, name=CASE):
    """A closure doing one whole step (as the solver's loop does) on the case's initial particles."""
    case = pmbench.load_case(name)
    p = {k: v.default for k, v in MLSShallowWater.parameters.items()}
    q = step_arguments(case, p)
    x, h, u, m, s0, bottom = start(case, n, p)
    args = (float(p["cfl"]), float(p["split"]) * s0) + tuple(q[k] for k in RK_ARGUMENTS) + (bottom,)
    pending = np.zeros(2)
    t_end = float(case.run.t_end)

    def one_step():
        return advance(x, h, u, m, 0.0, t_end, 0.0, pending, *args)

    one_step()  # compile / load from cache outside the timing
    return one_step


def _time_one_step(benchmark, one_step, n, exponent):
    """Time one step of n particles (its fastest round; once, untimed by the
    plugin, when benchmarks are disabled) and record it with the cost exponent."""
    rounds = max(3, min(50, 2_000_000 // n))
    benchmark.pedantic(one_step, rounds=rounds, iterations=1, warmup_rounds=1)
    if benchmark.disabled:
        t0 = time.perf_counter()
        one_step()
        seconds = time.perf_counter() - t0
    else:
        seconds = fastest_seconds(benchmark, float("nan"))
    benchmark.extra_info.update(n=n, steps=1, particle_steps_per_s=n / seconds, **exponent.record(n, seconds))


@pytest.mark.parametrize("n", [1_000, 10_000, 100_000])
def test_bench_one_step(benchmark, n):
    if n > 10_000:
        skip_unless_benchmarking(benchmark)
    _time_one_step(benchmark, step_runner(n), n, _per_step)


@pytest.mark.parametrize("n", [800, 1600, 3200])
def test_bench_solve(benchmark, n):
    if n > 1600:
        skip_unless_benchmarking(benchmark)
    bench_solve(benchmark, CASE, SOLVER, n, metrics=("tv_excess_h", "drift_mass"))


@pytest.mark.parametrize("n", [1_000, 10_000])
def test_bench_one_step_over_a_bottom(benchmark, n):
    _time_one_step(benchmark, step_runner(n, LAKE), n, _per_step_bottom)


@pytest.mark.parametrize("n", [800, 1600])
def test_bench_solve_thacker(benchmark, n):
    if n > 800:
        skip_unless_benchmarking(benchmark)
    bench_solve(benchmark, BOWL, SOLVER, n, metrics=("drift_mass", "drift_momentum"))
