"""The local pool: ``jobs`` worker processes, one task at a time each, so that
whatever happens to a worker is charged to its own task only.

* A worker that dies (``os._exit``, a signal, a segfault) costs only the task
  it was running: that task becomes a failed row naming the exit code or
  signal; the slot gets a fresh process and the queue goes on. An exception
  in pmbench's own code on a task's result is that task's failed row too
  (the worker goes on, nothing is printed).
* A task still running :data:`GRACE` seconds after its time limit (a solver
  that never calls ``check_time``) is stopped by killing its worker.
* A worker whose resident memory exceeds ``memory_mb`` is killed and its task
  recorded as "ran out of memory" before the machine's out-of-memory killer
  would act.
* No orphans: workers ask the kernel to kill them when the main process dies
  (``PR_SET_PDEATHSIG`` on Linux) and also poll their parent once a second;
  they ignore Ctrl-C, which the main process handles by stopping them.

Workers are forked where the platform allows it (cheap, and they inherit the
registry and the imported kernels), else spawned; each builds its registry
once (:func:`~pmbench.runner.worker.init_worker`).
"""

from __future__ import annotations

import ctypes
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from multiprocessing.connection import wait

from .worker import failed_row, init_worker, run_task

GRACE = 10.0
POLL = 0.1


def _die_with_parent(parent: int) -> None:
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass

    def watch():
        while True:
            if os.getppid() != parent:
                os._exit(1)
            time.sleep(1.0)

    threading.Thread(target=watch, daemon=True).start()
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def _worker_main(conn, parent: int, plugin_paths) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent)
    init_worker(plugin_paths)
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        try:
            out = run_task(task, plugin_paths)
            conn.send(out)
        except (BrokenPipeError, OSError):
            return
        except Exception as exc:  # pmbench's own failure on this task (or an unpicklable row): its row says so
            reason = f"pmbench failed on this task's result ({type(exc).__name__}: {str(exc)[:200]})"
            try:
                conn.send({"row": failed_row(task, reason), "profile": None})
            except (BrokenPipeError, OSError):
                return


def _context():
    methods = mp.get_all_start_methods()
    return mp.get_context("fork" if "fork" in methods else "spawn")


def _rss_mb(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        return 0.0


def default_memory_mb(jobs: int) -> float:
    """80% of the machine's memory, shared among the workers."""
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**20
    except (ValueError, OSError, AttributeError):
        return float("inf")
    return 0.8 * total / max(1, jobs)


def _death(exitcode) -> str:
    if exitcode is None:
        return "it stopped"
    if exitcode < 0:
        try:
            return f"it was killed by signal {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"it was killed by signal {-exitcode}"
    return f"it exited with code {exitcode}"


class _Slot:
    def __init__(self, ctx, plugin_paths):
        self.ctx, self.plugin_paths = ctx, plugin_paths
        self.proc = None
        self.conn = None
        self.task = None
        self.started = 0.0

    def start(self):
        parent_end, child_end = self.ctx.Pipe()
        self.proc = self.ctx.Process(target=_worker_main, args=(child_end, os.getpid(), self.plugin_paths),
                                     daemon=True)
        self.proc.start()
        child_end.close()
        self.conn = parent_end

    def submit(self, task):
        if self.proc is None or not self.proc.is_alive():
            self.start()
        self.task, self.started = task, time.monotonic()
        self.conn.send(task)

    def kill(self):
        if self.proc is not None:
            if self.proc.is_alive():
                self.proc.kill()
            self.proc.join(timeout=5)
        if self.conn is not None:
            self.conn.close()
        self.proc = self.conn = None

    def stop(self):
        if self.proc is not None and self.proc.is_alive() and self.task is None:
            try:
                self.conn.send(None)
            except OSError:
                pass
            self.proc.join(timeout=2)
        self.kill()


class LocalPool:
    """Run tasks in ``jobs`` worker processes; ``finish(task, out)`` is called
    in this process for every task, in completion order."""

    def __init__(self, jobs: int, plugin_paths=(), memory_mb: float | None = None):
        self.jobs = max(1, int(jobs))
        self.memory_mb = memory_mb if memory_mb is not None else default_memory_mb(self.jobs)
        ctx = _context()
        self.slots = [_Slot(ctx, tuple(plugin_paths)) for _ in range(self.jobs)]

    def run(self, tasks, finish) -> None:
        queue = list(tasks)
        try:
            while queue or any(s.task is not None for s in self.slots):
                for slot in self.slots:
                    if slot.task is None and queue:
                        slot.submit(queue.pop(0))
                busy = [s for s in self.slots if s.task is not None]
                wait([s.conn for s in busy] + [s.proc.sentinel for s in busy], timeout=POLL)
                for slot in busy:
                    self._check(slot, finish)
        finally:
            for slot in self.slots:
                slot.stop()

    def _check(self, slot, finish) -> None:
        task = slot.task
        out = None
        if slot.conn.poll():
            try:
                out = slot.conn.recv()
            except (EOFError, OSError):
                out = None
            if out is not None:
                slot.task = None
                finish(task, out)
                return
        if not slot.proc.is_alive() or out is None and slot.conn.closed:
            slot.proc.join(timeout=1)
            why = _death(slot.proc.exitcode)
            self._fail(slot, finish, f"the worker process died while running this task ({why}; a crash in the solver)")
            return
        elapsed = time.monotonic() - slot.started
        if task.timeout and elapsed > task.timeout + GRACE:
            self._fail(slot, finish, f"time limit of {task.timeout:g} s exceeded (the run did not stop by itself "
                                     f"and its worker was killed after {elapsed:.0f} s)")
            return
        if self.memory_mb and _rss_mb(slot.proc.pid) > self.memory_mb:
            self._fail(slot, finish, f"ran out of memory (the worker exceeded the limit of {self.memory_mb:.0f} MB "
                                     "and was stopped)")

    @staticmethod
    def _fail(slot, finish, reason: str) -> None:
        task = slot.task
        slot.kill()
        slot.task = None
        finish(task, {"row": failed_row(task, reason), "profile": None})
