"""One timed run: ``solver.solve(case, n, **params)`` with every failure
turned into a ``failed`` :class:`~pmbench.result.Result`.

What becomes a failed result (the reason says which, with the time reached):
an exception (``SystemExit`` and, inside a worker process,
``KeyboardInterrupt`` included: a plugin cannot end the run), running out of
memory, the time limit, and a malformed result — not a Result, an unknown
status, a missing or mis-sized field, non-finite values or positions, no
particles, positions out of order, a final time short of ``t_end`` without a
reason, malformed records (``steps`` not a whole number, ``events`` or
``diagnostics`` not tables of numbers, a ``history`` without ``t``; cell
edges, volumes or masses of the wrong size) or a reconstruction that fails
on a probe grid. A failed result keeps its reason; records it got wrong are
dropped, so its row is still written.

Timing: the wall time of ``solve`` alone. A run shorter than
:data:`REPEAT_BELOW` seconds is repeated (up to :data:`MAX_REPEATS` times,
within :data:`REPEAT_BUDGET` seconds) and the minimum is kept, with the
spread ``(max - min)/min`` and the count; ``peak_mb`` is the growth of the
process's resident set during the first run (Linux: the high-water mark is
reset before it), which counts numpy and numba allocations alike.
"""

from __future__ import annotations

import math
import os
import time
import traceback
from typing import Any, Mapping

import numpy as np
import pandas as pd

from .. import runtime
from ..result import Result
from ..solver import warmup_n

REPEAT_BELOW = 0.05
MAX_REPEATS = 5
REPEAT_BUDGET = 0.25

# set by a worker process: there a KeyboardInterrupt can only come from a plugin
# (the worker ignores SIGINT; the main process stops the workers itself)
IN_WORKER = False


def failed(reason: str, t: float = float("nan"), steps: int = 0, **kw) -> Result:
    return Result(t=t, x=np.empty(0), fields={}, status="failed", reason=reason, steps=steps, **kw)


def _where(exc: BaseException) -> str:
    tb = traceback.extract_tb(exc.__traceback__)
    return f" ({os.path.basename(tb[-1].filename)}:{tb[-1].lineno})" if tb else ""


def _one_line(value: Any) -> str:
    text = value if isinstance(value, str) else repr(value)
    lines = text.strip().splitlines()
    return lines[0][:500] if lines else ""


def _real(v, finite: bool) -> bool:
    """A number a float holds (an int of 400 digits does not), finite if asked."""
    if not isinstance(v, (int, float, np.integer, np.floating)):
        return False
    try:
        return math.isfinite(float(v)) or not finite
    except OverflowError:
        return False


def _records_problem(res: Result) -> tuple[str, str] | None:
    """(attribute, what it must be) for the first malformed record of a Result, or None."""
    if isinstance(res.steps, bool) or not isinstance(res.steps, (int, np.integer)) or not 0 <= res.steps < 2**63:
        return "steps", "a whole number >= 0"
    if not isinstance(res.events, Mapping) or not all(_real(v, True) for v in res.events.values()):
        return "events", "a table of finite counts"
    if not isinstance(res.diagnostics, Mapping) or not all(_real(v, False) for v in res.diagnostics.values()):
        return "diagnostics", "a table of numbers"
    if res.history is not None and not (isinstance(res.history, pd.DataFrame) and "t" in res.history.columns):
        return "history", "a DataFrame with a column t"
    return None


def _drop_bad_records(res: Result) -> None:
    """Reset the records of a failed result that the row could not be written from."""
    defaults = {"steps": 0, "events": {}, "diagnostics": {}, "history": None}
    while (problem := _records_problem(res)) is not None:
        setattr(res, problem[0], defaults[problem[0]])


