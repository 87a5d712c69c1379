"""Convergence orders from a results table: per (case, solver, variant,
params, field) the least-squares order of the L1 error against n and the last
pairwise order (:func:`pmbench.metrics.convergence_order`), over the ok rows;
and, where profiles are stored at every n (cases without an analytic
solution), the self-convergence order from the three finest resolutions
n1 < n2 < n3 (Richardson): ``p = log(d12/d23) / log(n2/n1)`` with
``d12 = ||u_n1 - u_n2||_1`` and ``d23 = ||u_n2 - u_n3||_1`` on a common fine grid."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .metrics import convergence_order

COLUMNS = ["case", "solver", "variant", "params", "field", "order_fit", "order_last", "n_min", "n_max", "runs",
           "order_self"]


def _field_on(profile: dict, field: str, grid: np.ndarray) -> np.ndarray | None:
    """A run's own field on the grid: piecewise constant on its cells, else linear between its particles."""
    x = profile.get("particle_x")
    v = profile.get(f"particle_{field}")
    if x is None or v is None or len(x) == 0:
        return None
    if "cell_edges" in profile:
        edges = np.asarray(profile["cell_edges"], dtype=float)
        i = np.clip(np.searchsorted(edges, grid, side="right") - 1, 0, len(edges) - 2)
        return np.asarray(v, dtype=float)[i]
    order = np.argsort(x, kind="stable")
    return np.interp(grid, np.asarray(x, dtype=float)[order], np.asarray(v, dtype=float)[order])


def self_convergence_order(profiles: list[tuple[int, dict]], field: str, domain) -> float:
    """Richardson's order from the three finest (n, profile) pairs (NaN if fewer or degenerate)."""
    profiles = sorted(profiles, key=lambda p: p[0])[-3:]
    if len(profiles) < 3:
        return float("nan")
    (n1, p1), (n2, p2), (n3, p3) = profiles
    a, b = domain
    m = max(10_000, 20 * n3)
    grid = a + (b - a) * (np.arange(m) + 0.5) / m
    u = [_field_on(p, field, grid) for p in (p1, p2, p3)]
    if any(v is None for v in u):
        return float("nan")
    d12 = float(np.sum(np.abs(u[0] - u[1]))) * (b - a) / m
    d23 = float(np.sum(np.abs(u[1] - u[2]))) * (b - a) / m
    if not (d12 > 0 and d23 > 0) or n2 <= n1:
        return float("nan")
    return float(np.log(d12 / d23) / np.log(n2 / n1))


def convergence_table(results: pd.DataFrame, out_dir=None, domains: dict | None = None) -> pd.DataFrame:
    """One row per (case, solver, variant, params, field) with the fitted and last
    pairwise order of L1; with ``out_dir`` (its stored profiles) and ``domains``
    (case -> (a, b)), the self-convergence order where profiles exist at three n."""
    rows = []
    if results.empty:
        return pd.DataFrame(columns=COLUMNS)
    l1 = sorted(c for c in results.columns if c.startswith("l1_"))
    for (case, solver, variant, params), g in results.groupby(["case", "solver", "variant", "params"], sort=True):
        g = g[g["status"] == "ok"]
        for col in l1:
            vals = g[["n", col]].apply(pd.to_numeric, errors="coerce").dropna()
            if vals.empty:
                continue
            fit, last = convergence_order(vals["n"].to_numpy(), vals[col].to_numpy())
            rows.append(dict(case=case, solver=solver, variant=variant, params=params, field=col[3:],
                             order_fit=fit, order_last=last, n_min=int(vals["n"].min()), n_max=int(vals["n"].max()),
                             runs=len(vals), order_self=float("nan")))
    frame = pd.DataFrame(rows, columns=COLUMNS)
    if out_dir is not None and domains:
        frame = _with_self_orders(frame, results, out_dir, domains)
    return frame


def _with_self_orders(frame, results, out_dir, domains):
    from .store import load_profile

    for (case, solver, variant, params), g in results[results["status"] == "ok"].groupby(
            ["case", "solver", "variant", "params"], sort=True):
        if case not in domains or len(g) < 3:
            continue
        profs = [(int(r["n"]), load_profile(out_dir, r)) for _, r in g.iterrows()]
        profs = [(n, p) for n, p in profs if p is not None]
        if len(profs) < 3:
            continue
        sel = (frame["case"] == case) & (frame["solver"] == solver) & (frame["variant"] == variant) & (frame["params"] == params)
        fields = [c[len("particle_"):] for c in profs[0][1] if c.startswith("particle_") and c != "particle_x"]
        for f in fields:
            order = self_convergence_order(profs, f, domains[case])
            here = sel & (frame["field"] == f)
            if here.any():
                frame.loc[here, "order_self"] = order
            else:
                frame.loc[len(frame)] = dict(case=case, solver=solver, variant=variant, params=params, field=f,
                                             order_fit=float("nan"), order_last=float("nan"),
                                             n_min=int(g["n"].min()), n_max=int(g["n"].max()), runs=len(g),
                                             order_self=order)
    return frame
