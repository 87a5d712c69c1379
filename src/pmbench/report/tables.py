"""The numbers of the report's tables, computed from :class:`ReportData` (no
HTML here): one :class:`Series` per (case, solver, variant, params) with its
verdict, error at the finest n, fitted and last pairwise order and cost; the
overview grid; failures and diagnostics grouped per series."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import cached_property

import pandas as pd

from ..verdicts import EXPECTED, SEVERITY
from .data import ReportData, across_hosts, error_basis, exact_floor, failure_kind, failure_time, num, primary

ORDER_GAP = 0.3  # fitted and last pairwise order further apart than this get a note
DIAGNOSTIC_PREFIXES = ("blip_p", "contact_width", "shock_osc_", "wall_rho", "overshoot_", "tv_excess_", "front_rel_error",
                       "at_reference_accuracy")


def fmt(v, kind="g") -> str:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return str(v) if v is not None else ""
    if not math.isfinite(v):
        return ""
    if kind == "e":
        return f"{v:.2e}"
    if kind == "o":
        return f"{v:.2f}"
    if kind == "t":  # a time in seconds, in a readable unit
        if v < 1e-3:
            return f"{v * 1e6:.3g} µs"
        if v < 1:
            return f"{v * 1e3:.3g} ms"
        return f"{v:.3g} s"
    return f"{v:.3g}"


def ns_text(ns) -> str:
    return ", ".join(str(int(n)) for n in sorted(set(ns)))


@dataclass
class Series:
    case: str
    solver: str
    variant: str
    params: str
    label: str
    verdict: str
    detail: str
    note: str
    rows: pd.DataFrame  # sorted by n
    field: str
    floor: float

    @cached_property
    def ok(self) -> pd.DataFrame:
        return self.rows[self.rows["status"] == "ok"]

    @cached_property
    def finest_ok(self):
        ok = self.ok
        return ok.iloc[-1] if len(ok) else None

    @property
    def error(self) -> float:
        fin = self.finest_ok
        return num(fin, f"l1_{self.field}") if fin is not None else float("nan")

    @cached_property
    def exact(self) -> bool:
        """Every ok run's error is round-off."""
        errs = pd.to_numeric(self.ok.get(f"l1_{self.field}", pd.Series(dtype=float)), errors="coerce").dropna()
        return len(errs) > 0 and bool((errs <= self.floor).all())

    @property
    def failed_ns(self) -> list[int]:
        return [int(n) for n in self.rows.loc[self.rows["status"] != "ok", "n"]]


def series_of(data: ReportData, case: str) -> list[Series]:
    key = ("series", case)
    if key in data.cache:
        return data.cache[key]
    rows = data.rows(case)
    f = primary(data, case)
    floor = exact_floor(rows, f)
    verdicts = data.group_verdicts()
    out = []
    for (solver, variant, params), g in rows.groupby(["solver", "variant", "params"], sort=True):
        v = verdicts.get((case, solver, variant, params))
        verdict = str(v["verdict"]) if v is not None else min(g["verdict"], key=SEVERITY.get)
        detail = str(v.get("verdict_detail", "")) if v is not None else ""
        note = str(v.get("note", "")) if v is not None else ""
        out.append(Series(case, solver, variant, params, str(g["series"].iloc[0]), verdict,
                          "" if detail == "nan" else detail, "" if note == "nan" else note,
                          g.sort_values("n"), f, floor))
    data.cache[key] = out
    return out


def orders(data: ReportData, s: Series) -> tuple[float, float]:
    """(fitted, last pairwise) order of the series' primary field."""
    if "orders" not in data.cache:
        c = data.conv
        data.cache["orders"] = {} if not len(c) else {
            (r["case"], r["solver"], str(r["variant"]), str(r["params"]), r["field"]): (float(r["order_fit"]), float(r["order_last"]))
            for r in c.to_dict("records")}
    return data.cache["orders"].get((s.case, s.solver, s.variant, s.params, s.field), (float("nan"), float("nan")))


