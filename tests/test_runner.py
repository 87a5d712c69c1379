"""Failures are results: a solver that raises, returns NaN, or runs over its
time limit gives a failed row, and the rest of the matrix completes; a killed
run leaves a readable results.csv and the re-run completes the rest."""

import os
import signal
import subprocess
import sys
import time

import pmbench
from conftest import ROOT, run_cli
from pmbench.runner import plan, run_matrix
from pmbench.store import ResultStore, read_csv, read_results


def test_raise_and_nan_are_failed_results(test_solvers_path):
    res = pmbench.solve("sod", "raiser", 50, plugin_paths=[test_solvers_path])
    assert res.status == "failed"
    assert "ZeroDivisionError" in res.reason and "deliberate failure" in res.reason
    res = pmbench.solve("sod", "nan-maker", 50, plugin_paths=[test_solvers_path])
    assert res.status == "failed" and res.reason.startswith("non-finite values in rho")
    assert res.steps == 3


def test_cooperative_time_limit(test_solvers_path, tmp_path):
    log = tmp_path / "finished.log"  # the sleeper writes here only when a run completes
    res = pmbench.solve("sod", "sleeper", 50, seconds=5.0, log=str(log), timeout=0.3, warmup=False,
                        plugin_paths=[test_solvers_path])
    assert res.status == "failed" and "time limit of 0.3 s exceeded" in res.reason
    assert not log.exists()


def test_matrix_completes_around_failures(test_solvers_path, tmp_path):
    cases = [pmbench.load_case("sod"), pmbench.load_case("burgers-shock")]
    registry = pmbench.load_registry([test_solvers_path])
    tasks = plan(registry, cases, ["raiser", "nan-maker", "sleeper"], [40, 60], {"seconds": 0.01})
    store = ResultStore(tmp_path)
    run_matrix(tasks, store, registry, jobs=2)
    store.flush()
    frame = read_csv(tmp_path / "results.csv")
    assert len(frame) == 12
    by = frame.groupby("solver")["status"].agg(lambda s: set(s))
    assert by["raiser"] == {"failed"} and by["nan-maker"] == {"failed"} and by["sleeper"] == {"ok"}
    ok = frame[frame.solver == "sleeper"]
    assert (ok["l1_u"].dropna() < 1e-1).all()  # interpolated exact solutions
    assert (frame.loc[frame.solver == "raiser", "reason"].str.contains("ZeroDivisionError")).all()


def test_a_run_that_ignores_its_limit_is_killed(test_solvers_path, tmp_path):
    case = pmbench.load_case("burgers-shock")
    registry = pmbench.load_registry([test_solvers_path])
    tasks = plan(registry, [case], ["stubborn", "sleeper"], [40], {"seconds": 0.01}, timeout=1.0)
    store = ResultStore(tmp_path)
    t0 = time.monotonic()
    run_matrix(tasks, store, registry, jobs=2)
    assert time.monotonic() - t0 < 60  # killed at the limit plus the grace, not after the hour it sleeps
    frame = store.frame()
    row = frame[frame.solver == "stubborn"].iloc[0]
    assert row.status == "failed" and "time limit of 1 s exceeded" in row.reason
    assert frame[frame.solver == "sleeper"].iloc[0].status == "ok"


def test_killing_the_run_leaves_a_readable_csv_and_the_rerun_completes(test_solvers_path, tmp_path):
    out = tmp_path / "out"
    log = tmp_path / "solved.log"
    ns = ["40", "41", "42", "43", "44", "45", "46", "47"]
    cmd = [sys.executable, "-m", "pmbench.cli", "run", "sod", "burgers-shock", "--solver", "sleeper",
           "--plugins", test_solvers_path, "--n", *ns, "--param", "seconds=0.4", "--param", f"log={log}",
           "--out", str(out), "--jobs", "2", "--no-report", "--quiet"]
    proc = subprocess.Popen(cmd, cwd=ROOT, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if len(read_results(out / "results.csv")) >= 3:
                break
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    # readable: the CSV is never half-written, and the row log since its last rewrite
    # holds only complete lines (a line cut by the kill is skipped)
    partial = read_results(out / "results.csv")
    assert 3 <= len(partial) < 16
    assert set(partial["status"]) == {"ok"}
    first = set(zip(partial["case"], partial["n"]))
    rerun = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    full = read_csv(out / "results.csv")
    assert len(full) == 16 and set(full["status"]) == {"ok"}
    # rows finished before the kill were reused, not solved again
    solved = [tuple(line.split()) for line in log.read_text().splitlines()]
    again = [(c, int(n)) for c, n in solved[len(solved) - (16 - len(first)):]]
    assert not (set(again) & first)
    assert len(solved) <= 16 + 2  # at most the two runs in flight at the kill are repeated


def test_rows_from_another_build_are_not_reused(test_solvers_path, tmp_path):
    """A results directory made by other code or on another machine (like the
    committed sample report) is run afresh, not mistaken for finished rows."""
    import json

    args = ["run", "sod", "--solver", "sleeper", "--plugins", test_solvers_path, "--n", "40", "--param", "seconds=0.01",
            "--out", tmp_path, "--no-report", "--quiet", "--jobs", "1"]
    assert run_cli(*args).returncode == 0
    first = read_csv(tmp_path / "results.csv")["wall_s"].tolist()
    again = run_cli(*args)
    assert again.returncode == 0 and "running afresh" not in again.stderr
    assert read_csv(tmp_path / "results.csv")["wall_s"].tolist() == first  # same build: reused
    meta = json.loads((tmp_path / "meta.json").read_text())
    meta["machine"] = "another machine"
    (tmp_path / "meta.json").write_text(json.dumps(meta))
    (tmp_path / "scaling.csv").write_text("case,solver,n\nsod,sph,10\n")
    other = run_cli(*args)
    assert other.returncode == 0 and "running afresh" in other.stderr
    assert read_csv(tmp_path / "results.csv")["wall_s"].tolist() != first
    assert not (tmp_path / "scaling.csv").exists()
