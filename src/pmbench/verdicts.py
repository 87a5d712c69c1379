"""Verdicts: each row and each (case, solver, variant) judged against the
case's expectations (:mod:`pmbench.case.expect`).

Row verdicts:

* ``pass``: ok, and every bound that applies at this n holds (``exact`` and
  ``drift`` at every n; ``l1``, ``linf``, ``max``, ``min`` at the finest
  default n);
* ``fails expectation``: ok, but a bound does not hold (the detail names it,
  measured against wanted);
* ``expected failure``: failed, and the reason contains the expected text;
* ``unexpected failure``: failed without an expected failure, or for another reason;
* ``unexpected pass``: ok although a failure was expected;
* ``no expectation``: ok, and the case declares nothing for this solver and variant.

The verdict of a (case, solver, variant) is the worst of its rows
(:data:`SEVERITY`) together with its convergence orders (``order``,
``order_last``, fitted over the rows at the case's default resolutions, and
judged only when all of them ran ok). :data:`GATING` verdicts make
``pmbench run`` exit 1.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd

from .case.expect import round_off_limit
from .metrics import convergence_order

PASS, EXPECTED, UNEXPECTED, FAILS, UNEXPECTED_PASS, NONE = (
    "pass", "expected failure", "unexpected failure", "fails expectation", "unexpected pass", "no expectation")
VERDICTS = (PASS, EXPECTED, UNEXPECTED, FAILS, UNEXPECTED_PASS, NONE)
GATING = (UNEXPECTED, FAILS)
SEVERITY = {UNEXPECTED: 0, FAILS: 1, UNEXPECTED_PASS: 2, NONE: 3, PASS: 4, EXPECTED: 5}
GROUP = ["case", "solver", "variant", "params"]


def _num(row, col) -> float:
    try:
        return float(row.get(col, float("nan")))
    except (TypeError, ValueError):
        return float("nan")


def _g(v: float) -> str:
    return f"{v:.3g}"


def row_problems(case, exp, row) -> list[str]:
    """The bounds an ok row misses (empty: it passes)."""
    out = []
    n = int(row["n"])
    finest = n == max(case.run.resolutions)
    if exp.exact:
        for f in case.fields:
            err, norm = _num(row, f"l1_{f}"), _num(row, f"norm_l1_{f}")
            limit = round_off_limit(norm)
            if not err <= limit:
                out.append(f"l1_{f} {_g(err)} is not round-off (> {_g(limit)}) at n = {n}")
    for total in case.system.conserved:
        bound = exp.drift_bound(total)
        if bound is not None:
            d = _num(row, f"drift_{total}")
            if not abs(d) <= bound:
                out.append(f"|drift_{total}| {_g(abs(d))} > {_g(bound)} at n = {n}")
    if finest:
        for key in ("l1", "linf"):
            for f, bound in getattr(exp, key).items():
                v = _num(row, f"{key}_{f}")
                if not v <= bound:
                    out.append(f"{key}_{f} {_g(v)} > {_g(bound)} at n = {n}")
        for col, bound in exp.max.items():
            v = _num(row, col)
            if not v <= bound:
                out.append(f"{col} {_g(v)} > {_g(bound)} at n = {n}")
        for col, bound in exp.min.items():
            v = _num(row, col)
            if not v >= bound:
                out.append(f"{col} {_g(v)} < {_g(bound)} at n = {n}")
    return out


def judge_row(case, row) -> tuple[str, str]:
    """(verdict, detail) of one results row."""
    exp = case.expectation(row["solver"], row.get("variant", "") or "")
    failed = row["status"] != "ok"
    reason = str(row.get("reason", ""))
    if exp is None or exp.empty:
        return (UNEXPECTED, f"failed at n = {int(row['n'])}: {reason}") if failed else (NONE, "")
    if exp.fails is not None:
        wanted = " or ".join(repr(f) for f in exp.fails)
        if not failed:
            return UNEXPECTED_PASS, f"expected a failure ({wanted}) but the run finished ok at n = {int(row['n'])}"
        if any(f.lower() in reason.lower() for f in exp.fails):
            return EXPECTED, ""
        return UNEXPECTED, f"failed for another reason than {wanted} at n = {int(row['n'])}: {reason}"
    if failed:
        return UNEXPECTED, f"failed at n = {int(row['n'])}: {reason}"
    problems = row_problems(case, exp, row)
    return (FAILS, "; ".join(problems)) if problems else (PASS, "")


def order_problems(case, exp, rows: pd.DataFrame) -> list[str]:
    """The order bounds a group misses, judged over the default resolutions when all ran ok."""
    if not (exp.order or exp.order_last):
        return []
    ns = set(case.run.resolutions)
    at = rows[rows["n"].astype(int).isin(ns)]
    if set(at["n"].astype(int)) != ns or (at["status"] != "ok").any():
        return []
    out = []
    for key in ("order", "order_last"):
        for f, bound in getattr(exp, key).items():
            fit, last = convergence_order(at["n"].to_numpy(dtype=float), pd.to_numeric(at[f"l1_{f}"], errors="coerce").to_numpy())
            v = fit if key == "order" else last
            if not v >= bound:
                out.append(f"{'order' if key == 'order' else 'last pairwise order'} of l1_{f} {v:.2f} < {bound:g}")
    return out


def judge(results: pd.DataFrame, cases: dict, own_params: dict | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The results with ``verdict`` and ``verdict_detail`` for the rows of known
    cases (other rows keep theirs), and one row per (case, solver, variant, params).

    Expectations judge a case's own settings: with ``own_params`` mapping
    (case, solver, variant) to the params text of those settings, a group run
    with other parameters (``--param``) is ``no expectation``."""
    frame = results.copy()
    if "verdict" not in frame:
        frame["verdict"] = ""
    if "verdict_detail" not in frame:
        frame["verdict_detail"] = ""
    frame["verdict"] = frame["verdict"].astype(object)
    frame["verdict_detail"] = frame["verdict_detail"].astype(object)
    groups = []
    if frame.empty:
        return frame, pd.DataFrame(columns=[*GROUP, "verdict", "verdict_detail", "runs", "n_max", "note"])
    for key, g in frame.groupby(GROUP, sort=True):
        case = cases.get(key[0])
        if case is None:
            verdicts = [str(v) for v in g["verdict"] if str(v) in SEVERITY]
            details = [str(d) for d in g["verdict_detail"] if str(d)]
            worst = min(verdicts, key=SEVERITY.get) if verdicts else NONE
            groups.append(dict(zip(GROUP, key), verdict=worst, verdict_detail="; ".join(details[:3]), runs=len(g),
                               n_max=int(g["n"].max()), note=""))
            continue
        own = (own_params or {}).get(tuple(key[:3]))
        explored = own is not None and key[3] != own
        judged = []
        for idx, row in g.sort_values("n", ascending=False).iterrows():  # details name the finest n first
            v, d = (NONE, f"run with other parameters than the case's own ({key[3]})") if explored else judge_row(case, row)
            frame.at[idx, "verdict"], frame.at[idx, "verdict_detail"] = v, d
            judged.append((v, d))
        worst = min((v for v, _ in judged), key=SEVERITY.get)
        exp = None if explored else case.expectation(key[1], key[2])
        problems = order_problems(case, exp, g) if exp is not None and worst in (PASS, FAILS) else []
        if problems:
            worst = FAILS
        details = problems + _merge_by_n([d for v, d in judged if v == worst and d])
        if len(details) > 2:
            details = details[:2] + [f"and {len(details) - 2} more"]
        groups.append(dict(zip(GROUP, key), verdict=worst, verdict_detail="; ".join(details)[:1000],
                           runs=len(g), n_max=int(g["n"].max()), note=exp.note if exp is not None else ""))
    return frame, pd.DataFrame(groups)


