"""Beyond one machine: the run matrix on a Dask cluster (``pip install 'pmbench[dask]'``).

``pmbench run ... --executor dask`` starts a ``distributed.LocalCluster`` of
``--jobs`` (default: cores) worker processes with one thread each on
127.0.0.1; ``--scheduler tcp://HOST:PORT`` (or ``PMBENCH_SCHEDULER`` with
``--executor dask``) connects to a running scheduler instead. The tasks are
``client.submit`` calls (dask schedules them); only this process writes the
store, row by row as futures finish. What pmbench adds, and how:

* **One registry per worker, plugins shipped.** :class:`DaskExecutor` reads
  the user's plugin files and folders (``--plugins``, ``PMBENCH_PLUGINS``) and
  registers a worker plugin (:class:`~pmbench.cluster_worker.PmbenchWorkerPlugin`)
  that writes them on every worker's host and builds its registry once; so no
  shared file system is needed. Plugins from installed packages (entry
  points) must be installed on the workers: a solver that does not load there
  gives failed rows "solver X is not available in the worker process on
  HOST (...)" and one closing line (:meth:`DaskExecutor.notes`).
* **One run per process.** Timings, the cooperative time limit and the peak
  memory are per process, so workers must run one thread each: a scheduler
  whose workers have more is refused in one sentence.
* **Lost workers.** A worker that dies mid-task (killed, out of memory, a
  crash) costs the scheduler a retry of that task on another worker, up to
  its ``distributed.scheduler.allowed-failures`` (3 by default); then the
  row fails with the reason "worker lost: ..." (dask's ``KilledWorker``).
* **Time limits.** Within the limit, ``check_time`` in the solver ends a run
  as a failed row, as in the local pool. A run that ignores it is stopped
  from here: every task announces its start (a Dask event on
  :data:`~pmbench.cluster_worker.START_TOPIC` naming its worker), a watchdog
  thread sees a task still running :data:`GRACE` seconds past its limit,
  cancels its future (so it is not run again) and restarts that worker
  through its nanny (``client.restart_workers``); the row fails with "time
  limit of T s exceeded (... its worker on HOST was restarted after S s)".
* **A lost scheduler** cancels every future: the run stops with
  :class:`ClusterError` (one sentence, the CLI's exit 1), the finished rows
  saved; the same command with the same ``--out`` resumes (the store reuses
  finished rows of the same build).
* **Hosts.** Every row carries its worker's host name (``host``): timings
  compare between rows of one host only.

``distributed`` is imported only inside these functions (and by
:mod:`pmbench.cluster_worker`), so pmbench works without the extra; asking
for a cluster without it is :class:`MissingExtra`, one sentence.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import functools
import logging
import os
import re
import threading
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

from .runner.matrix import RunAborted
from .runner.pool import GRACE, default_memory_mb
from .runner.worker import failed_row

SCHEDULER_ENV = "PMBENCH_SCHEDULER"
POLL = 0.5
WORKERS_TIMEOUT = 60.0
RESTART_TIMEOUT = 60.0
MAX_SHIP_MB = 64
EXTRA_MESSAGE = "--executor dask needs the dask extra: pip install 'pmbench[dask]'"
UNAVAILABLE = "is not available in the worker process on"


class ClusterError(RunAborted):
    """The cluster cannot run (any more of) the matrix: one sentence, exit code 1."""


class MissingExtra(ImportError):
    """``distributed`` is not installed."""


def require_distributed():
    """The ``distributed`` module, or :class:`MissingExtra` with the install line."""
    try:
        import distributed
    except ImportError:
        raise MissingExtra(EXTRA_MESSAGE) from None
    return distributed


def _one_line(exc: BaseException) -> str:
    lines = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {lines[0][:300]}" if lines else type(exc).__name__


def pack(path) -> tuple[str, bool, list]:
    """One plugin file or folder as (name, is_file, [(relative name, bytes, mtime)])
    for :func:`pmbench.cluster_worker.unpack`; a folder without its caches and
    hidden entries, at most :data:`MAX_SHIP_MB` in all."""
    p = Path(path)
    if p.is_file():
        return p.name, True, [(p.name, p.read_bytes(), p.stat().st_mtime)]
    files = []
    for f in sorted(p.rglob("*")):
        rel = f.relative_to(p)
        if any(part.startswith(".") or part == "__pycache__" for part in rel.parts):
            continue
        if f.is_file() and f.suffix not in (".pyc", ".nbi", ".nbc"):
            files.append((rel.as_posix(), f.read_bytes(), f.stat().st_mtime))
    size = sum(len(data) for _, data, _ in files) / 2**20
    if size > MAX_SHIP_MB:
        raise ClusterError(f"the plugin folder {p} holds {size:.0f} MB, more than the {MAX_SHIP_MB} MB pmbench ships "
                           "to the Dask workers: keep data files out of it")
    return p.name, False, files


@dataclass
class _Submitted:
    task: object
    outer: cf.Future
    inner: object = None  # the distributed Future
    worker: str = ""  # address of the worker running it (from its start event)
    host: str = ""
    started: float | None = None  # time.monotonic() here when its start event arrived
    stopping: bool = False  # the watchdog is stopping it


def _settle(fut: cf.Future, result=None, exception=None) -> None:
    try:
        if exception is not None:
            fut.set_exception(exception)
        else:
            fut.set_result(result)
    except cf.InvalidStateError:  # cancelled by the caller meanwhile
        pass


class DaskExecutor(cf.Executor):
    """A ``concurrent.futures`` Executor over a ``distributed.Client``, with
    :meth:`submit_task` for the run matrix (shipped plugins, lost workers and
    the watchdog as described in the module's docstring)."""

    def __init__(self, client, grace: float = GRACE, poll: float = POLL):
        self.client = client
        self.address = client.scheduler.address
        self.grace, self.poll = grace, poll
        self._lock = threading.Lock()
        self._tasks: dict[str, _Submitted] = {}
        self._shipped: dict[tuple, str] = {}  # plugin paths -> the name of their worker plugin
        self._closing = False
        self.unavailable: dict[str, dict] = {}  # solver -> hosts, runs and a reason
        from .cluster_worker import START_TOPIC

        client.subscribe_topic(START_TOPIC, self._started)
        self._stop = threading.Event()
        self._watchdog = threading.Thread(target=self._watch, name="pmbench-dask-watchdog", daemon=True)
        self._watchdog.start()

    # --- submitting -------------------------------------------------------------
    def submit(self, fn, /, *args, **kwargs) -> cf.Future:
        """Any call on a worker (``pure=False``), as a ``concurrent.futures.Future``."""
        inner = self.client.submit(fn, *args, pure=False, **kwargs)
        outer = cf.Future()

        def copy(f):
            if f.status == "finished":
                _settle(outer, f.result())
            elif f.status == "error":
                _settle(outer, exception=f.exception())
            else:
                outer.cancel()

        inner.add_done_callback(copy)
        outer.add_done_callback(lambda o: o.cancelled() and inner.cancel())
        return outer

    def submit_task(self, task, plugin_paths=()) -> cf.Future:
        """Run one task of the matrix on a worker; the future's result is always
        ``{"row": ..., "profile": ...}``, or :class:`ClusterError` when the scheduler is gone."""
        from .cluster_worker import run_announced

        plugins = self.ship(plugin_paths)
        slug = re.sub(r"[^A-Za-z0-9_.=-]+", "-", task.label).strip("-")
        key = f"pmbench-{slug}-{uuid.uuid4().hex[:12]}"
        sub = _Submitted(task, cf.Future())
        with self._lock:
            self._tasks[key] = sub
        sub.inner = self.client.submit(run_announced, key, task, plugins, key=key, pure=False)
        sub.inner.add_done_callback(functools.partial(self._finished, key))
        sub.outer.add_done_callback(functools.partial(self._abandoned, key))
        return sub.outer

    def ship(self, plugin_paths) -> str:
        """Register the worker plugin of these plugin paths (once per set); returns its name."""
        from .cluster_worker import PmbenchWorkerPlugin

        paths = tuple(plugin_paths or ())
        if paths not in self._shipped:
            plugin = PmbenchWorkerPlugin([pack(p) for p in paths if Path(p).exists()])
            try:
                self.client.register_plugin(plugin, name=plugin.name)
            except Exception as exc:
                raise ClusterError(f"the Dask workers could not set up pmbench ({_one_line(exc)})") from None
            self._shipped[paths] = plugin.name
        return self._shipped[paths]

    # --- outcomes ---------------------------------------------------------------
    def _started(self, event) -> None:
        """A task's start event (in the client's event loop): note where and when."""
        _, msg = event
        with self._lock:
            sub = self._tasks.get(msg.get("key")) if isinstance(msg, dict) else None
            # (events of other clients' tasks are ignored; so is a retry's start once the
            # watchdog is stopping the task: sub.worker must stay the worker it restarts)
            if sub is not None and not sub.stopping:
                sub.worker, sub.host, sub.started = msg.get("worker", ""), msg.get("host", ""), time.monotonic()

    def _finished(self, key, inner) -> None:
        with self._lock:
            sub = self._tasks.get(key)
            if sub is None or sub.stopping:
                return
            del self._tasks[key]
        if sub.outer.done() or self._closing:
            return
        if inner.status == "finished":
            try:
                out = inner.result()
            except Exception as exc:
                out = {"row": self._row(sub, f"its result could not be fetched from the worker ({_one_line(exc)})")}
            self._note(out["row"])
            _settle(sub.outer, out)
        elif inner.status == "error":
            _settle(sub.outer, {"row": self._failure_row(sub, inner.exception()), "profile": None})
        elif self.client.status != "running":
            _settle(sub.outer, exception=ClusterError(
                f"lost the Dask scheduler at {self.address}: the runs that finished are saved; start it again "
                "and re-run the same command with the same --out to run the rest"))
        else:
            _settle(sub.outer, {"row": self._row(sub, "cancelled on the Dask cluster (by another client?)"),
                                "profile": None})

    def _abandoned(self, key, outer) -> None:
        """The caller cancelled the task (the run ended early): cancel it on the cluster too."""
        if outer.cancelled():
            with self._lock:
                sub = self._tasks.pop(key, None)
            if sub is not None and sub.inner is not None and not self._closing:
                sub.inner.cancel()

    def _row(self, sub, reason: str) -> dict:
        row = failed_row(sub.task, reason)
        row["host"] = sub.host
        return row

    def _failure_row(self, sub, exc) -> dict:
        if type(exc).__name__ == "KilledWorker":
            host = sub.host or getattr(getattr(exc, "last_worker", None), "host", "") or "?"
            times = getattr(exc, "allowed_failures", 0) + 1
            return self._row(sub, f"worker lost: the worker running this task died {times} times (killed, out of "
                                  f"memory or a crash in the solver; the last one on {host})")
        return self._row(sub, f"the worker failed ({_one_line(exc)})")

    def _note(self, row) -> None:
        if row.get("status") == "failed" and UNAVAILABLE in str(row.get("reason", "")):
            with self._lock:
                seen = self.unavailable.setdefault(row["solver"], {"hosts": set(), "runs": 0, "reason": row["reason"]})
                seen["hosts"].add(str(row.get("host") or "?"))
                seen["runs"] += 1

    def notes(self) -> list[str]:
        """One closing line per solver that the client has and some workers could not load."""
        lines = []
        for solver, seen in sorted(self.unavailable.items()):
            parts = seen["reason"].split(" (its plugin did not load there (", 1)  # run_task's words
            why = parts[1][:-2] if len(parts) == 2 and parts[1].endswith("))") else seen["reason"]
            lines.append(f"solver {solver} did not load on the Dask workers on {', '.join(sorted(seen['hosts']))}, "
                         f"so its {seen['runs']} runs failed ({why}); install what its plugin needs there")
        return lines

    # --- the watchdog -------------------------------------------------------------
    def _watch(self) -> None:
        while not self._stop.wait(self.poll):
            now = time.monotonic()
            with self._lock:
                overdue = [(k, s) for k, s in self._tasks.items()
                           if s.started is not None and s.task.timeout and not s.stopping
                           and now - s.started > s.task.timeout + self.grace]
                for _, s in overdue:
                    s.stopping = True
            for key, sub in overdue:
                try:
                    self._stop_overdue(key, sub)
                except Exception:  # the client is closing: nothing left to record
                    if not self._closing:
                        raise

    def _stop_overdue(self, key, sub) -> None:
        """Cancel a task that ignored its time limit (first, so that it is not run
        again) and restart its worker; the row records it."""
        elapsed = time.monotonic() - sub.started
        try:
            self.client.cancel([sub.inner])
            status = self.client.restart_workers([sub.worker], timeout=RESTART_TIMEOUT,
                                                 raise_for_error=False).get(sub.worker, "?")
        except Exception as exc:
            status = _one_line(exc)
        with self._lock:
            self._tasks.pop(key, None)
        how = "was restarted" if status == "OK" else f"could not be restarted ({status})"
        _settle(sub.outer, {"row": self._row(sub, f"time limit of {sub.task.timeout:g} s exceeded (the run did not "
                                                  f"stop by itself; its worker on {sub.host or '?'} {how} after "
                                                  f"{elapsed:.0f} s)"), "profile": None})

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Stop the watchdog; with ``wait`` (and not ``cancel_futures``) after the
        submitted tasks finished, else cancelling them. The client stays open."""
        if wait and not cancel_futures:
            with self._lock:
                running = [s.outer for s in self._tasks.values()]
            cf.wait(running)
        self._closing = True
        self._stop.set()
        with self._lock:
            pending = list(self._tasks.values())
            self._tasks.clear()
        for sub in pending:
            sub.outer.cancel()
        with contextlib.suppress(Exception):
            if pending:
                self.client.cancel([s.inner for s in pending if s.inner is not None])
            from .cluster_worker import START_TOPIC

            self.client.unsubscribe_topic(START_TOPIC)


# --- opening a cluster -------------------------------------------------------------
def _quiet_logs(level=logging.CRITICAL) -> None:
    """distributed's own log lines off: pmbench says what happened in its own
    lines. Not restored: the client's threads still log while the process
    ends (set the ``distributed`` logger's level to see them)."""
    for name in ["distributed", *logging.root.manager.loggerDict]:
        if name == "distributed" or name.startswith("distributed."):
            logging.getLogger(name).setLevel(level)  # (distributed's config gives some their own level)


def _connect(distributed, address: str):
    try:
        client = distributed.Client(address, set_as_default=False)  # within distributed.comm.timeouts.connect
    except (OSError, TimeoutError) as exc:
        raise ClusterError(f"cannot reach a Dask scheduler at {address} ({_one_line(exc)})") from None
    return client, None


def _local_cluster(distributed, workers: int | None, memory_mb: float | None):
    n = int(workers or os.cpu_count() or 1)
    limit = memory_mb if memory_mb is not None else default_memory_mb(n)
    try:
        cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                           dashboard_address=None, silence_logs=logging.CRITICAL,
                                           memory_limit=int(limit * 2**20) if limit != float("inf") else 0)
        return distributed.Client(cluster, set_as_default=False), cluster
    except Exception as exc:
        raise ClusterError(f"could not start a local Dask cluster ({_one_line(exc)})") from None


def _check_workers(client, address: str) -> dict:
    try:
        client.wait_for_workers(1, timeout=WORKERS_TIMEOUT)
    except (TimeoutError, OSError):
        raise ClusterError(f"no Dask workers joined the scheduler at {address} within {WORKERS_TIMEOUT:g} s "
                           f"(start some with: dask worker {address} --nthreads 1)") from None
    threads = client.nthreads()
    many = sorted(a for a, t in threads.items() if t != 1)
    if many:
        raise ClusterError(f"the Dask workers at {', '.join(many[:3])} run {threads[many[0]]} threads each; pmbench "
                           f"times one run per process: start them with dask worker {address} --nthreads 1 --nworkers N")
    return threads


@contextlib.contextmanager
def dask_executor(scheduler: str | None = None, workers: int | None = None, memory_mb: float | None = None,
                  say=None):
    """A :class:`DaskExecutor` on the scheduler at ``scheduler`` (default:
    ``PMBENCH_SCHEDULER``) or, with neither, on a local cluster of ``workers``
    processes (default: cores) with ``memory_mb`` each (default: 80% of the
    machine shared); closed (and a local cluster stopped) on leaving. (From a
    script, open it under ``if __name__ == "__main__":``: the local cluster's
    workers are spawned processes that import the main module.)"""
    distributed = require_distributed()
    say = say or (lambda line: None)
    scheduler = scheduler or os.environ.get(SCHEDULER_ENV) or None
    _quiet_logs()
    client, cluster = _connect(distributed, scheduler) if scheduler else _local_cluster(distributed, workers, memory_mb)
    executor = None
    try:
        address = client.scheduler.address
        threads = _check_workers(client, address)
        if scheduler:
            hosts = {re.sub(r"^\w+://|:\d+$", "", a) for a in threads}
            say(f"connected to the Dask scheduler at {address}: {len(threads)} workers on {len(hosts)} hosts"
                + ("; --jobs and --memory are the workers' own there" if workers or memory_mb else ""))
        else:
            say(f"started a local Dask cluster of {len(threads)} worker process{'es' if len(threads) != 1 else ''} (one thread each) at {address}")
        executor = DaskExecutor(client)
        yield executor
    finally:
        if executor is not None:
            executor.shutdown(wait=False, cancel_futures=True)
        with contextlib.suppress(Exception):
            client.close(timeout=5)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=10)