def _arrays_problem(case, res: Result, x: np.ndarray) -> str | None:
    """What is wrong with an ok result's cell edges, volumes, masses and
    reconstruction (called on a probe grid), or None."""
    sizes = {"cell_edges": x.size + 1, "volume": x.size, "mass": x.size}
    for attr, size in sizes.items():
        value = getattr(res, attr)
        if value is None:
            continue
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            return f"its {attr} are not numbers"
        if arr.shape != (size,) or not np.all(np.isfinite(arr)):
            return f"its {attr} must be {size} finite numbers, got shape {arr.shape}"
        if attr == "cell_edges" and np.any(np.diff(arr) <= 0):
            return "its cell_edges are not increasing"
    if res.reconstructor is not None and not callable(res.reconstructor):
        return "its reconstructor is not callable"
    probe = np.linspace(*case.domain.x, 7)
    try:
        rec = res.reconstruct(probe)
    except (Exception, SystemExit) as exc:  # a plugin's reconstructor: its bug is a failed row
        return f"its reconstruction failed ({type(exc).__name__}: {_one_line(str(exc))[:200]}{_where(exc)})"
    for f in case.fields:
        v = rec.get(f) if isinstance(rec, Mapping) else None
        if v is None or np.shape(v) != probe.shape or not np.all(np.isfinite(v)):
            return f"its reconstruction does not give {probe.size} finite values of {f} at {probe.size} points"
    return None


def check_result(case, res: Any, solver_name: str) -> Result:
    """The result as the harness accepts it, or a failed result saying what is wrong."""
    if not isinstance(res, Result):
        return failed(f"{solver_name}'s solve returned {type(res).__name__}, not a pmbench.Result")
    t = res.t if isinstance(res.t, (int, float)) and not isinstance(res.t, bool) else float("nan")
    if not isinstance(res.reason, str):
        res.reason = f"(a non-text reason from {solver_name}) {_one_line(res.reason)}"
    problem = _records_problem(res)
    if res.status != "ok":
        _drop_bad_records(res)
    if res.status not in ("ok", "failed"):
        return failed(f"{solver_name} returned the status {_one_line(res.status)!r} (expected 'ok' or 'failed')",
                      t=t, steps=res.steps)
    if res.status == "failed":
        res.reason = _one_line(res.reason) or f"{solver_name} failed (no reason given)"
        return res
    if problem is not None:
        return failed(f"{solver_name}'s result has malformed {problem[0]} (expected {problem[1]})", t=t)
    try:
        x = np.asarray(res.x, dtype=float)
        fields = {f: np.asarray(res.fields[f], dtype=float) for f in case.fields if f in res.fields}
    except (TypeError, ValueError) as exc:
        return failed(f"{solver_name}'s result does not hold arrays of numbers ({_one_line(exc)})", t=t, steps=res.steps)
    missing = [f for f in case.fields if f not in fields]
    if missing:
        return failed(f"the result lacks the field {missing[0]}", t=t, steps=res.steps, events=res.events)
    if x.ndim != 1 or x.size == 0:
        return failed(f"{solver_name}'s result has no particles or cells", t=t, steps=res.steps)
    for f, v in fields.items():
        if v.shape != x.shape:
            return failed(f"the field {f} has {v.size} values for {x.size} positions", t=t, steps=res.steps)
        if not np.all(np.isfinite(v)):
            return failed(f"non-finite values in {f} at t = {t:.6g}", t=t, steps=res.steps, events=res.events)
    if not np.all(np.isfinite(x)):
        return failed(f"non-finite particle positions at t = {t:.6g}", t=t, steps=res.steps)
    if x.size > 1 and np.any(np.diff(x) < 0):
        return failed(f"{solver_name}'s positions are not sorted (a Result lists particles from left to right)",
                      t=t, steps=res.steps)
    if not math.isfinite(t):
        return failed("the result has no finite final time", steps=res.steps)
    if abs(t - case.run.t_end) > 1e-9 * max(1.0, abs(case.run.t_end)):
        return failed(f"the result stopped at t = {t:.6g} before t_end = {case.run.t_end:g} without a reason",
                      t=t, steps=res.steps)
    extra = [f for f in res.fields if f not in fields]
    for f in extra:
        try:
            v = np.asarray(res.fields[f], dtype=float)
        except (TypeError, ValueError):
            v = None
        if v is None or v.shape != x.shape:
            return failed(f"{solver_name}'s extra field {str(f)[:40]!r} is not {x.size} numbers, one per position",
                          t=t, steps=res.steps)
    problem = _arrays_problem(case, res, x)
    if problem:
        return failed(f"{solver_name}'s result is malformed: {problem}", t=t, steps=res.steps)
    return res


