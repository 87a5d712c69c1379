"""The run matrix on a Dask cluster (pmbench.cluster), on loopback only: a
scheduler and two single-threaded workers started as separate processes on
127.0.0.1 (one set for the module, a second for the test that kills its
scheduler).

What is asserted, and why it must hold:

* the same errors as the local pool, to 1e-12 relative: the same code runs
  the same solves on the same machine, only in other processes, so the
  numbers are identical (the bound leaves room for nothing but the CSV's
  printed digits);
* a worker killed mid-task loses no row: the scheduler here allows one
  failure per task (``allowed-failures`` = 1), a single kill is within it, so
  the killed task runs again and every row is ok;
* a solver that kills its worker every time dies allowed-failures + 1 = 2
  times, then its rows fail "worker lost";
* plugin folders reach the workers without a shared path: the workers load
  the copy the client shipped (not the client's folder);
* a solver whose plugin cannot load on the workers fails its rows in one
  sentence and the CLI closes with a line naming it;
* time limits: a cooperative run over its limit is a failed row; one that
  ignores it is stopped by restarting its worker (grace shortened to 1 s);
* a scheduler that goes away ends the run with exit 1 and one line, the
  finished rows saved, and the same command with the same --out runs exactly
  the missing rows.

No timing is asserted here (the scheduling overhead is in
benchmarks/bench_cluster.py).
"""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

from conftest import ROOT, TEST_SOLVERS, run_cli

distributed = pytest.importorskip("distributed")  # in the test extra: CI runs these

START = 60.0  # seconds to wait for a process of the cluster to come up
TASK_SECONDS = 0.6  # the sleeper's run length in the fault tests (its warm-up sleeps as long)


def _env(**extra):
    env = {k: v for k, v in os.environ.items() if k != "PMBENCH_PLUGINS"}
    env.update(DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="1", **extra)
    return env


class LoopbackCluster:
    """``dask scheduler`` and ``dask worker`` processes on 127.0.0.1, each in
    its own process group (stopped with it), the workers in another folder
    than the client's."""

    def __init__(self, where: Path, workers: int = 2):
        self.where = where
        where.mkdir(parents=True, exist_ok=True)
        self.procs: list[subprocess.Popen] = []
        self.client = None
        try:
            self._start(workers)
        except BaseException:
            self.stop()
            raise

    def _start(self, workers: int) -> None:
        info = self.where / "scheduler.json"
        info.unlink(missing_ok=True)
        loopback = ["--host", "127.0.0.1", "--no-dashboard", "--dashboard-address", "127.0.0.1:0"]
        self._spawn("scheduler", [sys.executable, "-m", "distributed.cli.dask_scheduler", *loopback, "--port", "0",
                                  "--scheduler-file", str(info)])
        deadline = time.monotonic() + START
        while not (info.exists() and info.stat().st_size):
            assert time.monotonic() < deadline, (self.where / "scheduler.log").read_text()[-2000:]
            time.sleep(0.1)
        time.sleep(0.2)
        self.address = json.loads(info.read_text())["address"]
        for i in range(workers):
            self._spawn(f"worker{i}", [sys.executable, "-m", "distributed.cli.dask_worker", self.address, *loopback,
                                       "--nworkers", "1", "--nthreads", "1",
                                       "--local-directory", str(self.where / f"w{i}")])
        self.client = distributed.Client(self.address, timeout=START, set_as_default=False)
        self.wait_for_workers(workers)

    def _spawn(self, name, cmd):
        log = open(self.where / f"{name}.log", "w")
        self.procs.append(subprocess.Popen(cmd, cwd=self.where, env=_env(), stdout=log, stderr=log,
                                           start_new_session=True))
        log.close()

    def wait_for_workers(self, n: int = 2) -> None:
        self.client.wait_for_workers(n, timeout=START)

    def kill_scheduler(self) -> None:
        self.client.close(timeout=5)  # (this test's own client would only log its reconnect attempts)
        os.killpg(self.procs[0].pid, signal.SIGKILL)
        self.procs[0].wait(timeout=10)

    def stop(self) -> None:
        try:
            if self.client is not None:
                self.client.close(timeout=5)
        except Exception:
            pass
        for p in reversed(self.procs):
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                continue
        for p in self.procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=10)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = LoopbackCluster(tmp_path_factory.mktemp("dask"))
    try:
        yield c
    finally:
        c.stop()


@pytest.fixture
def loopback(cluster):
    """The module's cluster with both workers up (a test before may have restarted one)."""
    cluster.wait_for_workers(2)
    return cluster


