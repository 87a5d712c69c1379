"""The report ``pmbench run`` writes: ``index.html`` (one self-contained page,
PNG figures embedded, no script, nothing fetched) and ``index.md`` (the same
content, figures in ``figures/``), built only from the output folder's CSV
files, stored profiles and ``meta.json`` — so ``pmbench report DIR`` rebuilds
the same page without running a solver.

The page, top to bottom: the verdict (counts of every verdict kind, the
build), the table of contents, the case x solver overview (cells link to the
cases), which method is cheapest to reach each tolerance, one section per
case (its series with verdicts, errors, both orders and cost; profiles;
convergence, work-precision and conservation), stability maps, cost scaling,
failures grouped per series, and how to read it all."""

from __future__ import annotations

from pathlib import Path

from ..store import atomic_write_bytes, atomic_write_text
from .data import ReportData, across_hosts, error_basis, load, primary
from .figcache import KEYS_FILE, FigureCache
from .page import Page, Verdict
from .sections import (about_section, case_anchor, failures_section, floor_of, headline, overview_section,
                       scaling_section, stability_section, winners_section)
from .tables import case_table, diagnostics_table

__all__ = ["build_report"]


def case_section(page: Page, data: ReportData, case: str):
    c = data.cases[case]
    rows = data.rows(case)
    page.h(3, f"{case}: {c.get('title', case)}", case_anchor(case))
    if c.get("purpose"):
        page.p(c["purpose"])
    basis = error_basis(rows)
    if basis:
        page.p(f"Errors of this case are measured {basis}: they include the reference's own error.", "basis")
    headers, trs, classes = case_table(data, case)
    page.table(headers, [[r[0], Verdict(r[1]), *r[2:]] for r in trs], classes)
    fields = c.get("fields") or [primary(data, case)]
    t_end = c.get("t_end")
    page.img(f"profile-{case}", f"{case}: each series at its finest ok n against the "
             + ("reference" if basis else "exact") + " solution; failed runs apart, at the time they stopped",
             "profile_figure", rows, fields, data.palette, profiles=True, t_end=t_end, reference=basis)
    page.img(f"errors-{case}", f"{case}: L1 error against n and against wall time; drift of the conserved totals",
             "convergence_figure", rows, primary(data, case), data.palette, profiles=True,
             totals=c.get("totals") or [], floor=floor_of(data, case), basis=basis, across_hosts=across_hosts(rows))
    dh, drows, dclasses = diagnostics_table(data, case)
    if len(dh) > 3 and drows:
        page.details(f"Diagnostics at the finest ok n ({len(drows)} series)")
        page.table(dh, drows, dclasses)
        page.end_details()


def lay_out(page: Page, data: ReportData):
    """Every block of the page, top to bottom."""
    headline(page, data)
    overview_section(page, data)
    winners_section(page, data)
    page.h(2, "Cases", "cases")
    links = "".join(f'<a href="#{case_anchor(c)}">{c}</a>' for c in sorted(data.cases))
    page.add("raw", f'<nav class="cases">{links}</nav>', "")
    for case in sorted(data.cases):
        case_section(page, data, case)
    stability_section(page, data)
    scaling_section(page, data)
    failures_section(page, data)
    about_section(page, data)


def build_report(out_dir, jobs: int | None = None) -> Path:
    """Write index.html, index.md and figures/ in out_dir from its CSV files,
    stored profiles and ``meta.json`` (no solver runs); figures are drawn in
    ``jobs`` processes (default: cores; the main one among them) while the
    page is laid out."""
    out = Path(out_dir)
    data = load(out)
    with Page(title="pmbench report", out_dir=out, jobs=jobs) as page:  # figures are drawn as they are added
        lay_out(page, data)
        page.render_images()
    figdir = out / "figures"
    figdir.mkdir(exist_ok=True)
    keep = {KEYS_FILE}
    for name, png in page.images.items():
        path = figdir / f"{name}.png"
        if not path.exists() or path.read_bytes() != png:
            atomic_write_bytes(path, png)
        keep.add(path.name)
    for stale in figdir.iterdir():
        if stale.is_file() and stale.name not in keep:
            stale.unlink()
    FigureCache(out).save(page.keys)
    atomic_write_text(out / "index.md", page.markdown())
    atomic_write_text(out / "index.html", page.html())
    return out / "index.html"
