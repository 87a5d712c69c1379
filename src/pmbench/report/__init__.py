"""The report ``pmbench run`` writes: ``index.html`` (one self-contained page,
PNG images embedded) and ``index.md`` (the same content, images in
``figures/``), built only from the output directory's CSV files, stored
profiles and ``meta.json`` — so ``pmbench report DIR`` rebuilds the same page
without running a solver."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from ..models import SYSTEMS
from ..store import atomic_write_bytes, atomic_write_text, read_csv, read_results
from .. import build as meta
from .colors import Palette, label
from .page import Page

METRICS_NOTE = (
    "Errors are L1 norms against the exact solution at t_end. For a particle method the solver's own "
    "reconstruction between particles is compared with the exact solution on a uniform grid of "
    "max(10^4, 20 n) points. A grid method (the finite-volume baseline) is compared cell by cell with the "
    "exact cell averages of the conserved variables: its values are averages, and comparing them with "
    "point values would overstate a shock cell's error by 25-50%. Drift is (Q(t) - Q(0) - boundary inflow) "
    "divided by the scale of the total. The order is the least-squares slope of log error against log n. "
    "Wall time excludes numba compilation (every solver is warmed up first)."
)


def _fmt(v, kind="g"):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if kind == "e":
        return f"{v:.2e}"
    if kind == "s":
        return f"{v:.3g}"
    if kind == "o":
        return f"{v:.2f}"
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def _case_meta(results, info):
    out = {}
    for case, g in results.groupby("case", sort=True):
        eq = g["equations"].iloc[0] if "equations" in g else ""
        sysm = SYSTEMS.get(eq)
        base = {"title": case, "purpose": "", "equations": eq,
                "fields": list(sysm.fields) if sysm else [], "totals": list(sysm.conserved) if sysm else []}
        base.update(info.get(case, {}))
        out[case] = base
    return out


def summary_rows(results: pd.DataFrame, convergence: pd.DataFrame, cases: dict):
    """One row per case x solver x variant: status at the finest n, its error,
    the fitted order, the largest drift, wall time, particle-steps per second."""
    rows, classes = [], []
    for (case, solver, variant), g in results.groupby(["case", "solver", "variant"], sort=True):
        g = g.sort_values("n")
        fin = g.iloc[-1]
        fields = cases.get(case, {}).get("fields") or [c[3:] for c in g.columns if c.startswith("l1_")][:1]
        primary = fields[0] if fields else ""
        order = float("nan")
        if len(convergence):
            m = convergence[(convergence["case"] == case) & (convergence["solver"] == solver)
                            & (convergence["variant"] == variant) & (convergence["field"] == primary)]
            if len(m):
                order = float(m["order_fit"].iloc[0])
        drifts = [abs(float(fin[c])) for c in g.columns if c.startswith("drift_") and pd.notna(fin[c])]
        nfail = int((g["status"] != "ok").sum())
        if fin["status"] == "ok":
            status = "ok" if nfail == 0 else f"ok at n={int(fin['n'])}; failed at {nfail} smaller n"
        else:
            status = f"FAILED: {fin['reason']}"
        err = float(fin.get(f"l1_{primary}", float("nan")))
        errs = pd.to_numeric(g.loc[g["status"] == "ok", f"l1_{primary}"], errors="coerce").dropna() if f"l1_{primary}" in g else []
        exact = len(errs) > 0 and float(max(errs)) < ROUND_OFF
        rows.append([
            case, label(solver, variant), status, int(fin["n"]),
            (_fmt(err, "e") + f" ({primary})") if math.isfinite(err) else "",
            "exact" if exact else _fmt(order, "o"), _fmt(max(drifts) if drifts else float("nan"), "e"),
            _fmt(float(fin["wall_s"]), "s"), _fmt(float(fin["particle_steps_per_s"]), "e"),
        ])
        classes.append("failed" if fin["status"] != "ok" else ("partial" if nfail else ""))
    headers = ["case", "solver", "status (finest n)", "finest n", "L1 error", "order", "max |drift|", "wall [s]",
               "particle-steps/s"]
    return headers, rows, classes


ROUND_OFF = 1e-12  # errors below this at every n are round-off: no order to fit
DIAGNOSTIC_PREFIXES = ("blip_p", "wall_rho", "overshoot_", "tv_excess_", "front_rel_error")


def diagnostics_table(results: pd.DataFrame, case: str):
    """Per solver at its finest n: the case-aware diagnostics that have a value."""
    rows = results[results["case"] == case]
    cols = [c for c in sorted(results.columns) if c.startswith(DIAGNOSTIC_PREFIXES)
            and pd.to_numeric(rows[c], errors="coerce").notna().any()]
    out = []
    for (solver, variant), g in rows.groupby(["solver", "variant"], sort=True):
        fin = g.sort_values("n").iloc[-1]
        out.append([label(solver, variant), int(fin["n"])] + [_fmt(pd.to_numeric(fin[c], errors="coerce"), "s") for c in cols])
    return ["solver", "n"] + cols, out


def build_report(out_dir, jobs: int | None = None) -> Path:
    """Write index.html, index.md and figures/ in out_dir from its CSV files,
    stored profiles and ``meta.json`` (no solver runs); figures are drawn in
    ``jobs`` processes (default: cores)."""
    out = Path(out_dir)
    from ..orders import convergence_table

    results = read_results(out / "results.csv")
    conv = read_csv(out / "convergence.csv") if (out / "convergence.csv").exists() else convergence_table(results)
    stab = read_results(out / "stability.csv")
    scal = read_csv(out / "scaling.csv") if (out / "scaling.csv").exists() else pd.DataFrame()
    info = meta.load(out)
    if info is None:  # a directory from elsewhere: describe this machine, cases from the registry
        from ..registry import load_registry

        reg = load_registry()
        info = meta.collect("", {n: meta.case_info(c) for n, c in reg.cases.items() if n in set(results.get("case", []))})
    cases = _case_meta(results, info.get("cases", {}))
    palette = Palette(set(results.get("solver", [])) | set(stab.get("solver", [])) | set(scal.get("solver", [])))
    page = Page(title="pmbench report")

    page.h1("pmbench report")
    page.meta([("pmbench", info.get("pmbench", "")), ("git commit", info.get("commit", "") or "none"),
               ("date", info.get("date", "")), ("machine", info.get("machine", "")),
               ("Python / numba / numpy", f"{info.get('python', '')} / {info.get('numba', '')} / {info.get('numpy', '')}"),
               ("commands", "; ".join(info.get("commands", [])) or info.get("command", "") or "(unknown)")])
    page.p(METRICS_NOTE)

    page.h2("Summary", anchor="summary")
    headers, rows, classes = summary_rows(results, conv, cases)
    page.table(headers, rows, classes)
    failed = results[results["status"] != "ok"]
    if len(failed):
        page.p(f"{len(failed)} of {len(results)} runs failed; each failure is a result with its reason and the time reached.")

    page.h2("Cases", anchor="cases")
    for case in sorted(cases):
        c = cases[case]
        page.h3(f"{case}: {c.get('title', case)}", anchor=f"case-{case}")
        if c.get("purpose"):
            page.p(c["purpose"])
        fields = c.get("fields") or []
        primary = fields[0] if fields else "u"
        dh, drows = diagnostics_table(results, case)
        if len(dh) > 2:
            page.h4("Diagnostics at the finest n")
            page.table(dh, drows, [""] * len(drows))
        page.h4("Profiles at the finest n")
        page.img(f"profile-{case}", f"{case}: profiles against the exact solution",
                 "profile_figure", results, case, fields, palette, profiles=True)
        page.h4("Convergence, work-precision and conservation")
        page.img(f"convergence-{case}", f"{case}: error against n and against wall time; drift of the totals over time",
                 "convergence_figure", results, case, primary, palette, c.get("totals") or ["mass"], profiles=True)

    page.h2("Stability maps", anchor="stability")
    if len(stab):
        stab_fam = stab.copy()
        for family, gf in stab_fam.groupby("family", sort=True):
            page.h3(f"family {family}")
            for (solver, case, param), _ in gf.groupby(["solver", "case", "param"], sort=True):
                page.img(f"stability-{solver}-{case}-{param}", f"stability of {solver} on {case} over {param} and n",
                         "stability_figure", stab, solver, case, param)
    else:
        page.p("No stability map in this directory (pmbench stability CASE --solver S --cfl ... --n ...).")

    page.h2("Cost scaling", anchor="scaling")
    if len(scal):
        page.img("scaling", "wall time against n", "scaling_figure", scal, palette)
        srows = []
        for (case, solver), g in scal.groupby(["case", "solver"], sort=True):
            srows.append([case, solver, " ".join(str(int(n)) for n in sorted(g["n"])), _fmt(float(g["exponent"].iloc[0]), "o"),
                          _fmt(float(g["exponent_per_step"].iloc[0]), "o"),
                          f"{g['expected_exponent'].iloc[0]:g} ({g['expected_kind'].iloc[0]})"])
        page.table(["case", "solver", "n", "exponent (total)", "exponent (per step)", "expected"], srows, [""] * len(srows))
    else:
        page.p("No scaling study in this directory (pmbench scaling CASE --solver S --n 1000 10000 ...).")

    if len(failed):
        page.h2("Failures", anchor="failures")
        frows = [[r["case"], label(r["solver"], r["variant"]), int(r["n"]), r["reason"], _fmt(float(r["t"]), "s")]
                 for _, r in failed.sort_values(["case", "solver", "variant", "n"]).iterrows()]
        page.table(["case", "solver", "n", "reason", "t reached"], frows, ["failed"] * len(frows))

    page.render_images(out, jobs=jobs)
    figdir = out / "figures"
    figdir.mkdir(exist_ok=True)
    keep = set()
    for name, data in page.images.items():
        atomic_write_bytes(figdir / f"{name}.png", data)
        keep.add(f"{name}.png")
    for stale in figdir.glob("*.png"):
        if stale.name not in keep:
            stale.unlink()
    atomic_write_text(out / "index.md", page.markdown())
    atomic_write_text(out / "index.html", page.html())
    return out / "index.html"