def _results(out: Path) -> pd.DataFrame:
    return pd.read_csv(out / "results.csv", keep_default_na=False, na_values=["", "nan", "NaN"])


def _key(frame):
    return frame.assign(variant=frame["variant"].fillna("").astype(str), params=frame["params"].fillna("").astype(str)) \
        .set_index(["case", "solver", "variant", "n", "params"]).sort_index()


def _popen_cli(*args, env=None):
    return subprocess.Popen([sys.executable, "-m", "pmbench.cli", *map(str, args)], cwd=ROOT, env=_env(**(env or {})),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


# --- results -------------------------------------------------------------------------
def test_a_cluster_run_gives_the_local_runs_errors(loopback, tmp_path):
    cases = ["sod", "dam-break-wet", "burgers-sine-nwave"]
    common = ["--n", "60", "--no-report", "--quiet", "--no-gate"]
    on_cluster = run_cli("run", *cases, *common, "--scheduler", loopback.address, "--out", tmp_path / "A",
                         env=_env(), timeout=300)
    assert on_cluster.returncode == 0, on_cluster.stderr[-3000:]
    local = run_cli("run", *cases, *common, "--jobs", "2", "--out", tmp_path / "B", env=_env(), timeout=300)
    assert local.returncode == 0, local.stderr[-3000:]
    a, b = _key(_results(tmp_path / "A")), _key(_results(tmp_path / "B"))
    assert len(a) > 10 and sorted(a.index) == sorted(b.index)
    assert set(a["host"]) == {socket.gethostname()}
    limit = a["timed_out"].astype(str).str.lower().eq("true") | b["timed_out"].astype(str).str.lower().eq("true")
    assert (a["status"][~limit] == b["status"][~limit]).all()  # a time-limit failure under load aside
    both = (a["status"] == "ok") & (b["status"] == "ok")
    assert both.sum() > 8
    l1 = [c for c in a.columns if c.startswith("l1_")]
    for col in l1:
        x, y = a.loc[both, col].astype(float), b.loc[both, col].astype(float)
        for key in x.index:
            if math.isfinite(x[key]) or math.isfinite(y[key]):
                assert x[key] == pytest.approx(y[key], rel=1e-12, abs=0), (key, col)


def test_a_scaling_study_runs_on_one_worker_and_the_client_writes_it(loopback, tmp_path):
    """pmbench scaling --scheduler: the whole study in one worker process (a
    shipped plugin's solver, so it ran there), its rows in the client's
    scaling.csv; the sleeper's wall time is its sleep, so the fitted exponent
    of total time against n is 0 within the timer's noise."""
    proc = run_cli("scaling", "sod", "--solver", "sleeper", "--n", "40", "80", "160", "--plugins", TEST_SOLVERS,
                   "--scheduler", loopback.address, "--out", tmp_path, "--no-report", "--quiet", env=_env(), timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    frame = pd.read_csv(tmp_path / "scaling.csv")
    assert sorted(frame["n"]) == [40, 80, 160] and set(frame["status"]) == {"ok"}
    assert set(frame["host"]) == {socket.gethostname()}  # the host that measured it (loopback: this one)
    assert abs(frame["exponent"].iloc[0]) < 0.3  # a fixed sleep: no growth with n
    assert "wall time ~ n^" in proc.stdout + proc.stderr


def test_the_workers_load_the_plugin_folder_the_client_shipped(loopback, tmp_path):
    proc = run_cli("run", "sod", "--solver", "sleeper", "--param", "seconds=0.05", "--n", "40", "--plugins",
                   TEST_SOLVERS, "--scheduler", loopback.address, "--out", tmp_path, "--no-report", "--quiet",
                   env=_env(), timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    frame = _results(tmp_path)
    assert list(frame["status"]) == ["ok"], frame[["status", "reason"]]

    def where():
        from pmbench import cluster_worker
        from pmbench.runner import worker

        return [f for fs in cluster_worker._LOCAL_FOLDERS.values() for f in fs], sorted(worker._REGISTRY.solvers)

    for folders, solvers in loopback.client.run(where).values():
        mine = [Path(f) for f in folders if Path(f).name == TEST_SOLVERS.name]
        assert mine and TEST_SOLVERS.resolve() not in [f.resolve() for f in mine]  # the worker's copy, not the client's
        assert "sleeper" in solvers


def test_a_shipped_folder_loads_without_the_original(tmp_path):
    from pmbench.cluster import pack
    from pmbench.cluster_worker import unpack
    from pmbench.registry import load_registry

    original = tmp_path / "mine"
    original.mkdir()
    (original / "my_plugin.py").write_text((TEST_SOLVERS / "harness_test_solvers.py").read_text())
    (original / "__pycache__").mkdir()
    (original / "__pycache__" / "junk.pyc").write_bytes(b"x")
    name, is_file, files = pack(original)
    assert [f[0] for f in files] == ["my_plugin.py"]
    for f in original.rglob("*"):
        if f.is_file():
            f.unlink()
    local = unpack(name, is_file, files, root=tmp_path / "worker")
    assert unpack(name, is_file, files, root=tmp_path / "worker") == local  # written once, found again
    assert "sleeper" in load_registry([local]).solvers
    with pytest.raises(ValueError, match="unsafe"):
        unpack("x", False, [("../evil.py", b"", 0.0)], root=tmp_path / "worker")


def test_a_solver_whose_plugin_cannot_load_on_the_workers_fails_in_one_sentence(loopback, tmp_path):
    dep = tmp_path / "client_only"
    dep.mkdir()
    (dep / "pmbench_client_only_dep.py").write_text("FACTOR = 1\n")
    plugin = tmp_path / "plug"
    plugin.mkdir()
    source = (TEST_SOLVERS / "harness_test_solvers.py").read_text()
    source = source.replace('name = "sleeper"', 'name = "picky-sleeper"')
    (plugin / "picky.py").write_text("import pmbench_client_only_dep  # installed for the client only\n" + source)
    proc = run_cli("run", "sod", "--solver", "picky-sleeper", "--n", "40", "--plugins", plugin, "--scheduler",
                   loopback.address, "--out", tmp_path / "out", "--no-report", "--quiet", "--no-gate",
                   env=_env(PYTHONPATH=str(dep)), timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    frame = _results(tmp_path / "out")
    assert list(frame["status"]) == ["failed"]
    reason = frame["reason"][0]
    assert reason.startswith("solver picky-sleeper is not available in the worker process on")
    assert "pmbench_client_only_dep" in reason and "\n" not in reason
    last = proc.stderr.strip().splitlines()[-1]
    assert "picky-sleeper did not load on the Dask workers" in last and "pmbench_client_only_dep" in last, last


# --- faults ------------------------------------------------------------------------------
def test_a_worker_killed_mid_task_loses_no_row(loopback, tmp_path):
    """SIGKILL one worker process while it runs a task: that task runs again elsewhere."""
    from pmbench.cluster_worker import START_TOPIC

    started = []
    loopback.client.subscribe_topic(START_TOPIC, lambda event: started.append(event[1]))
    pids = loopback.client.run(os.getpid)
    proc = _popen_cli("run", "sod", "burgers-sine-nwave", "--solver", "sleeper", "--param",
                      f"seconds={TASK_SECONDS}", "--n", "40", "60", "80", "--plugins", TEST_SOLVERS, "--scheduler",
                      loopback.address, "--out", tmp_path, "--no-report", "--quiet")
    try:
        deadline = time.monotonic() + 120
        while not started:
            assert time.monotonic() < deadline and proc.poll() is None, proc.communicate()[1][-3000:]
            time.sleep(0.05)
        time.sleep(TASK_SECONDS / 2)  # mid-task: the warm-up alone sleeps TASK_SECONDS
        victim = started[0]["worker"]
        os.kill(pids[victim], signal.SIGKILL)
        _, err = proc.communicate(timeout=240)
    finally:
        loopback.client.unsubscribe_topic(START_TOPIC)
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err[-3000:]
    frame = _results(tmp_path)
    assert len(frame) == 6
    assert (frame["status"] == "ok").all(), frame[["case", "n", "status", "reason"]]
    assert victim not in loopback.client.nthreads()  # the victim really died (its nanny started a new one)


def test_a_solver_that_kills_its_worker_every_time_fails_worker_lost(loopback, tmp_path):
    plugin = tmp_path / "plug"
    plugin.mkdir()
    (plugin / "killer.py").write_text('''
import os, signal
import numpy as np
import pmbench

class Killer(pmbench.Solver):
    name = "worker-killer"
    family = "test"
    equations = ("euler",)
    parameters = {}

    def solve(self, case, n):
        if n > 32:  # the warm-up passes
            os.kill(os.getpid(), signal.SIGKILL)
        x = np.linspace(*case.domain.x, n)
        return pmbench.Result(t=case.run.t_end, x=x, fields=pmbench.exact(case, x))

@pmbench.hookimpl
def pmbench_register_solvers(register):
    register(Killer())
''')
    proc = run_cli("run", "sod", "--solver", "worker-killer", "--n", "40", "--plugins", plugin, "--scheduler",
                   loopback.address, "--out", tmp_path / "out", "--no-report", "--quiet", "--no-gate",
                   env=_env(), timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    frame = _results(tmp_path / "out")
    assert list(frame["status"]) == ["failed"]
    assert frame["reason"][0].startswith("worker lost: the worker running this task died 2 times"), frame["reason"][0]


def test_time_limits_hold_on_the_cluster(loopback, tmp_path):
    """A cooperative run over its limit fails by itself; one that never checks
    the time is stopped by restarting its worker (grace 1 s instead of 10 s)."""
    from pmbench.cluster import DaskExecutor
    from pmbench.registry import load_registry
    from pmbench.runner import plan, run_matrix
    from pmbench.store import ResultStore

    registry = load_registry([str(TEST_SOLVERS)])
    tasks = plan(registry, [registry.case("burgers-sine-nwave")], ["sleeper", "stubborn"], [40], {"seconds": 30},
                 timeout=1.5)
    store = ResultStore(tmp_path)
    executor = DaskExecutor(loopback.client, grace=1.0, poll=0.2)
    try:
        run_matrix(tasks, store, registry, executor=executor)
    finally:
        executor.shutdown()
    rows = {r["solver"]: r for r in store.rows.values()}
    assert sorted(rows) == ["sleeper", "stubborn"] and all(r["status"] == "failed" for r in rows.values())
    assert rows["sleeper"]["reason"].startswith("time limit of 1.5 s exceeded")
    stubborn = rows["stubborn"]["reason"]
    assert stubborn.startswith("time limit of 1.5 s exceeded (the run did not stop by itself; its worker on "), stubborn
    assert "was restarted" in stubborn, stubborn
    assert rows["stubborn"]["timed_out"] and rows["stubborn"]["host"] == socket.gethostname()


def test_a_lost_scheduler_ends_the_run_and_the_same_command_resumes(tmp_path):
    c = LoopbackCluster(tmp_path / "cluster", workers=1)
    out, log = tmp_path / "out", tmp_path / "ran.txt"
    args = ["run", "sod", "burgers-sine-nwave", "--solver", "sleeper", "--param", f"seconds={TASK_SECONDS}",
            "--param", f"log={log}", "--n", "40", "50", "60", "--plugins", TEST_SOLVERS, "--out", out,
            "--no-report", "--quiet"]
    try:
        proc = _popen_cli(*args, "--scheduler", c.address)
        rows = out / "results.csv.log"
        deadline = time.monotonic() + 120
        while not (rows.exists() and rows.read_text().count("\n") >= 2):
            assert time.monotonic() < deadline and proc.poll() is None, proc.communicate()[1][-3000:]
            time.sleep(0.05)
        c.kill_scheduler()
        _, err = proc.communicate(timeout=120)
    finally:
        c.stop()
    assert proc.returncode == 1, err[-3000:]
    last = err.strip().splitlines()[-1]
    assert last.startswith("pmbench: lost the Dask scheduler at") and "--out" in last, err[-3000:]
    saved = _results(out)
    assert 2 <= len(saved) < 6 and (saved["status"] == "ok").all()
    ran_before = log.read_text().count("\n")
    again = run_cli(*args, "--jobs", "2", env=_env(), timeout=300)  # the same --out, here on the local pool
    assert again.returncode == 0, again.stderr[-3000:]
    assert len(_results(out)) == 6
    assert log.read_text().count("\n") - ran_before == 6 - len(saved)  # exactly the missing rows ran


def test_without_distributed_the_dask_executor_is_one_sentence(tmp_path):
    code = ("import sys; sys.modules['distributed'] = None; from pmbench.cli import main; "
            f"sys.exit(main(['run', 'sod', '--n', '20', '--executor', 'dask', '--out', {str(tmp_path)!r}]))")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip() == "pmbench: --executor dask needs the dask extra: pip install 'pmbench[dask]'"
    assert not (tmp_path / "results.csv").exists()


def test_no_scheduler_at_the_address_is_one_sentence_and_exit_1(tmp_path):
    with socket.socket() as s:  # a port that nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = run_cli("run", "sod", "--n", "20", "--scheduler", f"tcp://127.0.0.1:{port}", "--out", tmp_path,
                   "--no-report", env=_env(DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT="2s"), timeout=120)
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"pmbench: cannot reach a Dask scheduler at tcp://127.0.0.1:{port}")
