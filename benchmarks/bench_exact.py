"""Cost of the exact solutions the metrics sample (pytest-benchmark).

The metrics evaluate the exact solution on max(10^4, 20 n) points per run, so
its cost is part of every row: the Lax-Oleinik N-wave (2^17 sampled pieces
of sin(2 pi x), about 4 10^5 candidate pieces once repeated over the periods)
and the Euler Riemann solution (Sod) at 10^5 points. ``extra_info``: n
(points), points_per_s.
"""

from __future__ import annotations

import numpy as np
import pytest

import pmbench
from benchkit import fastest_seconds
from pmbench.exact_solutions import exact_solution

POINTS = 100_000


@pytest.mark.parametrize("case_name", ["burgers-sine-nwave", "sod"])
def test_exact_sampling(benchmark, case_name):
    case = pmbench.load_case(case_name)
    sol = exact_solution(case)
    x = np.random.default_rng(0).uniform(*case.domain.x, POINTS)
    out = {}

    def sample():
        out["q"] = sol.sample(x, case.run.t_end)

    benchmark.pedantic(sample, rounds=5, iterations=1, warmup_rounds=1)
    assert all(np.isfinite(v).all() for v in out["q"].values())
    seconds = fastest_seconds(benchmark, float("nan"))
    benchmark.extra_info.update(n=POINTS, steps=1, points_per_s=POINTS / seconds, particle_steps_per_s=float("nan"))