def _call(case, solver, n: int, params: dict) -> Result:
    """``solve`` once; an exception is a failed result."""
    try:
        return solver.solve(case, n, **params)
    except runtime.RunTimeout as exc:
        return failed(str(exc))
    except MemoryError:
        return failed("ran out of memory")
    except RecursionError:
        return failed(f"{solver.name} recursed too deeply (RecursionError)")
    except KeyboardInterrupt as exc:
        if not IN_WORKER:
            raise
        return failed(f"{solver.name} raised KeyboardInterrupt{_where(exc)}")
    except SystemExit as exc:
        return failed(f"{solver.name} called sys.exit({_one_line(exc.code)}){_where(exc)}")
    except Exception as exc:  # a solver's bug is a result, not a crash
        msg = _one_line(str(exc))
        return failed(f"raised {type(exc).__name__}{': ' + msg if msg else ''}{_where(exc)}")


def _rss_kb(field: str) -> float:
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(field):
                    return float(line.split()[1])
    except OSError:
        pass
    return float("nan")


def _reset_peak() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def execute(case, solver, n: int, params: dict, timeout: float | None, until: float | None = None,
            repeat: bool = True) -> Result:
    """One run, timed, failures captured; ``until`` ends the limit early (a shared task budget)."""
    can_peak = _reset_peak()
    before = _rss_kb("VmRSS:")
    runtime.set_deadline(timeout, until)
    t0 = time.perf_counter()
    try:
        res = _call(case, solver, n, params)
    finally:
        wall = time.perf_counter() - t0
        runtime.set_deadline(None)
    peak = (_rss_kb("VmHWM:") - before) / 1024.0 if can_peak else float("nan")
    res = check_result(case, res, solver.name)
    times = [wall]
    if repeat and res.ok:
        spent = wall
        while len(times) < MAX_REPEATS and min(times) < REPEAT_BELOW and spent < REPEAT_BUDGET:
            runtime.set_deadline(timeout, until)
            t1 = time.perf_counter()
            try:
                again = _call(case, solver, n, params)
            finally:
                dt = time.perf_counter() - t1
                runtime.set_deadline(None)
            spent += dt
            if not (isinstance(again, Result) and again.status == "ok"):
                break
            times.append(dt)
    res.wall_s = wall
    res.timing = {"wall_s_min": min(times), "wall_s_spread": (max(times) - min(times)) / min(times) if min(times) > 0 else 0.0,
                  "repeats": len(times), "peak_mb": max(peak, 0.0) if math.isfinite(peak) else peak}
    res.n = int(n)
    res.params = dict(params)
    if res.domain is None:
        res.domain = case.domain
    return res


_WARM: set = set()


def warm_up(case, solver, n: int, params: dict, timeout: float | None, until: float | None = None) -> Result | None:
    """A small untimed run, once per process per (solver, case, params), so that
    numba compilation (or loading from its cache) is not timed. It runs under
    the same limit as the task; returns the failed result if it ran out of time."""
    from ..params import params_key

    key = (solver.name, case.name, case.source, params_key(params))
    if key in _WARM:
        return None
    _WARM.add(key)
    small = int(min(n, max(1, warmup_n(solver))))
    res = execute(case, solver, small, params, timeout, until, repeat=False)
    if not res.ok and res.reason.startswith("time limit"):
        _WARM.discard(key)
        res.reason = f"{res.reason} during the warm-up run at n = {small} (numba compilation counts)"
        return res
    return None
