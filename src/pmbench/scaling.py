"""Cost scaling: wall time against n, and the fitted exponent.

``pmbench scaling CASE --solver S --n ...`` solves in one process, one run at
a time (so timings do not compete) — this one, or with ``--executor dask`` /
``--scheduler`` one Dask worker that runs the whole study while the client
writes the rows — ``repeat`` times per n keeping the
fastest, and fits ``wall ~ n^p`` and ``wall/steps ~ n^q`` by least squares on
log-log axes. Rows go to ``scaling.csv``. The expected exponent is the
solver's ``expected_cost_exponent`` when it declares one, else that of its
family (:data:`pmbench.solver.FAMILY_COST`): per-step work is linear in n for
every family with O(n) neighbour search, and the event-driven conservative
method is n log n in total (its fitted exponent over 10^3..10^6 is about 1.1).
"""

from __future__ import annotations

import math
import socket
from pathlib import Path

import numpy as np
import pandas as pd

from .runner import DEFAULT_TIMEOUT, result_row, solve
from .solver import expected_cost_exponent
from .store import atomic_write_csv, locked, read_csv

SCALING_FILE = "scaling.csv"


def fit_exponent(ns, times) -> float:
    ns = np.asarray(ns, dtype=float)
    times = np.asarray(times, dtype=float)
    ok = np.isfinite(times) & (times > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(ns[ok]), np.log(times[ok]), 1)[0])


def scaling_study(registry, case, solver, ns, out_dir=None, timeout=DEFAULT_TIMEOUT, progress=None,
                  repeat: int = 1, **params) -> pd.DataFrame:
    """Time one solver on one case over ns; returns one row per n with
    ``attrs["exponent"]`` (total wall time) and ``attrs["exponent_per_step"]``;
    with ``out_dir``, the rows are also stored (:func:`store_scaling`)."""
    frame = measure_scaling(registry, case, solver, ns, timeout=timeout, progress=progress, repeat=repeat, **params)
    if out_dir is not None:
        store_scaling(out_dir, frame)
    return frame


def measure_scaling(registry, case, solver, ns, timeout=DEFAULT_TIMEOUT, progress=None, repeat: int = 1,
                    **params) -> pd.DataFrame:
    """The measurement of :func:`scaling_study`, in this process, storing nothing."""
    case = registry.case(case)
    solver = registry.solver(solver)
    rows = []
    kind, expect = expected_cost_exponent(solver)
    for i, n in enumerate(sorted(ns)):
        best = None
        for _ in range(max(1, repeat)):
            res = solve(registry, case, solver, int(n), timeout=timeout, **params)
            if best is None or (res.ok and res.timing.get("wall_s_min", res.wall_s) < best.timing.get("wall_s_min", best.wall_s)):
                best = res
        row = result_row(case, solver, best)
        row["host"] = socket.gethostname()  # timings compare between rows of one host
        wall = row["wall_s_min"]
        row.update(seconds_per_step=wall / best.steps if best.steps else float("nan"),
                   expected_kind=kind, expected_exponent=expect)
        rows.append(row)
        if progress:
            from .runner import Task

            progress(i + 1, len(ns), Task(case, solver.name, int(n), {}), row)
    frame = pd.DataFrame(rows)
    ok = frame[frame["status"] == "ok"]
    frame["exponent"] = fit_exponent(ok["n"], ok["wall_s_min"])
    frame["exponent_per_step"] = fit_exponent(ok["n"], ok["seconds_per_step"])
    frame.attrs["exponent"] = float(frame["exponent"].iloc[0]) if len(frame) else math.nan
    frame.attrs["exponent_per_step"] = float(frame["exponent_per_step"].iloc[0]) if len(frame) else math.nan
    return frame


def store_scaling(out_dir, frame: pd.DataFrame) -> None:
    """Replace the (case, solver) rows of ``scaling.csv`` in ``out_dir`` by ``frame``'s."""
    if not len(frame):
        return
    case, solver = frame["case"].iloc[0], frame["solver"].iloc[0]
    path = Path(out_dir) / SCALING_FILE
    with locked(out_dir):
        old = read_csv(path) if path.exists() else pd.DataFrame()
        if len(old):
            old = old[~((old["case"] == case) & (old["solver"] == solver))]
        atomic_write_csv(path, pd.concat([old, frame], ignore_index=True))
