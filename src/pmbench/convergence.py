"""Convergence orders from a results table: per (case, solver, variant,
params, field) the least-squares order of the L1 error against n and the last
pairwise order (:func:`pmbench.metrics.convergence_order`), over the ok rows."""

from __future__ import annotations

import pandas as pd

from .metrics import convergence_order

COLUMNS = ["case", "solver", "variant", "params", "field", "order_fit", "order_last", "n_min", "n_max", "runs"]


def convergence_table(results: pd.DataFrame) -> pd.DataFrame:
    """One row per (case, solver, variant, params, field) with the fitted and last pairwise order of L1."""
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
                             runs=len(vals)))
    return pd.DataFrame(rows, columns=COLUMNS)
