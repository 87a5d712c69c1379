"""The run matrix: the tasks not yet in the store, run in the local pool
(:mod:`.pool`, the default) or through any ``concurrent.futures`` Executor
(a Dask cluster's, see :mod:`pmbench.cluster`), each finished row added to
the store as it arrives. Only this process writes the store.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
from typing import Callable

from .plan import Task
from .pool import LocalPool
from .worker import failed_row, run_task


def pending(tasks: list[Task], store, retry_timeouts: bool = False) -> list[Task]:
    """The tasks the store has no row for (or, with ``retry_timeouts``, only a time-limit failure)."""
    return [t for t in tasks if not store.has(t.key(), retry_timeouts=retry_timeouts)]


def run_matrix(tasks: list[Task], store, registry=None, jobs: int | None = None, executor: cf.Executor | None = None,
               progress: Callable[[int, int, Task, dict], None] | None = None, memory_mb: float | None = None,
               retry_timeouts: bool = False, second_chance: bool = True) -> None:
    """Run the pending tasks; each row goes into ``store`` as it finishes.

    ``registry`` supplies the plugin paths the workers load (default: none
    beyond the built-ins and ``PMBENCH_PLUGINS``). With ``second_chance`` a
    task that failed on its time limit runs once more after all the others:
    the first task of a solver pays for compiling its kernels (counted in the
    limit) and may meet a machine busy with other work; the second attempt's
    row is the one kept, under the same limit."""
    plugin_paths = tuple(getattr(registry, "plugin_paths", ()) or ())
    todo = pending(tasks, store, retry_timeouts)
    total, done = len(todo), 0
    retry: list[Task] = []
    attempt = {"second": False}

    def finish(task, out):
        nonlocal done
        if second_chance and not attempt["second"] and out["row"].get("timed_out"):
            retry.append(task)  # its row is kept until the second attempt replaces it
        else:
            done += 1
        store.add(out["row"], out.get("profile"))
        if progress:
            progress(done, total, task, out["row"])

    if not todo:
        return
    run = (lambda batch: _run_on_executor(executor, batch, plugin_paths, finish)) if executor is not None else (
        lambda batch: LocalPool(jobs or os.cpu_count() or 1, plugin_paths, memory_mb).run(batch, finish))
    run(todo)
    if retry:
        attempt["second"] = True
        run(retry)


class RunAborted(RuntimeError):
    """An executor can run no more of the matrix (its Dask scheduler went away):
    the rows that finished are stored; the message is one sentence (the CLI's exit 1)."""


def _run_on_executor(executor, todo, plugin_paths, finish) -> None:
    """Submit every task to someone else's executor; a task whose future fails
    (its worker was lost after the executor's retries) is a failed row.

    An executor with a ``submit_task(task, plugin_paths)`` method (the Dask
    cluster's, :class:`pmbench.cluster.DaskExecutor`) runs the task its own
    way and always returns a row, or raises :class:`RunAborted`; any other
    gets ``submit(run_task, task, plugin_paths)``. Leaving (done, aborted,
    Ctrl-C) cancels what has not run."""
    submit_task = getattr(executor, "submit_task", None)
    futures = {}
    try:
        for t in todo:
            futures[submit_task(t, plugin_paths) if submit_task else executor.submit(run_task, t, plugin_paths)] = t
        for fut in cf.as_completed(futures):
            task = futures.pop(fut)
            try:
                out = fut.result()
            except RunAborted:
                for other in [f for f in futures if f.done() and not f.cancelled() and f.exception() is None]:
                    finish(futures.pop(other), other.result())  # finished before the loss: keep them
                raise
            except Exception as exc:
                out = {"row": failed_row(task, f"the worker failed ({type(exc).__name__}: {str(exc)[:200]})")}
            finish(task, out)
    finally:
        for fut in futures:
            fut.cancel()
