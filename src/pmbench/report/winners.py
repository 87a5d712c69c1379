"""Which method wins: for each case and tolerance, the cheapest series to
reach ``L1 <= tol`` of the case's first field, read from the work-precision
data.

The cost of a series to reach ``tol`` is found along its ok runs in order of
n, with time the fastest repeat (``wall_s_min``): at the first n whose error
is at most ``tol``, interpolated in log(time)-log(error) from the n before it
(whose error was above). It is never extrapolated: a series whose finest ok
run is still above ``tol`` has "not reached"; one already below at its
coarsest n costs at most that run (shown "<= t"). An error of exactly 0
(or at round-off) counts as reached at that run's time."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .data import ReportData, across_hosts, error_basis, primary
from .tables import fmt, series_of

TOLERANCES = (1e-2, 1e-3, 1e-4)


@dataclass(frozen=True)
class Cost:
    seconds: float
    upper_bound: bool  # reached at the coarsest n: the true cost may be lower


def cost_to_reach(ns, errs, times, tol: float) -> Cost | None:
    """The interpolated time at which error <= tol (see the module text), or None."""
    pts = sorted((int(n), float(e), float(t)) for n, e, t in zip(ns, errs, times)
                 if math.isfinite(float(e)) and math.isfinite(float(t)) and float(t) > 0)
    prev = None
    for i, (_, e, t) in enumerate(pts):
        if e <= tol:
            if i == 0 or prev is None:
                return Cost(t, True)
            ea, ta = prev
            if e <= 0 or not ea > tol:
                return Cost(t, False)
            s = (math.log(tol) - math.log(ea)) / (math.log(e) - math.log(ea))
            return Cost(math.exp(math.log(ta) + s * (math.log(t) - math.log(ta))), False)
        prev = (e, t)
    return None


def winners(data: ReportData, tolerances=TOLERANCES):
    """Per case: (case, field, basis, hosts note, [per tol: (best label, Cost, runner-up label, ratio) or None])."""
    out = []
    for case in sorted(data.cases):
        f = primary(data, case)
        col = f"l1_{f}"
        ranked = []
        for s in series_of(data, case):
            ok = s.ok
            if col not in ok or not len(ok):
                continue
            errs = np.asarray(pd_num(ok[col]), dtype=float)
            times = np.asarray(pd_num(ok["wall_s_min"] if "wall_s_min" in ok else ok["wall_s"]), dtype=float)
            ranked.append((s.label, ok["n"].to_numpy(), errs, times))
        per_tol = []
        for tol in tolerances:
            reach = sorted(((c.seconds, lab, c) for lab, ns, e, t in ranked
                            if (c := cost_to_reach(ns, e, t, tol)) is not None), key=lambda x: x[0])
            if not reach:
                per_tol.append(None)
                continue
            best = reach[0]
            if len(reach) > 1:
                per_tol.append((best[1], best[2], reach[1][1], reach[1][0] / best[0]))
            else:
                per_tol.append((best[1], best[2], "", float("nan")))
        rows = data.rows(case)
        out.append((case, f, error_basis(rows), "across hosts" if across_hosts(rows) else "", per_tol))
    return out


def pd_num(col):
    import pandas as pd

    return pd.to_numeric(col, errors="coerce")


def winner_cell(entry) -> str:
    if entry is None:
        return "not reached"
    best, cost, runner, ratio = entry
    t = ("≤ " if cost.upper_bound else "") + fmt(cost.seconds, "t")
    if not runner:
        return f"{best}: {t} (the only one)"
    if ratio < 1.05:
        return f"{best}: {t}, tied with {runner}"
    factor = f"{ratio:.1f}" if ratio < 10 else f"{ratio:.0f}"
    return f"{best}: {t}, {factor}× faster than {runner}"
