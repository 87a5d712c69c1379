"""What runs inside a worker process (of the local pool or a cluster): the
registry built once per process, and one task from warm-up to row.

A task's warm-up and its timed run share one time budget (``task.timeout``
from the start of the task); the row carries the worker's host name.
"""

from __future__ import annotations

import os
import socket
import time

from ..registry import UnknownName, load_registry
from . import timed
from .rows import profile_of, result_row

_REGISTRY = None


def init_worker(plugin_paths=()) -> None:
    """Build this process's registry (once); called by every worker at start."""
    global _REGISTRY
    timed.IN_WORKER = True
    _REGISTRY = load_registry(plugin_paths)


def worker_registry(plugin_paths=()):
    if _REGISTRY is None:
        init_worker(plugin_paths)
    return _REGISTRY


def failed_row(task, reason: str, solver=None) -> dict:
    """The row of a task that produced no result of its own (crash, kill, lost worker)."""
    res = timed.failed(reason)
    res.n = task.n
    res.params = dict(task.params)
    row = result_row(task.case, solver if solver is not None else task.solver, res, task.variant, task.key_params)
    row.update(task.annotations)
    return row


def run_task(task, plugin_paths=()) -> dict:
    """Warm up, run, measure: ``{"row": ..., "profile": ...}``."""
    registry = worker_registry(plugin_paths)
    host = socket.gethostname()
    try:
        solver = registry.solver(task.solver)
    except UnknownName:
        problems = [p for p in registry.problems if task.solver in p] or registry.problems
        why = f" ({problems[0]})" if problems else ""
        row = failed_row(task, f"solver {task.solver} is not available in the worker process on {host}"
                               f" (its plugin did not load there{why})")
        row["host"] = host
        return {"row": row, "profile": None}
    until = time.perf_counter() + task.timeout if task.timeout else None
    res = timed.warm_up(task.case, solver, task.n, task.params, task.timeout, until)
    if res is None:
        res = timed.execute(task.case, solver, task.n, task.params, task.timeout, until)
    else:
        res.n, res.params = task.n, dict(task.params)
    row = result_row(task.case, solver, res, task.variant)
    row.update(task.annotations)
    row["host"] = host
    prof = None
    if task.profile:
        try:
            prof = profile_of(task.case, res)
        except Exception:
            prof = None
    return {"row": row, "profile": prof, "pid": os.getpid()}
