"""What a solver returns: the state at the final time and how it got there."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
import pandas as pd

STATUSES = ("ok", "failed")


@dataclass
class Result:
    """The outcome of one ``solver.solve(case, n)``.

    * ``t``: the time reached (``case.run.t_end`` when ``status == "ok"``).
    * ``x``: particle positions (or cell centres), ``fields``: the primitive
      fields there (``rho``; ``u``; ``h, u``; ``rho, u, p``).
    * ``status``: ``"ok"`` or ``"failed"``; ``reason`` says why it failed, in
      one sentence with the time (``"characteristics crossed at t = 0.16"``).
    * ``steps``: time steps taken; ``events``: counts of management events
      (merges, insertions, ...); ``events["particle_steps"]``, when given, is
      the exact sum over steps of the particle count (else ``n * steps``).
    * ``history``: a DataFrame with column ``t`` and one column per conserved
      total (``mass``, ``momentum``, ``energy``), optionally ``inflow_<total>``:
      the cumulative net inflow through the boundaries since t = 0.
    * ``volume``/``mass``: per-particle volumes or masses, if the method has them.
    * ``cell_edges``: set by grid methods; ``fields`` are then cell values on
      these cells and the error is measured against exact cell averages.
    * ``reconstructor``: the method's own field between particles,
      ``reconstructor(xgrid) -> {field: array}``; default: linear
      interpolation between particles, constant beyond the ends (periodic
      wrap-around when ``domain`` is periodic), piecewise constant for cells.
    * ``diagnostics``: further scalar measures the solver reports (added to
      the results row as ``diag_<name>``).

    The harness fills ``wall_s``, ``timing`` (``wall_s_min``, ``wall_s_spread``,
    ``repeats``, ``peak_mb``), ``params``, ``n`` and ``domain``.
    """

    t: float
    x: np.ndarray
    fields: dict[str, np.ndarray]
    status: str = "ok"
    reason: str = ""
    steps: int = 0
    events: dict[str, int] = field(default_factory=dict)
    history: pd.DataFrame | None = None
    volume: np.ndarray | None = None
    mass: np.ndarray | None = None
    cell_edges: np.ndarray | None = None
    reconstructor: Callable[[np.ndarray], dict] | None = None
    diagnostics: dict[str, float] = field(default_factory=dict)
    wall_s: float = float("nan")
    timing: dict[str, float] = field(default_factory=dict)
    n: int = 0
    params: dict[str, Any] = field(default_factory=dict)
    domain: Any = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def is_grid(self) -> bool:
        return self.cell_edges is not None

    @property
    def particle_steps(self) -> float:
        ps = self.events.get("particle_steps")
        if ps is not None:
            return float(ps)
        return float(max(self.n, len(self.x))) * float(self.steps)

    def reconstruct(self, xgrid) -> dict[str, np.ndarray]:
        """The solver's field at the points xgrid."""
        xgrid = np.asarray(xgrid, dtype=float)
        if self.reconstructor is not None:
            return {k: np.asarray(v, dtype=float) for k, v in self.reconstructor(xgrid).items()}
        if self.cell_edges is not None:
            edges = np.asarray(self.cell_edges, dtype=float)
            i = np.clip(np.searchsorted(edges, xgrid, side="right") - 1, 0, len(edges) - 2)
            return {k: np.asarray(v, dtype=float)[i] for k, v in self.fields.items()}
        return linear_reconstruction(self.x, self.fields, xgrid, self.domain)

    def history_frame(self) -> pd.DataFrame:
        return self.history if self.history is not None else pd.DataFrame({"t": []})


def linear_reconstruction(x, fields, xgrid, domain=None) -> dict[str, np.ndarray]:
    """Linear interpolation between particles sorted by position; constant
    beyond the ends, or across the wrap-around of a periodic domain."""
    x = np.asarray(x, dtype=float)
    order = np.argsort(x, kind="stable")
    xs = x[order]
    out = {}
    periodic = domain is not None and getattr(domain, "periodic", False) and len(xs) > 1
    if periodic:
        a, b = domain.x
        L = b - a
        xs = a + np.mod(xs - a, L)
        order2 = np.argsort(xs, kind="stable")
        xs = xs[order2]
        order = order[order2]
        xq = a + np.mod(xgrid - a, L)
        xs_ext = np.concatenate([[xs[-1] - L], xs, [xs[0] + L]])
    for k, v in fields.items():
        vs = np.asarray(v, dtype=float)[order]
        if len(xs) == 0:
            out[k] = np.full(np.shape(xgrid), np.nan)
        elif periodic:
            out[k] = np.interp(xq, xs_ext, np.concatenate([[vs[-1]], vs, [vs[0]]]))
        else:
            out[k] = np.interp(xgrid, xs, vs)
    return out
