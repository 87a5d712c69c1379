"""Cost of the SPH solver (pytest-benchmark).

* A fixed number of steps (kick-drift-kick, adaptive h with grad-h, viscosity
  and conductivity, buffer boundaries) on Sod at n = 10^4 and 10^5 (10^5
  only when benchmarking): ``particle_steps_per_s`` and, on the second size,
  the cost exponent per step ``log(t2/t1)/log(n2/n1)`` (1 = O(N)).
* Whole Sod solves at moderate n, with their density L1 error.
* The whole Sod solve at 10^4 (only when benchmarking): its density L1, the
  observed order from 800 and the particle-steps per second of the solve
  including its set-up. The goals against PySPH 1.0b2 (ADKE) on this machine:
  L1 <= 9.9e-4, order >= 0.55 (PySPH: 0.54), >= 7.6e6 particle-steps per
  second (20x PySPH's 3.8e5).

The goal of issue 7 is >= 4e6 particle-steps per second on one core at 10^5
particles. numba compilation is never timed (``warmup_rounds=1``, or a warm-up
solve); nothing asserts on time.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

import pmbench
from benchkit import CostExponent, bench_solve, skip_unless_benchmarking
from pmbench.solver import resolve_parameters
from pmbench_plugins.sph.simulation import Simulation
from pmbench_plugins.sph.solver import SPHSolver

SOLVER = "sph"
STEP_SIZES = (10_000, 100_000)
STEPS_PER_ROUND = 10
_per_step = CostExponent()


@pytest.mark.parametrize("n", STEP_SIZES)
def test_sph_steps(benchmark, n):
    if n > 10_000:
        skip_unless_benchmarking(benchmark)
    case = pmbench.load_case("sod")
    sim = Simulation(case, n, resolve_parameters(SPHSolver(), {}))
    t_end = case.run.t_end
    count = {"steps": 0}
    rounds = []

    def steps():
        t0 = time.perf_counter()
        for _ in range(STEPS_PER_ROUND):
            sim.step(sim.next_dt(t_end))
        rounds.append(time.perf_counter() - t0)
        count["steps"] += STEPS_PER_ROUND

    benchmark.pedantic(steps, rounds=5, iterations=1, warmup_rounds=1)
    # the fastest round (also when benchmark timing is disabled)
    seconds = min(rounds[1:] or rounds) / STEPS_PER_ROUND
    # the error at the time reached, against the exact solution at that time
    at = case.with_t_end(sim.t)
    fin = sim.final_state()
    res = pmbench.Result(t=sim.t, x=fin["x"], fields={f: fin[f] for f in ("rho", "u", "p")}, n=n, domain=case.domain)
    info = {
        "n": n,
        "steps": count["steps"],
        "t": sim.t,
        "seconds_per_step": seconds,
        "particle_steps_per_s": n / seconds,
        "l1_rho": pmbench.errors(at, res)["l1_rho"],
    }
    info.update(_per_step.record(n, seconds))
    benchmark.extra_info.update(info)


@pytest.mark.parametrize("n", (400, 800, 3200))
def test_sph_sod_solve(benchmark, n):
    if n > 800:
        skip_unless_benchmarking(benchmark)
    _, err = bench_solve(benchmark, "sod", SOLVER, n, rounds=3 if n <= 800 else 1, metrics=("blip_p", "drift_energy"))
    assert np.isfinite(err["l1_rho"])


def test_sph_sod_order_to_10k(benchmark):
    skip_unless_benchmarking(benchmark)
    case = pmbench.load_case("sod")
    coarse = pmbench.errors(case, pmbench.solve(case, SOLVER, 800))["l1_rho"]  # also compiles
    out = {}

    def solve():
        out["res"] = pmbench.solve(case, SOLVER, 10_000)

    benchmark.pedantic(solve, rounds=1, iterations=1, warmup_rounds=0)
    res = out["res"]
    assert res.ok, res.reason
    err = pmbench.errors(case, res)
    benchmark.extra_info.update({
        "n": 10_000,
        "steps": res.steps,
        "particle_steps_per_s": res.particle_steps / res.wall_s,
        "l1_rho": err["l1_rho"],
        "l1_rho_800": coarse,
        "order": math.log(coarse / err["l1_rho"]) / math.log(10_000 / 800),
        "blip_p": err["blip_p"],
    })
