"""What the report reads, normalised once: the rows of ``results.csv`` with a
verdict each (older folders without verdicts: failed rows are ``unexpected
failure``, ok rows ``no expectation``), one verdict per series (case, solver,
variant, params: ``verdicts.csv`` or derived from the rows), the orders, the
stability and scaling rows, the build and per-case facts of ``meta.json``.

A *series* is the runs of one solver (and variant, and parameters) on one
case over n; its ``series`` label is the solver [variant], with the
parameters appended only where one case has several series of that label."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from .. import build as meta
from ..case.expect import round_off_limit
from ..models import SYSTEMS
from ..store import read_csv, read_results
from ..verdicts import GROUP, NONE, SEVERITY, UNEXPECTED, VERDICTS
from .colors import Palette, label

NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


@dataclass
class ReportData:
    out: Path
    results: pd.DataFrame
    groups: pd.DataFrame
    conv: pd.DataFrame
    stab: pd.DataFrame
    scal: pd.DataFrame
    info: dict
    cases: dict = field(default_factory=dict)
    palette: Palette | None = None
    cache: dict = field(default_factory=dict)  # computed once per build: rows per case, series, verdicts

    def rows(self, case: str) -> pd.DataFrame:
        key = ("rows", case)
        if key not in self.cache:
            self.cache[key] = self.results[self.results["case"] == case]
        return self.cache[key]

    def group_verdicts(self) -> dict:
        """``{(case, solver, variant, params): verdicts.csv record}``."""
        if "groups" not in self.cache:
            self.cache["groups"] = {tuple(str(r[k]) for k in GROUP): r for r in self.groups.to_dict("records")}
        return self.cache["groups"]


def _num_col(frame, col) -> pd.Series:
    if col not in frame:
        return pd.Series(float("nan"), index=frame.index)
    return pd.to_numeric(frame[col], errors="coerce")


def row_verdict(status: str, verdict: str) -> str:
    if verdict in SEVERITY:
        return verdict
    return UNEXPECTED if status != "ok" else NONE


def _with_verdicts(results: pd.DataFrame) -> pd.DataFrame:
    frame = results.copy()
    for col in ("variant", "params", "reason", "host", "verdict", "verdict_detail", "error_basis"):
        if col not in frame:
            frame[col] = ""
        frame[col] = frame[col].astype(object).where(frame[col].notna(), "").astype(str)
    frame["params"] = frame["params"].replace("", "{}")
    frame["verdict"] = [row_verdict(s, v) for s, v in zip(frame["status"], frame["verdict"])]
    frame["n"] = pd.to_numeric(frame["n"], errors="coerce").fillna(0).astype(int)
    return frame


def _series_labels(frame: pd.DataFrame) -> pd.Series:
    """solver [variant], plus the parameters where one case has several series of that label."""
    base = [label(s, v) for s, v in zip(frame["solver"], frame["variant"])]
    out = pd.Series(base, index=frame.index, dtype=object)
    keyed = pd.DataFrame({"case": frame["case"], "base": base, "params": frame["params"]})
    many = keyed.groupby(["case", "base"])["params"].nunique()
    for (case, b), k in many.items():
        if k > 1:
            sel = (keyed["case"] == case) & (keyed["base"] == b)
            out[sel] = [f"{b} {p}" for p in keyed.loc[sel, "params"]]
    return out


def derive_groups(results: pd.DataFrame) -> pd.DataFrame:
    """One verdict per series from its rows: the worst (:data:`pmbench.verdicts.SEVERITY`)."""
    out = []
    for key, g in results.groupby(GROUP, sort=True):
        worst = min(g["verdict"], key=SEVERITY.get)
        details = [d for v, d in zip(g["verdict"], g["verdict_detail"]) if v == worst and d]
        out.append(dict(zip(GROUP, key), verdict=worst, verdict_detail="; ".join(dict.fromkeys(details)),
                        runs=len(g), n_max=int(g["n"].max()), note=""))
    return pd.DataFrame(out, columns=[*GROUP, "verdict", "verdict_detail", "runs", "n_max", "note"])


def _groups(out: Path, results: pd.DataFrame) -> pd.DataFrame:
    derived = derive_groups(results)
    path = out / "verdicts.csv"
    if not path.exists():
        return derived
    stored = read_csv(path)
    if stored.empty or not set(GROUP) <= set(stored.columns):
        return derived
    for col in ("variant", "params", "verdict_detail", "note", "verdict"):
        if col not in stored:
            stored[col] = ""
    stored["params"] = stored["params"].replace("", "{}")
    stored["verdict"] = [v if v in SEVERITY else NONE for v in stored["verdict"]]
    have = set(map(tuple, stored[GROUP].astype(str).to_numpy()))
    missing = derived[[tuple(map(str, k)) not in have for k in derived[GROUP].to_numpy()]]
    merged = pd.concat([stored, missing], ignore_index=True)
    # only series that have rows here
    keys = set(map(tuple, results[GROUP].astype(str).to_numpy()))
    return merged[[tuple(map(str, k)) in keys for k in merged[GROUP].to_numpy()]].reset_index(drop=True)


def _case_meta(results: pd.DataFrame, info: dict) -> dict:
    out = {}
    for case, g in results.groupby("case", sort=True):
        eq = g["equations"].iloc[0] if "equations" in g else ""
        system = SYSTEMS.get(eq)
        fields = list(system.fields) if system else [c[3:] for c in g.columns if c.startswith("l1_")][:1]
        base = {"title": case, "purpose": "", "equations": eq, "fields": fields,
                "totals": list(system.conserved) if system else []}
        base.update({k: v for k, v in info.get(case, {}).items() if v not in (None, "", [])})
        out[case] = base
    return out


def load(out_dir) -> ReportData:
    """Everything the page shows, read from ``out_dir`` (no solver runs)."""
    out = Path(out_dir)
    results = _with_verdicts(read_results(out / "results.csv"))
    results["series"] = _series_labels(results) if len(results) else pd.Series(dtype=object)
    results["failed_at"] = [failure_time(r) if r["status"] != "ok" else float("nan")
                            for r in results.to_dict("records")]
    if (out / "convergence.csv").exists():
        conv = read_csv(out / "convergence.csv")
    else:  # an older folder: the orders from its rows
        from ..orders import convergence_table

        conv = convergence_table(results)
    if len(conv):
        conv["variant"] = conv["variant"].astype(str)
        conv["params"] = conv["params"].replace("", "{}")
    stab = read_results(out / "stability.csv")
    scal = read_csv(out / "scaling.csv") if (out / "scaling.csv").exists() else pd.DataFrame()
    info = meta.load(out)
    if info is None:  # a folder from elsewhere: describe this machine, cases from the registry
        from ..registry import load_registry

        reg = load_registry()
        info = meta.collect("", {n: meta.case_info(c) for n, c in reg.cases.items() if n in set(results["case"])})
    solvers = set(results["solver"]) | set(stab.get("solver", [])) | set(scal.get("solver", []))
    return ReportData(out=out, results=results, groups=_groups(out, results), conv=conv, stab=stab, scal=scal,
                      info=info, cases=_case_meta(results, info.get("cases", {})), palette=Palette(solvers))


# --- facts about rows -----------------------------------------------------------------
def primary(data: ReportData, case: str) -> str:
    fields = data.cases.get(case, {}).get("fields") or ["u"]
    return fields[0]


def error_basis(rows: pd.DataFrame) -> str:
    """The reference an error was measured against ('' for the exact solution)."""
    if "error_basis" not in rows:
        return ""
    vals = sorted({str(v) for v in rows["error_basis"] if str(v) not in ("", "nan", "exact")})
    return "; ".join(vals)


def hosts(rows: pd.DataFrame) -> list[str]:
    if "host" not in rows:
        return []
    return sorted({str(h) for h in rows["host"] if str(h) not in ("", "nan")})


def across_hosts(rows: pd.DataFrame) -> bool:
    return len(hosts(rows)) > 1


def failure_time(row) -> float:
    """When a failed run stopped: the time its reason names, else its ``t``."""
    m = re.search(rf"\bt\s*=\s*({NUM})", str(row.get("reason", "")))
    if m:
        return float(m.group(1))
    try:
        t = float(row.get("t", float("nan")))
    except (TypeError, ValueError):
        return float("nan")
    return t if math.isfinite(t) else float("nan")


STOP_WORDS = {"at", "to", "of", "by", "near", "after", "before", "x", "t", "=", "in", "with", "from", "and"}


def failure_kind(reason: str) -> str:
    """A failure reason as a kind: its words before the first number or
    bracket ('time step collapsed to 1.8e-09 (gap ...) at t = 0.01' -> 'time step collapsed')."""
    if str(reason or "").startswith("time limit"):
        return "time limit exceeded"
    text = re.split(r"[(:;]|[-+]?\.?\d", str(reason or ""), maxsplit=1)[0]
    words = text.split()
    while words and words[-1].lower() in STOP_WORDS:
        words.pop()
    return " ".join(words).strip(" .,") or "failed"


def exact_floor(rows: pd.DataFrame, f: str) -> float:
    """Errors at or below this are round-off: ROUND_OFF times the largest L1 norm of the field."""
    norms = _num_col(rows, f"norm_l1_{f}")
    norm = float(norms.max()) if norms.notna().any() else float("nan")
    return round_off_limit(norm)


def is_round_off(err: float, floor: float) -> bool:
    return math.isfinite(err) and err <= floor


def verdict_counts(groups: pd.DataFrame) -> dict[str, int]:
    have = groups["verdict"].value_counts().to_dict() if len(groups) else {}
    return {v: int(have.get(v, 0)) for v in VERDICTS}


def num(row, col) -> float:
    try:
        v = float(row.get(col, float("nan")))
    except (TypeError, ValueError):
        return float("nan")
    return v
