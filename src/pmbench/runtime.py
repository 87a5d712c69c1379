"""The per-run time limit, as seen from inside a solver.

The runner sets a deadline before each solve (the warm-up run included); a
solver's orchestration loop calls :func:`check_time` once per step (cheap) so
that a run over its limit ends as a ``failed`` result at the time reached
rather than being killed. Runs that never call it are still stopped: the
runner kills the worker process at the deadline plus a short grace.
"""

from __future__ import annotations

import time

_deadline: float | None = None
_limit: float | None = None


class RunTimeout(Exception):
    """The run exceeded its time limit."""


def set_deadline(seconds: float | None, until: float | None = None) -> None:
    """A limit of ``seconds`` from now (the message names it), ending at the
    ``perf_counter`` time ``until`` when given (a task's warm-up and run share one budget)."""
    global _deadline, _limit
    _limit = seconds
    if seconds is None:
        _deadline = None
    else:
        _deadline = time.perf_counter() + seconds if until is None else until


def check_time(t: float | None = None) -> None:
    """Raise :class:`RunTimeout` when the current run is past its time limit."""
    if _deadline is not None and time.perf_counter() > _deadline:
        at = "" if t is None else f" at t = {t:.6g}"
        raise RunTimeout(f"time limit of {_limit:g} s exceeded{at}")


def time_left() -> float:
    return float("inf") if _deadline is None else _deadline - time.perf_counter()