def order_note(fit: float, last: float) -> str:
    if math.isfinite(fit) and math.isfinite(last) and abs(fit - last) > ORDER_GAP:
        return f"fit and last pair differ by {abs(fit - last):.2f}: not in the asymptotic range"
    return ""


def wall_of(row) -> float:
    """The fastest repeat's wall time (older folders: the one measured)."""
    w = num(row, "wall_s_min")
    return w if math.isfinite(w) else num(row, "wall_s")


def max_drift(s: Series) -> float:
    fin = s.finest_ok
    if fin is None:
        return float("nan")
    vals = [abs(num(fin, c)) for c in s.rows.columns if c.startswith("drift_") and math.isfinite(num(fin, c))]
    return max(vals) if vals else float("nan")


def error_text(s: Series) -> str:
    """The error at the finest ok n, 'exact (round-off)' where it is, with its basis."""
    fin = s.finest_ok
    if fin is None:
        return "no ok run"
    basis = error_basis(s.rows)
    err = s.error
    if not math.isfinite(err):
        return ""
    if err <= s.floor:
        text = "0 (exact)" if err == 0 and not basis else f"{err:.1e} (round-off)"
    else:
        text = fmt(err, "e")
    return text + (f" {basis}" if basis else "")


def failure_summary(s: Series) -> str:
    """'failed at n = 100, 200: time step collapsed at t = 0.0149-0.138' (one clause per failure kind)."""
    failed = s.rows[s.rows["status"] != "ok"]
    parts = []
    for kind, g in failed.groupby(failed["reason"].map(failure_kind), sort=False):
        ts = sorted(t for t in g["failed_at"] if math.isfinite(t)) if "failed_at" in g else []
        when = "" if not ts else (f" at t = {ts[0]:.3g}" if ts[-1] - ts[0] <= 1e-3 * max(abs(ts[-1]), 1e-300)
                                  else f" at t = {ts[0]:.3g} to {ts[-1]:.3g}")
        parts.append(f"failed at n = {ns_text(g['n'])}: {kind}{when}")
    return "; ".join(parts)


def series_detail(s: Series, fit=float("nan"), last=float("nan")) -> str:
    """What a reader needs beside the verdict: the bounds missed, the failures (once, not per n), the note."""
    kept = []
    for part in s.detail.split("; "):
        if re.match(r"failed( at n = [\d, ]+)?: ", part):
            continue  # a failed row's reason: said once by the failure summary
        m = re.match(r"(failed for another reason than '.*?')", part)
        kept.append(m.group(1) if m else part)
    parts = [*kept, failure_summary(s) if s.failed_ns else "", s.note, "" if s.exact else order_note(fit, last)]
    return "; ".join(dict.fromkeys(p for p in parts if p))


def case_table(data: ReportData, case: str):
    """Per series: verdict, what it means, finest n, error, orders, drift, cost."""
    hosts_note = " across hosts" if across_hosts(data.rows(case)) else ""
    headers = ["solver", "verdict", "detail", "n (ok / failed)", f"L1 error of {primary(data, case)} at finest ok n",
               "order (fit)", "order (last pair)", "max |drift|", f"wall [s] (fastest repeat){hosts_note}"]
    rows, classes = [], []
    for s in series_of(data, case):
        fit, last = orders(data, s)
        ok_ns = [int(n) for n in s.ok["n"]]
        n_text = "; ".join(x for x in (f"ok {ns_text(ok_ns)}" if ok_ns else "",
                                       f"failed {ns_text(s.failed_ns)}" if s.failed_ns else "") if x)
        detail = series_detail(s, fit, last)
        fin = s.finest_ok
        at_floor = "round-off" if error_basis(s.rows) else "exact"
        rows.append([s.label, s.verdict, detail, n_text, error_text(s), at_floor if s.exact else fmt(fit, "o"),
                     at_floor if s.exact else fmt(last, "o"), fmt(max_drift(s), "e"),
                     fmt(wall_of(fin), "s") if fin is not None else ""])
        classes.append(s.verdict)
    return headers, rows, classes


