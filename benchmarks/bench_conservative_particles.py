"""Cost of the event-driven particle method ``conservative-particles``.

* Whole solves of ``burgers-sine-nwave`` (periodic sine to three breaking
  times: every particle but a few ends in the shock) from 10^3 to 10^6
  particles; 10^5 and 10^6 only when benchmarking.
* The fitted cost exponent (wall time against n, least squares in log-log)
  over the same sizes: the event queue makes the total cost N log N (goal of
  issue 5: exponent <= 1.15 from 10^3 to 10^6), not the N^2 of scanning all
  pairs for the next collision (the paper's Remark 21).
* One kernel call at 10^6 particles: ``run_events`` over the first half of
  the run (from t = 0 through the shock formation at t_end/3), the unit the
  solver calls between history samples: the method's "step".

``extra_info``: n, steps (= events processed: each is one exact time step that
touches O(1) particles), events_per_s, particle_steps_per_s (the same count per
second; the harness's particle_steps of this method), the run's error l1_u
(n <= 10^5: the metric's fine grid at 10^6 would take longer than the run),
and the particle count over time (``particles``, at ``particles_t``). No
assertion on time.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

import pmbench
from benchkit import fastest_seconds, skip_unless_benchmarking
from pmbench_plugins.conservative_particles.events import run_events
from pmbench_plugins.conservative_particles.initial import initial_particles
from pmbench_plugins.conservative_particles.layout import M_EVENTS, RUN_DONE, ST_META, make_params
from pmbench_plugins.conservative_particles.schedule import schedule_all
from pmbench_plugins.conservative_particles.state import build_state

SOLVER = "conservative-particles"
CASE = "burgers-sine-nwave"
SIZES = [1_000, 10_000, 100_000, 1_000_000]
CI_SIZES = [1_000, 10_000]


def _count_over_time(res, points: int = 40) -> tuple[list, list]:
    h = res.history
    idx = np.unique(np.linspace(0, len(h) - 1, points).astype(int))
    return [float(v) for v in h["t"].to_numpy()[idx]], [int(v) for v in h["particles"].to_numpy()[idx]]


@pytest.mark.parametrize("n", SIZES)
def test_sine_nwave_whole_solve(benchmark, n):
    if n not in CI_SIZES:
        skip_unless_benchmarking(benchmark)
    case = pmbench.load_case(CASE)
    out = {}

    def solve():
        out["res"] = pmbench.solve(case, SOLVER, n)

    benchmark.pedantic(solve, rounds=3 if n <= 100_000 else 2, iterations=1, warmup_rounds=1)
    res = out["res"]
    assert res.ok, res.reason
    seconds = fastest_seconds(benchmark, res.wall_s)
    times, counts = _count_over_time(res)
    l1 = pmbench.errors(case, res)["l1_u"] if n <= 100_000 else float("nan")
    benchmark.extra_info.update(
        n=n, steps=res.steps, events_per_s=res.steps / seconds, particle_steps_per_s=res.particle_steps / seconds,
        merges=res.events["merges"], insertions=res.events["insertions"], l1_u=l1,
        particles_t=times, particles=counts,
    )


def test_cost_exponent(benchmark):
    """Wall time of whole solves against n; the fitted exponent in extra_info."""
    sizes = CI_SIZES if benchmark.disabled else SIZES
    case = pmbench.load_case(CASE)
    walls = {}

    def sweep():
        for n in sizes:
            best = np.inf
            for _ in range(3 if n <= 100_000 else 2):
                res = pmbench.solve(case, SOLVER, n)
                assert res.ok, res.reason
                best = min(best, res.wall_s)
            walls[n] = best

    benchmark.pedantic(sweep, rounds=1, iterations=1, warmup_rounds=0 if benchmark.disabled else 1)
    ns = np.array(sorted(walls), dtype=float)
    ws = np.array([walls[int(n)] for n in ns])
    exponent = float(np.polyfit(np.log(ns), np.log(ws), 1)[0])
    benchmark.extra_info.update(n=int(ns[-1]), sizes=[int(n) for n in ns], wall_s=[float(w) for w in ws],
                                cost_exponent=exponent, steps=0, particle_steps_per_s=float("nan"), l1_u=float("nan"))


def test_event_batch_large_n(benchmark):
    """One run_events call (the events of the first half of the run, through the shock formation) at 10^6 particles."""
    skip_unless_benchmarking(benchmark)
    n = 1_000_000
    case = pmbench.load_case(CASE)
    flux = case.flux
    x, u, kinds, h = initial_particles(case, n, np.empty(0))
    t_stop = case.run.t_end / 2
    prm = make_params(flux_kind=flux.kind, flux_a=flux.a, periodic=True, length=1.0, a=0.0, b=1.0, d_max=4.0 / 3.0 * h,
                      track=False, t_end=case.run.t_end)
    infl = np.empty(0)
    done = {}

    def setup():
        st = build_state(x, u, kinds, flux, True)
        schedule_all(st, prm, 0.0)
        return (st,), {}

    def batch(st):
        t0 = time.perf_counter()
        code = run_events(st, prm, infl, t_stop)
        done.update(code=code, events=int(st[ST_META][M_EVENTS]), seconds=time.perf_counter() - t0)

    benchmark.pedantic(batch, setup=setup, rounds=3, iterations=1, warmup_rounds=1)
    assert done["code"] == RUN_DONE
    seconds = fastest_seconds(benchmark, done["seconds"])
    benchmark.extra_info.update(n=n, steps=done["events"], events_per_s=done["events"] / seconds,
                                particle_steps_per_s=done["events"] / seconds, l1_u=float("nan"))
