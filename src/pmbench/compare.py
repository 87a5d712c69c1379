"""Baselines and comparisons: ``pmbench baseline save`` and ``pmbench compare``.

A baseline is a folder with a ``results.csv`` (rows with their verdicts),
``verdicts.csv`` and the ``meta.json`` of the build that made it. Saving is
the explicit "bless": rows that fail their expectations are refused unless
forced, so a baseline never locks in a known defect silently — and every
comparison still shows the new rows' verdicts against the exact solution.

A comparison matches rows by (case, solver, variant, n, params) and reports:

* **status**: ok -> failed is a regression, failed -> ok an improvement;
* **accuracy**: each error and drift column, a regression when
  ``new > base (1 + rel) + floor`` with ``floor = 1e-12`` of the exact
  solution's L1 norm (round-off is not a change);
* **order**: the fitted order of a (case, solver, variant, field) falling by
  more than ``order_drop``;
* **time**: ``wall_s_min`` ratios beyond a noise-aware tolerance
  (``max(time_rel, 3 x the larger repeat spread)``), reported always and a
  regression only with ``gate_time``; across machines they are labelled and
  never gate.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from . import build
from .case.expect import ROUND_OFF, round_off_limit
from .orders import convergence_table
from .store import KEY, read_results
from .text import text_table

ERROR_PREFIXES = ("l1_", "l2_", "linf_", "particle_linf_")
DRIFT_PREFIX = "drift_"
ACCURACY_FILES = ("results.csv", "verdicts.csv", "convergence.csv", "meta.json")


class CompareError(Exception):
    """A folder that holds no results, or a baseline that would bless a defect (one sentence)."""


def _rows(folder: Path) -> pd.DataFrame:
    folder = Path(folder)
    if not (folder / "results.csv").exists() and not (folder / "results.csv.log").exists():
        raise CompareError(f"{folder} holds no results.csv (a results folder or a saved baseline)")
    return read_results(folder / "results.csv")


def save_baseline(target, source, force: bool = False) -> tuple[Path, int]:
    """Copy the results of ``source`` to the baseline folder ``target``; returns (target, rows)."""
    from . import verdicts

    source, target = Path(source), Path(target)
    rows = _rows(source)
    if "verdict" in rows:
        bad = rows[rows["verdict"].isin(verdicts.GATING)]
        if len(bad) and not force:
            first = bad.iloc[0]
            raise CompareError(
                f"{len(bad)} rows of {source} fail their expectations (first: {first['case']} {first['solver']} "
                f"n = {int(first['n'])}: {first['verdict']}: {str(first.get('verdict_detail', ''))[:160]}); "
                "fix them, or save anyway with --force")
    if target.resolve() == source.resolve():
        raise CompareError("the baseline folder must differ from the results folder")
    target.mkdir(parents=True, exist_ok=True)
    for name in ACCURACY_FILES:
        if (source / name).exists():
            shutil.copyfile(source / name, target / name)
    from .store import atomic_write_csv

    atomic_write_csv(target / "results.csv", rows)
    return target, len(rows)


@dataclass
class Comparison:
    """What changed from ``base`` to ``new``: one row per change, and the labels of both builds."""

    changes: pd.DataFrame
    base_build: str = ""
    new_build: str = ""
    same_machine: bool = True
    missing: int = 0
    added: int = 0
    notes: list = field(default_factory=list)

    def count(self, kind: str, what: str | None = None) -> int:
        c = self.changes
        sel = c["kind"] == kind
        if what is not None:
            sel &= c["what"] == what
        return int(sel.sum())

    @property
    def regressions(self) -> pd.DataFrame:
        return self.changes[(self.changes["kind"] == "regression") & (self.changes["what"] != "time")]

    def time_regressions(self, ratio: float | None) -> pd.DataFrame:
        c = self.changes
        if ratio is None or not self.same_machine:
            return c.iloc[0:0]
        return c[(c["what"] == "time") & (c["ratio"] > ratio)]


def _f(row, col) -> float:
    try:
        return float(row.get(col, float("nan")))
    except (TypeError, ValueError):
        return float("nan")


def _label(info: dict | None) -> str:
    if not info:
        return "(unknown build)"
    return f"pmbench {info.get('pmbench', '?')}, commit {info.get('commit') or 'none'}, {info.get('machine', '?')}"


def compare(base, new, rel: float = 0.01, order_drop: float = 0.05, time_rel: float = 0.25) -> Comparison:
    """The changes from the rows in folder ``base`` to those in folder ``new``."""
    base, new = Path(base), Path(new)
    b, n = _rows(base), _rows(new)
    binfo, ninfo = build.load(base), build.load(new)
    same_machine = bool(binfo and ninfo and binfo.get("machine") == ninfo.get("machine"))
    bk = {tuple(r[k] if k != "n" else int(r[k]) for k in KEY): r for r in b.to_dict("records")}
    nk = {tuple(r[k] if k != "n" else int(r[k]) for k in KEY): r for r in n.to_dict("records")}
    out = []
    for key in sorted(set(bk) & set(nk), key=str):
        br, nr = bk[key], nk[key]
        ident = dict(case=key[0], solver=key[1], variant=key[2], n=key[3], params=key[4])
        if br["status"] != nr["status"]:
            kind = "regression" if br["status"] == "ok" else "improvement"
            out.append(dict(ident, kind=kind, what="status", column="status", base=br["status"], new=nr["status"],
                            ratio=float("nan"), detail=str(nr.get("reason", "") or br.get("reason", ""))[:200]))
            continue
        if br["status"] != "ok":
            continue
        for col in sorted(c for c in set(br) & set(nr) if c.startswith(ERROR_PREFIXES + (DRIFT_PREFIX,))):
            bv, nv = _f(br, col), _f(nr, col)
            if not (math.isfinite(bv) and math.isfinite(nv)):
                if math.isfinite(bv) != math.isfinite(nv):
                    out.append(dict(ident, kind="regression" if math.isfinite(bv) else "improvement", what="accuracy",
                                    column=col, base=bv, new=nv, ratio=float("nan"), detail="no longer finite"
                                    if math.isfinite(bv) else "now finite"))
                continue
            if col.startswith(DRIFT_PREFIX):
                bv, nv = abs(bv), abs(nv)
                floor = ROUND_OFF
            else:
                field_ = col.split("_", 1)[1] if not col.startswith("particle_linf_") else col[len("particle_linf_"):]
                norm = _f(nr, f"norm_l1_{field_}")
                floor = round_off_limit(norm)
            ratio = nv / bv if bv > 0 else float("inf") if nv > 0 else 1.0
            if nv > bv * (1 + rel) + floor:
                out.append(dict(ident, kind="regression", what="accuracy", column=col, base=bv, new=nv, ratio=ratio,
                                detail=""))
            elif nv < bv * (1 - rel) - floor:
                out.append(dict(ident, kind="improvement", what="accuracy", column=col, base=bv, new=nv, ratio=ratio,
                                detail=""))
        bt, nt = _f(br, "wall_s_min"), _f(nr, "wall_s_min")
        if math.isfinite(bt) and math.isfinite(nt) and bt > 0 and nt > 0:
            spread = max(_f(br, "wall_s_spread"), _f(nr, "wall_s_spread"), 0.0)
            spread = spread if math.isfinite(spread) else 0.0
            tol = max(time_rel, 3.0 * spread)
            ratio = nt / bt
            if ratio > 1 + tol or ratio < 1 / (1 + tol):
                out.append(dict(ident, kind="slower" if ratio > 1 else "faster", what="time", column="wall_s_min",
                                base=bt, new=nt, ratio=ratio,
                                detail=f"tolerance x{1 + tol:.2f}" + ("" if same_machine else "; another machine")))
    out += _order_changes(b, n, order_drop)
    changes = pd.DataFrame(out, columns=["kind", "what", "case", "solver", "variant", "n", "params", "column", "base",
                                         "new", "ratio", "detail"])
    cmp = Comparison(changes, _label(binfo), _label(ninfo), same_machine,
                     missing=len(set(bk) - set(nk)), added=len(set(nk) - set(bk)))
    if not same_machine:
        cmp.notes.append("the two folders come from different machines: time ratios are shown, not judged")
    return cmp


def _order_changes(b: pd.DataFrame, n: pd.DataFrame, drop: float) -> list[dict]:
    out = []
    cb, cn = convergence_table(b), convergence_table(n)
    if cb.empty or cn.empty:
        return out
    keys = ["case", "solver", "variant", "params", "field"]
    m = cb.merge(cn, on=keys, suffixes=("_base", "_new"))
    for _, r in m.iterrows():
        if r["runs_base"] != r["runs_new"]:
            continue  # different resolutions: orders are not comparable
        bo, no = float(r["order_fit_base"]), float(r["order_fit_new"])
        if math.isfinite(bo) and math.isfinite(no) and abs(no - bo) > drop:
            out.append(dict(kind="regression" if no < bo else "improvement", what="order", case=r["case"],
                            solver=r["solver"], variant=r["variant"], n=int(r["n_max_new"]), params=r["params"],
                            column=f"order l1_{r['field']}", base=bo, new=no, ratio=float("nan"), detail=""))
    return out


def render(cmp: Comparison, limit: int = 60) -> str:
    """The comparison as text: the two builds, the counts, then a table of the changes."""
    lines = [f"base: {cmp.base_build}", f"new:  {cmp.new_build}", *cmp.notes]
    c = cmp.changes
    counts = []
    for what in ("status", "accuracy", "order"):
        counts.append(f"{what}: {cmp.count('regression', what)} regressions, {cmp.count('improvement', what)} improvements")
    counts.append(f"time: {cmp.count('slower')} slower, {cmp.count('faster')} faster")
    lines.append("; ".join(counts))
    if cmp.missing or cmp.added:
        lines.append(f"{cmp.missing} rows only in the base, {cmp.added} only in the new results (not compared)")
    if len(c):
        order = {"regression": 0, "slower": 1, "improvement": 2, "faster": 3}
        c = c.assign(_o=c["kind"].map(order)).sort_values(["_o", "what", "case", "solver", "variant", "n"])
        rows = [(r.kind, r.what, r.case, r.solver + (f"[{r.variant}]" if r.variant else ""), r.n, r.column,
                 _fmt(r.base), _fmt(r.new), "" if not math.isfinite(r.ratio) else f"{r.ratio:.3g}", r.detail)
                for r in c.head(limit).itertuples()]
        lines.append(text_table(rows, ("kind", "what", "case", "solver", "n", "column", "base", "new", "ratio", "detail")))
        if len(c) > limit:
            lines.append(f"... and {len(c) - limit} more changes")
    else:
        lines.append("no change beyond the tolerances")
    return "\n".join(lines)


def _fmt(v) -> str:
    if isinstance(v, str):
        return v
    try:
        return f"{float(v):.3e}"
    except (TypeError, ValueError):
        return str(v)
