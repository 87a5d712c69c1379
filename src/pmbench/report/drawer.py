"""Figures drawn while the page is still being laid out.

A :class:`Drawer` takes each figure job as the page adds it: a figure whose
inputs did not change since it was last drawn comes from the figure cache
(:mod:`.figcache`); any other is queued at once. With ``jobs`` cores,
``jobs - 1`` worker processes take the queue from its head, one figure at a
time each, from the first figure the page adds; once the page is laid out
(:meth:`Drawer.finish`), the main process draws from the queue's tail until
the two meet, so every core draws and none waits for a long queue of
another's. The PNG of a figure does not depend on which process drew it."""

from __future__ import annotations

import collections
import concurrent.futures as cf
import gc
import os
import threading
from functools import partial


def render(job) -> bytes:
    """The PNG of one job ``(name, builder, args, kwargs, profiles, out_dir)``.

    The cyclic garbage collector waits while a figure is built and drawn (it ran
    ~18 times per figure, each time walking the figure's young artists: a tenth of
    the drawing time), then frees the closed figure's cycles in one pass."""
    from ..store import load_profile
    from . import figures

    name, builder, args, kwargs, profiles, out_dir = job
    if profiles:
        kwargs = {**kwargs, "load_profile": partial(load_profile, out_dir)}
    automatic = gc.isenabled()
    gc.disable()
    try:
        return figures.png_bytes(getattr(figures, builder)(*args, **kwargs))
    finally:
        if automatic:
            gc.enable()
        gc.collect(0)


class Drawer:
    """The figures of one page, drawn (or read from the cache of ``out_dir``) in ``jobs`` processes."""

    def __init__(self, out_dir, jobs: int | None = None):
        from .figcache import FigureCache

        self.out_dir = str(out_dir)
        self.cache = FigureCache(out_dir)
        self.workers = max(1, int(jobs or os.cpu_count() or 1)) - 1
        self.keys: dict[str, str] = {}  # the cache key of every figure
        self.images: dict[str, bytes] = {}
        self.drawn = 0  # figures drawn (not from the cache)
        self._queue: collections.deque = collections.deque()  # (name, job) not yet given to anyone
        self._lock = threading.RLock()  # the queue is fed to workers from the pool's thread too
        self._running: list = []  # (name, future) given to a worker
        self._busy = 0
        self._pool = None

    def add(self, name, builder, args, kwargs, profiles: bool) -> None:
        from .figcache import job_key

        key = self.keys[name] = job_key(self.out_dir, builder, args, kwargs, profiles)
        png = self.cache.get(name, key)
        if png is not None:
            self.images[name] = png
            return
        with self._lock:
            self._queue.append((name, (name, builder, args, kwargs, profiles, self.out_dir)))
        self.drawn += 1
        if self.workers:
            if self._pool is None:
                from . import figures  # noqa: F401  (matplotlib imported once, before the workers fork)

                self._pool = cf.ProcessPoolExecutor(max_workers=self.workers)
            self._feed()

    def _feed(self, done=None):
        with self._lock:
            if done is not None:
                self._busy -= 1
            while self._pool is not None and self._busy < self.workers and self._queue:
                name, job = self._queue[0]
                try:
                    future = self._pool.submit(render, job)
                except RuntimeError:  # a broken or closed pool: the main process draws the rest
                    return
                self._queue.popleft()
                self._busy += 1
                self._running.append((name, future))
                future.add_done_callback(self._feed)

    def finish(self) -> dict[str, bytes]:
        """Draw what is left (the main process from the tail, the workers from the head); returns the images."""
        while True:
            with self._lock:
                if not self._queue:
                    break
                name, job = self._queue.pop()
            self.images[name] = render(job)
        with self._lock:
            running = list(self._running)
        try:
            for name, future in running:
                self.images[name] = future.result()
        finally:
            self.close()
        return self.images

    def close(self) -> None:
        """Stop the workers (figures not yet drawn are dropped)."""
        with self._lock:
            pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
