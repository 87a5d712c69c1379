"""What the Dask executor costs per task, against the local pool, so a user
knows from which run length a cluster pays.

The same near-empty tasks (the test solver ``sleeper`` with ``seconds=0`` on
Sod, n = 40, 41, ...: a solve of about 1e-4 s, then its row and errors, no
profile) run three ways: one after another in this process
(``run_task``, the work itself), through ``run_matrix`` on the local pool,
and on a local Dask cluster, both with :data:`WORKERS` single-threaded
worker processes (the cluster's stay up between rounds; the pool forks anew
per matrix, as every ``pmbench run`` does). Rounds alternate the three;
medians are kept (the machine is shared).

``extra_info`` (seconds):

* ``work_s_per_task``: ``run_task`` alone, per task;
* ``pool_s_per_task``, ``cluster_s_per_task``: wall time of the matrix per task;
* ``cluster_extra_s_per_task``: the worker-seconds a task costs on the
  cluster beyond the pool, ``(cluster - pool) x WORKERS``: serialising the
  task and its row, the scheduler's round trips, the start event (the
  difference of two runs under the same load, which a shared machine
  inflates less than each absolute figure);
* ``latency_s``: one task alone, submitted and its row back;
* ``noop_roundtrip_s``: ``client.submit`` of a function that does nothing, to its result;
* ``client_s_per_row``: what this process spends storing one row (the
  store's logged, fsynced line): the serial part of any run;
* ``run_length_for_90pct_s``: ``9 x cluster_extra``: from this run length
  on, a cluster loses under 10% of its workers' time to scheduling, so k
  machines give about k times one machine's throughput;
* ``workers_per_run_second``: ``1 / client_s_per_row``: the client keeps up
  with ``W`` workers while ``W / run length`` stays under this.

No assertion on time (only that every row is ok). Run it with
``pytest benchmarks/bench_cluster.py --benchmark-only``; under
``--benchmark-disable`` (the test suite) one small round checks the code.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import pytest

import pmbench
from pmbench.runner import case_parameters, make_task, run_matrix
from pmbench.store import ResultStore

pytest.importorskip("distributed")

TEST_SOLVERS = Path(__file__).resolve().parents[1] / "tests" / "fixtures" / "solvers"
WORKERS = 2
TASKS = 60
ROUNDS = 5


def _tasks(registry, count: int, first_n: int = 40):
    case = registry.case("sod")
    solver = registry.solver("sleeper")
    params = dict(case_parameters(case, solver, "", {"seconds": 0.0}))
    return [make_task(case, solver, n, params, profile=False) for n in range(first_n, first_n + count)]


def _matrix_seconds(tasks, registry, out, executor=None) -> float:
    store = ResultStore(out, fresh=True, profiles=False)
    t0 = time.perf_counter()
    run_matrix(tasks, store, registry, jobs=WORKERS, executor=executor)
    seconds = time.perf_counter() - t0
    store.flush()
    assert all(r["status"] == "ok" for r in store.rows.values()), [r["reason"] for r in store.rows.values()]
    assert len(store.rows) == len(tasks)
    return seconds


def _work_seconds(tasks, plugin_paths) -> float:
    from pmbench.runner.worker import run_task

    t0 = time.perf_counter()
    for t in tasks:
        assert run_task(t, plugin_paths)["row"]["status"] == "ok"
    return time.perf_counter() - t0


def _noop(x):
    return x


def _client_seconds_per_row(row, out, count: int = 50) -> float:
    store = ResultStore(out, fresh=True, profiles=False)
    t0 = time.perf_counter()
    for n in range(count):
        store.add(dict(row, n=n))
    return (time.perf_counter() - t0) / count


def test_scheduling_overhead_per_task(benchmark, tmp_path):
    from pmbench.cluster import dask_executor
    from pmbench.runner.worker import run_task

    registry = pmbench.load_registry([str(TEST_SOLVERS)])
    count, rounds = (TASKS, ROUNDS) if not benchmark.disabled else (6, 1)
    tasks = _tasks(registry, count)
    work, pool, on_cluster, latency, noop, client = [], [], [], [], [], []
    row = run_task(tasks[0], registry.plugin_paths)["row"]
    with dask_executor(workers=WORKERS) as executor:
        _matrix_seconds(tasks, registry, tmp_path / "warm", executor)  # warm-up: registry, numba, the plugin copy
        _matrix_seconds(tasks, registry, tmp_path / "warm-pool")

        def one_round():
            i = len(pool)
            work.append(_work_seconds(tasks, registry.plugin_paths))
            pool.append(_matrix_seconds(tasks, registry, tmp_path / f"pool{i}"))
            on_cluster.append(_matrix_seconds(tasks, registry, tmp_path / f"cluster{i}", executor))
            latency.append(_matrix_seconds(_tasks(registry, 1, 200 + i), registry, tmp_path / f"one{i}", executor))
            t0 = time.perf_counter()
            executor.client.submit(_noop, i, pure=False).result()
            noop.append(time.perf_counter() - t0)
            client.append(_client_seconds_per_row(row, tmp_path / f"rows{i}"))

        benchmark.pedantic(one_round, rounds=rounds, iterations=1, warmup_rounds=0)
    w, p, c = (statistics.median(v) / count for v in (work, pool, on_cluster))
    extra = (c - p) * WORKERS
    per_row = statistics.median(client)
    benchmark.extra_info.update(
        tasks=count, workers=WORKERS, rounds=rounds, work_s_per_task=w, pool_s_per_task=p, cluster_s_per_task=c,
        cluster_extra_s_per_task=extra, latency_s=statistics.median(latency),
        noop_roundtrip_s=statistics.median(noop), client_s_per_row=per_row,
        run_length_for_90pct_s=9 * max(extra, 0.0), workers_per_run_second=1.0 / per_row,
    )
