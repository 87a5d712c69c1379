"""What every benchmark file shares: skipping the large sizes when benchmarks
run only as tests (``--benchmark-disable``), the fastest timed round, whole
solves with speed and accuracy recorded together (the L1 error of every
field, and its order against the next smaller size of the same session), and
the cost exponent between two sizes."""

from __future__ import annotations

import json
import math

import pytest

import pmbench


def skip_unless_benchmarking(benchmark) -> None:
    """Large sizes run only when the benchmarks are timed (not in the test suite)."""
    if benchmark.disabled:
        pytest.skip("large sizes run only when benchmarking")


def fastest_seconds(benchmark, fallback: float) -> float:
    """The fastest timed round; ``fallback`` (e.g. the run's own wall time) when timing is off."""
    stats = getattr(benchmark, "stats", None)
    if stats is not None and not benchmark.disabled:
        return float(stats.stats.min)
    return fallback


def bench_solve(benchmark, case, solver: str, n: int, rounds: int = 3, metrics=(), **params):
    """Time whole solves (one warm-up round, so numba compilation is never
    timed) and store ``n``, ``steps``, ``particle_steps_per_s``, every
    ``l1_<field>`` and the named further metrics in ``extra_info``.
    Returns (result, errors)."""
    case = pmbench.load_case(case)
    out = {}

    def solve():
        out["res"] = pmbench.solve(case, solver, n, **params)

    benchmark.pedantic(solve, rounds=rounds, iterations=1, warmup_rounds=1)
    res = out["res"]
    assert res.ok, res.reason
    seconds = fastest_seconds(benchmark, res.wall_s)
    err = pmbench.errors(case, res)
    info = {"n": n, "steps": res.steps, "particle_steps_per_s": res.particle_steps / seconds}
    info.update({f"l1_{f}": err[f"l1_{f}"] for f in case.fields})
    info.update({k: err.get(k, float("nan")) for k in metrics})
    info.update(_ORDERS.record((case.name, solver, json.dumps(params, sort_keys=True, default=str)), n,
                               {f: err[f"l1_{f}"] for f in case.fields}))
    benchmark.extra_info.update(info)
    return res, err


class AccuracyOrder:
    """L1 errors recorded per (case, solver, params) and n; the order of each
    field against the largest smaller n benchmarked in the same session."""

    def __init__(self):
        self.errors: dict[tuple, dict[int, dict]] = {}

    def record(self, key: tuple, n: int, errors: dict) -> dict:
        seen = self.errors.setdefault(key, {})
        seen[n] = errors
        smaller = [m for m in seen if m < n]
        if not smaller:
            return {}
        m = max(smaller)
        out = {"order_from_n": m}
        for f, e in errors.items():
            e0 = seen[m].get(f, float("nan"))
            if e > 0 and e0 > 0:
                out[f"order_{f}"] = math.log(e0 / e) / math.log(n / m)
        return out


_ORDERS = AccuracyOrder()


class CostExponent:
    """Seconds per step recorded per size; the exponent against the largest smaller size seen."""

    def __init__(self):
        self.seconds: dict[int, float] = {}

    def record(self, n: int, seconds: float) -> dict:
        self.seconds[n] = seconds
        smaller = [m for m in self.seconds if m < n]
        if not smaller:
            return {}
        m = max(smaller)
        return {"cost_exponent_per_step": math.log(seconds / self.seconds[m]) / math.log(n / m), "cost_exponent_from_n": m}