def _merge_by_n(details: list[str]) -> list[str]:
    """Details that differ only in their n, said once: 'failed at n = 40, 80: reason'."""
    merged: dict[tuple, list[int]] = {}
    for d in details:
        for part in d.split("; "):
            m = re.match(r"^(.*?)at n = (\d+)(.*)$", part)
            key = (m.group(1), m.group(3)) if m else (part, None)
            merged.setdefault(key, [])
            if m:
                merged[key].append(int(m.group(2)))
    out = []
    for (head, tail), ns in merged.items():
        out.append(head if tail is None else f"{head}at n = {', '.join(map(str, sorted(set(ns))))}{tail}")
    return out


def counts(groups: pd.DataFrame) -> dict[str, int]:
    """How many (case, solver, variant) have each verdict, in the order of :data:`VERDICTS`."""
    have = groups["verdict"].value_counts().to_dict() if len(groups) else {}
    return {v: int(have.get(v, 0)) for v in VERDICTS}


def summary_line(groups: pd.DataFrame) -> str:
    c = counts(groups)
    parts = [f"{c[v]} {v}" for v in VERDICTS if c[v] or v in GATING]
    return f"verdicts of {len(groups)} (case, solver, variant): " + ", ".join(parts)


def gate_fails(groups: pd.DataFrame) -> bool:
    return bool(len(groups)) and bool(np.isin(groups["verdict"], GATING).any())
