"""What the exact Riemann solvers of systems share: a solution of the
similarity variable ``xi = (x - x0) / t`` built as a list of waves
``(kind, speed)`` with the piece of the solution to the right of each, and a
safeguarded Newton iteration for the star state.

``pieces[0]`` holds for ``xi < speeds[0]``, ``pieces[i]`` for
``speeds[i-1] <= xi < speeds[i]``; so at an exact discontinuity the right
state is returned, and at t = 0 the right state holds at ``x >= x0``.
"""

from __future__ import annotations

import math

import numpy as np

from .base import Wave

NEWTON_RTOL = 1e-14
NEWTON_MAX_ITER = 200


def check_time(t: float) -> float:
    t = float(t)
    if not t >= 0.0:
        raise ValueError(f"time must be >= 0 (got {t})")
    return t


class NotConverged(ArithmeticError):
    """The star-state iteration found no root to the requested precision (a
    state beyond what double precision resolves); an ArithmeticError, so the
    harness records "no exact solution for this state" instead of an error."""


# below this, a bracket [0, hi] is split as if it were [TINY, hi]
TINY = 1e-300


def _split(lo: float, hi: float) -> float:
    """The point that halves the bracket: geometrically when it spans more than
    a factor 4 (a bracket [0, 1e260] is searched in ~10 steps, not ~900), else
    arithmetically."""
    base = lo if lo > 0.0 else TINY
    if 0.0 <= lo and hi > 4.0 * base and math.isfinite(hi):
        return math.sqrt(base) * math.sqrt(hi)
    return 0.5 * lo + 0.5 * hi


def safeguarded_newton(func, lo: float, hi: float, guess: float, rtol: float = NEWTON_RTOL,
                       max_iter: int = NEWTON_MAX_ITER) -> float:
    """Root of an increasing function on the bracket ``(lo, hi)``.

    ``func(x) -> (f, f')`` with ``f(lo) < 0 < f(hi)``. Newton steps
    ``x <- x - f/f'``; the bracket shrinks with the sign of every ``f``, and a
    step that leaves it, or that is not half the step before the last one
    (slow Newton, as in Numerical Recipes' ``rtsafe``), is replaced by
    splitting the bracket (:func:`_split`). Stops when the relative change
    ``|dx| <= rtol |x|``, when the bracket is that narrow, or when ``f == 0``;
    raises :class:`NotConverged` after ``max_iter`` steps.
    """
    x = guess if lo < guess < hi else _split(lo, hi)
    dx_last = dx_before = math.inf
    for _ in range(max_iter):
        f, df = func(x)
        if f == 0.0:
            return x
        if f < 0.0:
            lo = x
        else:
            hi = x
        x_new = x - f / df if (df > 0.0 and math.isfinite(df)) else math.nan
        if not (lo < x_new < hi and abs(x_new - x) <= 0.5 * abs(dx_before)):
            x_new = _split(lo, hi)
        dx_before, dx_last = dx_last, x_new - x
        if abs(dx_last) <= rtol * abs(x_new) or hi - lo <= rtol * abs(x_new):
            return x_new
        x = x_new
    raise NotConverged(f"safeguarded Newton did not converge in {max_iter} iterations (bracket [{lo:.6g}, {hi:.6g}])")


class SelfSimilarSolution:
    """Base of the Riemann solvers: subclasses set ``fields`` and ``x0``, call
    :meth:`_start`, add waves left to right with :meth:`_add` (after the
    leftmost piece is appended to ``_pieces``), then :meth:`_finish`. A piece
    maps an array of xi to a tuple of arrays, one per field."""

    fields: tuple[str, ...] = ()
    x0: float = 0.0

    def _start(self) -> None:
        self._wave_list: list[tuple[str, float]] = []
        self._pieces: list = []

    def _add(self, kind: str, speed: float, piece_right) -> None:
        self._wave_list.append((kind, float(speed)))
        self._pieces.append(piece_right)

    def _finish(self) -> None:
        speeds = np.array([s for _, s in self._wave_list], dtype=float)
        self._edges = np.maximum.accumulate(speeds) if len(speeds) else speeds

    def speeds(self) -> list[Wave]:
        """The waves as :class:`Wave` with ``x`` = ``speed`` (positions at t = 1 relative to x0)."""
        return [Wave(kind, speed, speed) for kind, speed in self._wave_list]

    def waves(self, t: float) -> list[Wave]:
        """Wave features at time t (``x = x0 + speed t``), sorted by position (then speed)."""
        t = check_time(t)
        found = [Wave(kind, self.x0 + speed * t, speed) for kind, speed in self._wave_list]
        return sorted(found, key=lambda w: (w.x, w.speed))

    def sample(self, x, t: float) -> dict[str, np.ndarray]:
        """The fields at the points x at time t (arrays of x's shape)."""
        t = check_time(t)
        x = np.asarray(x, dtype=float)
        if t == 0.0:
            xi = np.where(x < self.x0, -np.inf, np.inf)
        else:
            xi = (x - self.x0) / t
        region = np.searchsorted(self._edges, xi.ravel(), side="right").reshape(x.shape)
        out = [np.empty_like(x) for _ in self.fields]
        for index, piece in enumerate(self._pieces):
            inside = region == index
            if inside.any():
                for arr, values in zip(out, piece(xi[inside])):
                    arr[inside] = values
        return dict(zip(self.fields, out))
