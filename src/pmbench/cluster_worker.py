"""What a Dask worker runs for pmbench (the client side is :mod:`pmbench.cluster`).

* :class:`PmbenchWorkerPlugin`, registered by the client, is set up once on
  every worker (and on every worker that joins or restarts later): it checks
  that the worker's pmbench is the client's version, writes the user's plugin
  folders that the client shipped into a folder of this host, and builds the
  worker's registry from them once (:func:`~pmbench.runner.worker.init_worker`).
* :func:`run_announced` is the task: it tells the client that it started (an
  event on :data:`START_TOPIC` with the worker's address, which the client's
  watchdog needs) and runs :func:`~pmbench.runner.worker.run_task`, whose
  warm-up (once per worker process per solver, case and parameters) keeps
  numba compilation out of the timings.

Shipped folders are written under ``<tmp>/pmbench-plugins-<uid>/<digest>/``,
the digest being that of the files' names and bytes: the workers of one host
share one copy, written once (a temporary folder renamed into place), and
numba's cache stays valid for it across runs (the files keep the client's
modification times). This module imports ``distributed`` at its top: only
:mod:`pmbench.cluster` imports it, and only when a cluster is used.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import socket
import tempfile
from pathlib import Path, PurePosixPath

from distributed import get_worker
from distributed.diagnostics.plugin import WorkerPlugin

from ._version import __version__
from .runner.worker import init_worker, run_task

START_TOPIC = "pmbench-task-started"
_LOCAL_FOLDERS: dict[str, tuple] = {}  # plugin set -> where this worker's copy of its folders is


def digest(name: str, is_file: bool, files) -> str:
    """The content digest of a shipped plugin path: its name, kind, files' relative names and bytes."""
    h = hashlib.sha256(f"{name}\0{'file' if is_file else 'folder'}\0".encode())
    for rel, data, _ in sorted(files):
        h.update(rel.encode() + b"\0" + len(data).to_bytes(8, "little") + data)
    return h.hexdigest()[:20]


def _safe(rel: str) -> PurePosixPath:
    p = PurePosixPath(rel)
    if p.is_absolute() or ".." in p.parts or not p.parts:
        raise ValueError(f"a shipped plugin file has an unsafe name: {rel!r}")
    return p


def unpack(name: str, is_file: bool, files, root: Path | None = None) -> Path:
    """Write one shipped plugin path under ``root``: ``files`` are (relative
    name, bytes, mtime) triples (for a file, the one triple named ``name``).
    Returns the local path to load: ``<root>/<digest>/<name>``."""
    root = Path(root or Path(tempfile.gettempdir()) / f"pmbench-plugins-{os.getuid()}")
    final = root / digest(name, is_file, files)
    if not final.exists():
        root.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{final.name}-", dir=root))
        base = tmp if is_file else tmp / _safe(name)
        for rel, data, mtime in files:
            target = base / _safe(rel)
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data)
            os.utime(target, (mtime, mtime))
        try:
            os.rename(tmp, final)
        except OSError:  # another worker of this host wrote it first
            shutil.rmtree(tmp, ignore_errors=True)
    return final / name


def plugin_set(shipped) -> str:
    """The name of a set of shipped plugin paths (and of its worker plugin on the scheduler)."""
    h = hashlib.sha256()
    for name, is_file, files in shipped:
        h.update(digest(name, is_file, files).encode())
    return f"pmbench-{h.hexdigest()[:16]}"


class PmbenchWorkerPlugin(WorkerPlugin):
    """Set up a Dask worker for pmbench: the client's plugin folders, their registry built once.

    One plugin per set of plugin paths (named :func:`plugin_set`), so that
    clients with different plugins can share a scheduler."""

    def __init__(self, shipped, version: str = __version__):
        self.shipped = list(shipped)  # [(name, is_file, [(relative name, bytes, mtime), ...]), ...]
        self.name = plugin_set(self.shipped)
        self.version = version

    def setup(self, worker):
        if self.version != __version__:
            raise RuntimeError(f"the worker on {socket.gethostname()} has pmbench {__version__}, the client "
                               f"{self.version}: install the same version on both")
        folders = tuple(str(unpack(name, is_file, files)) for name, is_file, files in self.shipped)
        init_worker(folders)
        _LOCAL_FOLDERS[self.name] = folders


def run_announced(key: str, task, plugins: str = "") -> dict:
    """The task on a Dask worker: announce the start, then run it as a pool
    worker does, with the registry of the plugin set ``plugins``."""
    try:
        worker = get_worker()
        worker.log_event(START_TOPIC, {"key": key, "worker": worker.address, "host": socket.gethostname()})
    except ValueError:  # not on a worker (called directly, e.g. in a test)
        pass
    folders = _LOCAL_FOLDERS.get(plugins, ())
    init_worker(folders)  # (cached per set of folders: this only selects it)
    return run_task(task, folders)


def scaling_on_worker(case, solver: str, ns, timeout, repeat: int, plugins: str = ""):
    """``pmbench scaling`` on a Dask worker: the whole study in this one
    process (so its timings do not compete), with the registry of the plugin
    set ``plugins``; returns the rows and the fitted exponents (the client
    stores them)."""
    from .runner.worker import init_worker, worker_registry
    from .scaling import measure_scaling

    init_worker(_LOCAL_FOLDERS.get(plugins, ()))
    frame = measure_scaling(worker_registry(), case, solver, ns, timeout=timeout, repeat=repeat)
    return frame, dict(frame.attrs)

