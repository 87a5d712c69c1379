"""Hostile runs (issue #21): nothing a user or a plugin does becomes a
traceback, a hang, an orphan process or lost rows.

* Two ``pmbench run`` commands writing into one ``--out`` at once keep every
  row of both (the row log under ``flock``).
* A solver that kills its worker (``os._exit``, a segfault) or misbehaves
  (``SystemExit(0)``, ``KeyboardInterrupt``, a non-text reason, no particles,
  unsorted positions, malformed records, a raising reconstructor, a Result
  that makes pmbench's own code fail) costs its own rows only, each failed
  with a reason naming the problem; the healthy rows beside it are ok.
* Killing the main process (SIGKILL) leaves no worker behind; SIGTERM and
  SIGINT stop the run with exit code 130 and keep the finished rows.
* Limits hold: bad ``--timeout``/``--memory``/``--jobs`` and bad parameter
  values exit 2 with a sentence; a solver allocating without bound becomes
  "ran out of memory" (the pool's RSS limit, not the kernel's OOM killer);
  the warm-up run is under the time limit; ``--retry-timeouts`` reruns rows
  that failed on their time limit.

The solvers are in ``tests/fixtures/solvers/`` (``hostile_test_solvers.py``
and ``harness_test_solvers.py``). Bounds on elapsed time are the pool's own
(a task is killed at its timeout + ``GRACE``) plus a start-up allowance, so
a loaded machine does not make them flaky.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT, TEST_SOLVERS, run_cli
from pmbench.runner.pool import GRACE
from pmbench.store import read_csv, read_results

STARTUP_S = 30.0  # interpreter, registry and numba cache loading, verdicts: generous under load


def _cli(*args) -> list[str]:
    return [sys.executable, "-m", "pmbench.cli", *map(str, args)]


@pytest.fixture(scope="module", autouse=True)
def slow_runs(tmp_path_factory):
    """Commands that end only by a limit, started with this module so that
    they run beside its other tests: slow-warmup (30 s in its warm-up run)
    under --timeout 1, calling check_time ("true") or not ("false"), and hog
    under --memory 500 --timeout 60. ``{label: (process, out folder)}``."""
    base = tmp_path_factory.mktemp("slow")
    plugins = str(TEST_SOLVERS)
    commands = {
        cooperative: ("run", "burgers-shock", "--solver", "slow-warmup", "--plugins", plugins, "--n", "40",
                      "--param", "seconds=30", "--param", f"cooperative={cooperative}", "--timeout", "1")
        for cooperative in ("true", "false")
    }
    commands["hog"] = ("run", "burgers-shock", "--solver", "hog", "--plugins", plugins, "--n", "40",
                       "--memory", "500", "--timeout", "60")
    runs = {label: (subprocess.Popen(_cli(*args, "--out", base / label, "--no-report", "--no-gate", "--quiet",
                                          "--jobs", "1"),
                                     cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True),
                    base / label)
            for label, args in commands.items()}
    yield runs
    for proc, _ in runs.values():
        if proc.poll() is None:
            proc.kill()
        proc.communicate(timeout=30)


def _finished_row(run, timeout: float):
    """The one row of a background run, after checking it ended cleanly."""
    proc, out = run
    _, err = proc.communicate(timeout=timeout)
    assert proc.returncode == 0 and "Traceback" not in err, err
    frame = read_csv(out / "results.csv")
    assert len(frame) == 1
    return frame.iloc[0]


def _sentence(stderr: str, *words) -> str:
    """The one line of stderr that holds every word (and no traceback anywhere)."""
    assert "Traceback" not in stderr, stderr
    lines = [ln for ln in stderr.splitlines() if all(w in ln for w in words)]
    assert len(lines) == 1, stderr
    return lines[0]


# --- 2. concurrent writers ----------------------------------------------------------------

def test_two_runs_into_one_directory_lose_no_row(test_solvers_path, tmp_path):
    """Two commands with disjoint resolutions write one --out at once, three
    times over: every row of every command is in results.csv afterwards.
    Each command's runs take about 2 s (10 runs of 0.2 s), longer than the
    spread of the two start-ups, so their writes overlap."""
    out = tmp_path / "out"
    cases = ("sod", "burgers-shock")
    expected = set()
    for rep in range(3):
        lists = [[40 + 20 * rep + k for k in range(5)], [50 + 20 * rep + k for k in range(5)]]
        procs = [subprocess.Popen(_cli("run", *cases, "--solver", "sleeper", "--plugins", test_solvers_path,
                                       "--n", *ns, "--param", "seconds=0.2", "--out", out, "--no-report", "--quiet",
                                       "--jobs", "1"),
                                  cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                 for ns in lists]
        outs = [p.communicate(timeout=300) for p in procs]
        for p, (_, err) in zip(procs, outs):
            assert p.returncode == 0 and "Traceback" not in err, err
        expected |= {(c, n) for c in cases for ns in lists for n in ns}
        frame = read_csv(out / "results.csv")
        assert set(zip(frame["case"], frame["n"].astype(int))) == expected, f"repetition {rep}"
        assert len(frame) == len(expected) == 20 * (rep + 1)
        assert set(frame["status"]) == {"ok"}


# --- 3. crashing and misbehaving solvers -------------------------------------------------------

MISBEHAVING = {  # solver: what the reason of each of its rows says
    "exits": "the worker process died while running this task (it exited with code 1",
    "segfaults": "the worker process died while running this task (it was killed by signal SIGSEGV",
    "system-exit": "system-exit called sys.exit(0)",
    "interrupts": "interrupts raised KeyboardInterrupt",
    "bad-reason": "(a non-text reason from bad-reason) 12345",
    "empty": "empty's result has no particles or cells",
    "unsorted": "unsorted's positions are not sorted",
    "bad-steps": "bad-steps's result has malformed steps",
    "bad-reconstructor": "bad-reconstructor's result is malformed: its reconstruction failed (ZeroDivisionError",
    "failed-bad-events": "gave up at t = 0",  # its own reason: the malformed records are dropped
    "exploding-result": "pmbench failed on this task's result (RuntimeError: particle_steps exploded)",
}
HEALTHY = ("sleeper", "exact-plus-bump")


def test_a_crashing_or_misbehaving_solver_costs_only_its_own_rows(test_solvers_path, tmp_path):
    """Eleven misbehaving solvers and twelve healthy tasks in one run with two
    workers: 78 rows, the healthy ones ok, each other failed with its reason;
    exit code 1 (the gate: unexpected failures), no traceback."""
    ns = [40, 41, 42, 43, 44, 45]
    solvers = [a for s in (*MISBEHAVING, *HEALTHY) for a in ("--solver", s)]
    proc = run_cli("run", "burgers-shock", *solvers, "--plugins", test_solvers_path, "--n", *ns,
                   "--param", "seconds=0.01", "--out", tmp_path, "--no-report", "--quiet", "--jobs", "2",
                   timeout=600)
    assert proc.returncode == 1, proc.stderr  # the gate fails: they are unexpected failures
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout, proc.stderr
    frame = read_csv(tmp_path / "results.csv")
    assert len(frame) == 6 * (len(MISBEHAVING) + len(HEALTHY))
    for solver in HEALTHY:
        rows = frame[frame["solver"] == solver]
        assert sorted(rows["n"]) == ns and set(rows["status"]) == {"ok"}, rows[["n", "status", "reason"]]
    for solver, reason in MISBEHAVING.items():
        rows = frame[frame["solver"] == solver]
        assert sorted(rows["n"]) == ns and set(rows["status"]) == {"failed"}, solver
        assert rows["reason"].str.contains(reason, regex=False).all(), (solver, rows["reason"].tolist())


# --- 4. no orphans -----------------------------------------------------------------

def _children(pid: int) -> list[int]:
    """The live child processes of pid (from /proc/*/stat: pid (comm) state ppid ...)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[1]) == pid and fields[0] != "Z":
            out.append(int(stat.parent.name))
    return out


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return False


def _wait_for(condition, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("signum", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT], ids=lambda s: s.name)
def test_stopping_the_main_process_leaves_no_worker(test_solvers_path, tmp_path, signum):
    """A run with two busy workers (its own session) is sent the signal: no
    worker survives it by more than a few seconds; after SIGTERM or SIGINT
    the exit code is 130 and the rows finished before the signal are kept."""
    out = tmp_path / "out"
    if signum == signal.SIGKILL:  # stubborn sleeps an hour without looking at the clock
        args = ("--solver", "stubborn", "--n", "40", "41", "42")
    else:
        args = ("--solver", "sleeper", "--n", *range(40, 56), "--param", "seconds=0.5")
    proc = subprocess.Popen(_cli("run", "burgers-shock", *args, "--plugins", test_solvers_path, "--out", out,
                                 "--no-report", "--quiet", "--jobs", "2"),
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    workers = []
    try:
        workers = _wait_for(lambda: (lambda c: c if len(c) >= 2 else None)(_children(proc.pid)), 120, "two workers")
        if signum == signal.SIGKILL:
            time.sleep(1.0)  # past the warm-up: inside the hour-long solve
            before = 0
        else:
            before = _wait_for(lambda: len(read_results(out / "results.csv")) >= 2 and
                               len(read_results(out / "results.csv")), 120, "two finished rows")
        os.kill(proc.pid, signum)
        _, err = proc.communicate(timeout=60)
        _wait_for(lambda: not any(_alive(w) for w in workers), 5.0, f"the workers {workers} to end")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
        for w in workers:
            if _alive(w):
                os.kill(w, signal.SIGKILL)
    if signum == signal.SIGKILL:
        assert proc.returncode == -signal.SIGKILL
        return
    assert proc.returncode == 130, err
    _sentence(err, "interrupted; finished rows are kept")
    kept = read_csv(out / "results.csv")
    assert len(kept) >= before and set(kept["status"]) == {"ok"}


# --- 5. limits ------------------------------------------------------------------------

@pytest.mark.parametrize("flag,value", [("--timeout", "nan"), ("--timeout", "-1"), ("--timeout", "inf"),
                                        ("--timeout", "0"), ("--memory", "nan"), ("--memory", "10"),
                                        ("--jobs", "0"), ("--jobs", "1e3")])
def test_bad_limits_exit_2_with_a_sentence(tmp_path, capsys, flag, value):
    """The CLI's parser (in this process: it refuses before anything is loaded)."""
    from pmbench.cli import main

    with pytest.raises(SystemExit) as info:
        main(["run", "sod", f"{flag}={value}", "--out", str(tmp_path), "--no-report"])
    assert info.value.code == 2
    _sentence(capsys.readouterr().err, "error: argument", flag, repr(value))  # argparse puts its usage above it
    assert not (tmp_path / "results.csv").exists()


def test_a_bad_parameter_value_exits_2_before_anything_runs(test_solvers_path, tmp_path):
    proc = run_cli("run", "burgers-shock", "--solver", "slow-warmup", "--plugins", test_solvers_path,
                   "--param", "seconds=-1", "--out", tmp_path, "--no-report", timeout=120)
    assert proc.returncode == 2
    assert _sentence(proc.stderr, "seconds") == "pmbench: --param seconds must be a positive number, got -1.0"
    assert not (tmp_path / "results.csv").exists()


def test_fv_reference_refuses_a_bad_time_step_before_running(tmp_path):
    proc = run_cli("run", "burgers-shock", "--solver", "fv-reference", "--n", "20", "--param", "cfl=0",
                   "--param", "dt=-1", "--out", tmp_path, "--no-report", "--no-gate", "--quiet", "--jobs", "1",
                   timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr


def test_a_solver_without_memory_bound_becomes_a_failed_row(slow_runs):
    """hog appends 100 MB arrays; with --memory 500 the pool stops its worker
    and records "ran out of memory" (its RSS limit, not the kernel's OOM
    killer, which would show as SIGKILL, and not its 60 s time limit)."""
    row = _finished_row(slow_runs["hog"], 60 + GRACE + STARTUP_S)
    assert row["status"] == "failed"
    assert row["reason"].startswith("ran out of memory (the worker exceeded the limit of 500 MB"), row["reason"]


def test_the_warm_up_run_is_under_the_time_limit(slow_runs):
    """slow-warmup sleeps 30 s in its warm-up run (n <= 32) under --timeout 1:
    when it calls check_time it fails at the limit "during the warm-up run";
    when it does not, the pool kills its worker at timeout + GRACE (the
    reason says after how long)."""
    coop = _finished_row(slow_runs["true"], 1 + GRACE + STARTUP_S)
    assert coop["status"] == "failed" and coop["reason"].startswith("time limit of 1 s exceeded")
    assert "during the warm-up run at n = 32" in coop["reason"]
    assert coop["wall_s"] < 1 + GRACE
    stuck = _finished_row(slow_runs["false"], 1 + GRACE + STARTUP_S)
    assert stuck["status"] == "failed"
    prefix = "time limit of 1 s exceeded (the run did not stop by itself and its worker was killed after "
    assert stuck["reason"].startswith(prefix), stuck["reason"]
    killed_after = float(stuck["reason"][len(prefix):].split()[0])
    assert 1 + GRACE <= killed_after + 0.5 < 1 + GRACE + 5  # at the limit plus the grace, not the 30 s sleep


def test_retry_timeouts_reruns_the_rows_that_ran_out_of_time(test_solvers_path, tmp_path):
    """sleeper takes 1.5 s a run (warm-up included): under --timeout 0.5 it
    fails on the limit; a re-run reuses that row, unless --retry-timeouts
    (with --timeout 10): ok."""
    args = ["run", "burgers-shock", "--solver", "sleeper", "--plugins", test_solvers_path, "--n", "40",
            "--param", "seconds=1.5", "--out", tmp_path, "--no-report", "--no-gate", "--quiet", "--jobs", "1"]
    first = run_cli(*args, "--timeout", "0.5", timeout=120)
    assert first.returncode == 0, first.stderr
    row = read_csv(tmp_path / "results.csv").iloc[0]
    assert row["status"] == "failed" and row["reason"].startswith("time limit of 0.5 s exceeded")
    again = run_cli(*args, "--timeout", "10", timeout=120)
    assert again.returncode == 0 and read_csv(tmp_path / "results.csv").iloc[0]["status"] == "failed"
    retried = run_cli(*args, "--timeout", "10", "--retry-timeouts", timeout=120)
    assert retried.returncode == 0, retried.stderr
    frame = read_csv(tmp_path / "results.csv")
    assert len(frame) == 1 and frame.iloc[0]["status"] == "ok"