@dataclass
class Cell:
    verdict: str
    text: str
    order: str
    variants: list  # (label, verdict) of the solver's other series on the case


def overview(data: ReportData):
    """(cases, solvers, {(case, solver): Cell}): the first series without a variant stands for the solver."""
    cases = sorted(data.cases)
    solvers = sorted(set(data.results["solver"]))
    cells = {}
    for case in cases:
        by_solver: dict[str, list[Series]] = {}
        for s in series_of(data, case):
            by_solver.setdefault(s.solver, []).append(s)
        for solver, ss in by_solver.items():
            ss = sorted(ss, key=lambda s: (s.variant != "", s.params != "{}", s.variant, s.params))
            main = ss[0]
            fit, last = orders(data, main)
            if main.finest_ok is None:
                kinds = sorted({failure_kind(r) for r in main.rows["reason"]})
                text, order = "failed", (kinds[0] if len(kinds) == 1 else f"{len(kinds)} kinds of failure")
            else:
                err = main.error
                ref = bool(error_basis(main.rows))
                text = (("round-off" if ref else "exact") if main.exact else fmt(err, "e")) + (" ref" if ref else "")
                n_ok, n_max = int(main.finest_ok["n"]), int(main.rows["n"].max())
                if n_ok < n_max:
                    text += f" (n={n_ok})"
                order = "" if main.exact else (f"p {fmt(fit, 'o')}" if math.isfinite(fit) else "")
                if not main.exact and math.isfinite(fit) and math.isfinite(last) and abs(fit - last) > ORDER_GAP:
                    order += f" (last {fmt(last, 'o')})"
            cells[(case, solver)] = Cell(main.verdict, text, order,
                                         [(s.label, s.verdict) for s in ss[1:]])
    return cases, solvers, cells


# --- failures and diagnostics, one row per series --------------------------------------
def failure_groups(data: ReportData):
    """(unexpected, expected): rows [case, series, verdict, n, kind, when, reason of the finest n]."""
    unexpected, expected = [], []
    failed = data.results[data.results["status"] != "ok"]
    for (case, series), g in failed.groupby(["case", "series"], sort=True):
        g = g.sort_values("n")
        ts = [failure_time(r) for _, r in g.iterrows()]
        finite = [t for t in ts if math.isfinite(t)]
        if not finite:
            when = "-"
        elif len(finite) == len(ts) and len(ts) > 1 and max(ts) - min(ts) <= 1e-2 * max(abs(max(ts)), 1e-300):
            when = f"{ts[-1]:.3g} at every n"
        else:
            when = ", ".join(f"{t:.3g}" if math.isfinite(t) else "-" for t in ts)
        verdict = min(g["verdict"], key=SEVERITY.get)
        kinds = "; ".join(dict.fromkeys(failure_kind(r) for r in g["reason"][::-1]))
        row = [case, series, verdict, ns_text(g["n"]), kinds, when,
               str(g["reason"].iloc[-1])]
        (expected if (g["verdict"] == EXPECTED).all() else unexpected).append(row)
    return unexpected, expected


FAILURE_HEADERS = ["case", "solver", "verdict", "n", "kind", "stopped at t (per n)", "reason (finest n)"]


def diagnostics_table(data: ReportData, case: str):
    """Per series at its finest ok n: the case-aware diagnostics that have a value."""
    rows = data.rows(case)
    cols = [c for c in sorted(rows.columns) if c.startswith(DIAGNOSTIC_PREFIXES)
            and pd.to_numeric(rows[c], errors="coerce").notna().any()]
    out, classes = [], []
    for s in series_of(data, case):
        fin = s.finest_ok
        if fin is None:
            continue
        out.append([s.label, s.verdict, int(fin["n"])] + [fmt(num(fin, c), "s") for c in cols])
        classes.append(s.verdict)
    return ["solver", "verdict", "n"] + cols, out, classes
