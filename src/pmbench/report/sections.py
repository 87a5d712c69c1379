"""The page's sections other than the cases: the verdict header (first
block of the body), the table of contents, the case x solver overview, which
method wins, stability maps, cost scaling, failures, and how to read it."""

from __future__ import annotations

import math

from ..verdicts import FAILS, UNEXPECTED, UNEXPECTED_PASS, VERDICTS
from .colors import VERDICT_NOTE
from .data import ReportData, error_basis, exact_floor, failure_kind, failure_time, num, primary, verdict_counts
from .page import TOP, Link, Page, Verdict, chip, esc
from .tables import FAILURE_HEADERS, failure_groups, overview
from .winners import TOLERANCES, winner_cell, winners

SECTIONS = [("overview", "Overview"), ("winners", "Which method wins"), ("cases", "Cases"),
            ("stability", "Stability maps"), ("scaling", "Cost scaling"), ("failures", "Failures"),
            ("about", "How to read this page")]


def case_anchor(case: str) -> str:
    return "case-" + "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in case)


def _plural(k, word):
    return f"{k} {word}" + ("" if k == 1 else "s")


def build_line(info: dict) -> str:
    commit = info.get("commit", "") or "no git commit"
    return (f"pmbench {info.get('pmbench', '?')} · commit {commit} · {info.get('date', '')} · "
            f"{info.get('machine', '')} · Python {info.get('python', '')}, numba {info.get('numba', '')}, "
            f"numpy {info.get('numpy', '')}")


def headline(page: Page, data: ReportData):
    """The verdict: what needs attention, the counts of every verdict kind, the build."""
    c = verdict_counts(data.groups)
    total = len(data.groups)
    gating = c[UNEXPECTED] + c[FAILS]
    if gating:
        title = (f"{_plural(c[UNEXPECTED], 'unexpected failure')} and {c[FAILS]} failing an expectation, "
                 f"of {total} series: the gate fails")
        cls = "gate-fail"
    elif c[UNEXPECTED_PASS]:
        title = f"No unexpected failure, but {c[UNEXPECTED_PASS]} unexpected pass of {total} series"
        cls = "gate-pass"
    else:
        title = f"No unexpected failure and every bound met, in {total} series: the gate passes"
        cls = "gate-pass"
    res = data.results
    failed = res[res["status"] != "ok"]
    designed = int((failed["verdict"] == "expected failure").sum())
    counts = " ".join(chip(v, f"{c[v]} {v}") for v in VERDICTS)
    runs = (f"series = case × solver × variant over its n; {len(res)} runs, {len(failed)} failed "
            f"({designed} as designed)")
    html = (f'<header class="verdict" id="{TOP}"><h1 class="{cls}" id="verdict-line">{esc(title)}</h1>'
            f'<div class="counts">{counts}</div><div class="build">{esc(runs)}</div>'
            f'<div class="build" id="build">{esc(build_line(data.info))}</div></header>')
    md = f"# {title}\n\n" + ", ".join(f"{c[v]} {v}" for v in VERDICTS) + f"\n\n{runs}\n\n{build_line(data.info)}\n"
    page.add("raw", html, md)
    attention = data.groups[data.groups["verdict"].isin([UNEXPECTED, FAILS, UNEXPECTED_PASS])]
    if len(attention):
        from .colors import label

        items = [f'<a href="#{case_anchor(r["case"])}">{esc(r["case"])}: {esc(label(r["solver"], r["variant"]))}</a>'
                 for r in attention.sort_values(["case", "solver", "variant"]).to_dict("records")]
        more = f" and {len(items) - 14} more" if len(items) > 14 else ""
        page.add("raw", f'<p class="attention"><b>Needs attention:</b> {", ".join(items[:14])}{more}.</p>', "")
    links = "".join(f'<a href="#{a}">{esc(t)}</a>' for a, t in SECTIONS)
    page.add("raw", f'<nav class="toc">{links}</nav>', "")


def overview_section(page: Page, data: ReportData):
    page.h(2, "Overview: case × solver", "overview")
    legend = " ".join(f'<span title="{esc(VERDICT_NOTE[v])}">{chip(v)}</span>' for v in VERDICTS)
    page.add("raw", f'<div class="legend">{legend} — each cell: the L1 error of the case\'s first field at the '
             "finest ok n (“exact”: round-off; “ref”: against a reference solution), p = fitted order "
             "(last pairwise in brackets where they differ by more than 0.3); small squares: the solver's "
             "variants on that case, by verdict. A cell links to its case.</div>", "")
    cases, solvers, cells = overview(data)
    head = "<tr><th>case</th>" + "".join(f"<th>{esc(s)}</th>" for s in solvers) + "</tr>"
    body = []
    for case in cases:
        a = case_anchor(case)
        tds = []
        for s in solvers:
            cell = cells.get((case, s))
            if cell is None:
                tds.append('<td class="na">·</td>')
                continue
            from .colors import verdict_class

            minis = "".join(f'<span class="mini {verdict_class(v)}" title="{esc(lab)}: {esc(v)}"></span>'
                            for lab, v in cell.variants)
            order = f"<small>{esc(cell.order)}{' ' if cell.order and minis else ''}{minis}</small>" \
                if (cell.order or minis) else ""
            tds.append(f'<td><a class="cell {verdict_class(cell.verdict)}" href="#{a}" '
                       f'title="{esc(s)} on {esc(case)}: {esc(cell.verdict)}">{esc(cell.text)}{order}</a></td>')
        body.append(f'<tr><th class="case"><a href="#{a}">{esc(case)}</a></th>' + "".join(tds) + "</tr>")
    md_rows = ["| case | " + " | ".join(solvers) + " |", "|---|" + "---|" * len(solvers)]
    for case in cases:
        md_rows.append(f"| {case} | " + " | ".join(
            (f"{cells[(case, s)].verdict}: {cells[(case, s)].text} {cells[(case, s)].order}".strip()
             if (case, s) in cells else "") for s in solvers) + " |")
    page.add("raw", f'<table class="overview"><thead>{head}</thead><tbody>{"".join(body)}</tbody></table>',
             "\n".join(md_rows) + "\n")


def winners_section(page: Page, data: ReportData):
    page.h(2, "Which method wins", "winners")
    page.p("For each case the cheapest series to reach L1 ≤ tolerance of the case's first field, from the "
           "work-precision data: time is the fastest repeat (wall_s_min), interpolated between measured n in "
           "log-log, never extrapolated past the finest n (“not reached”); “≤” where even the coarsest n was "
           "below the tolerance. The factor is the runner-up's time over the winner's.", "note")
    headers = ["case", "error of"] + [f"L1 ≤ {t:g}" for t in TOLERANCES]
    rows = []
    for case, field, basis, hosts_note, per_tol in winners(data):
        what = field + (f" {basis}" if basis else "") + (f" (timings {hosts_note})" if hosts_note else "")
        rows.append([Link(case, case_anchor(case)), what] + [winner_cell(e) for e in per_tol])
    page.table(headers, rows, cls="winners")


def stability_section(page: Page, data: ReportData):
    page.h(2, "Stability maps", "stability")
    stab = data.stab
    if not len(stab):
        page.p("No stability map in this folder (pmbench stability CASE --solver S --cfl ... --n ...).")
        return
    page.p("Each map: one solver on one case over a parameter and n. Ok cells are coloured by their L1 error "
           "(value printed), failed cells hatched with a letter for the failure kind and the time it stopped; "
           "the framed column is the solver's default.", "note")
    page.add("raw", '<div class="maps">', "")
    for (solver, case, param), g in stab.groupby(["solver", "case", "param"], sort=True):
        cells, kinds = _map_cells(data, g, case)
        default = _default_value(g, solver, param)
        page.add("raw", '<div class="map">', "")
        page.h(4, f"{solver} on {case}: {param} × n", f"stability-{solver}-{case}-{param}", top=False)
        page.img(f"stability-{solver}-{case}-{param}", f"stability of {solver} on {case} over {param} and n",
                 "stability_figure", cells, param, f"{solver} on {case}", default=default,
                 field=(primary(data, case) + (f" {error_basis(g)}" if error_basis(g) else "")), kinds=kinds,
                 caption=False)
        page.add("raw", "</div>", "")
    page.add("raw", "</div>", "")


def _map_cells(data, g, case):
    f = primary(data, case) if case in data.cases else next((c[3:] for c in g.columns if c.startswith("l1_")), "")
    cells, kinds = [], []
    for _, r in g.iterrows():
        kind = "" if r["status"] == "ok" else failure_kind(r["reason"])
        if kind and kind not in kinds:
            kinds.append(kind)
        cells.append((float(r["value"]), int(r["n"]), str(r["status"]), num(r, f"l1_{f}"), kind,
                      failure_time(r) if kind else float("nan")))
    return cells, kinds


def _default_value(g, solver, param):
    """The solver's default: the value of the rows whose parameters do not name it, else its table."""
    plain = g[[f'"{param}"' not in str(p) for p in g["params"]]]
    if len(plain):
        return float(plain["value"].iloc[0])
    try:
        from ..registry import load_registry
        from ..solver import parameter_table

        return float(parameter_table(load_registry().solver(solver))[param].default)
    except Exception:  # the solver does not load here: no mark
        return None


def scaling_section(page: Page, data: ReportData):
    from .tables import fmt

    page.h(2, "Cost scaling", "scaling")
    scal = data.scal
    if not len(scal):
        page.p("No scaling study in this folder (pmbench scaling CASE --solver S --n 1000 10000 ...).")
        return
    page.img("scaling", "cost scaling: total wall time and wall time per step against n", "scaling_figure",
             scal, data.palette)
    rows = []
    for (case, solver), g in scal.groupby(["case", "solver"], sort=True):
        hosts = sorted({str(h) for h in g.get("host", []) if str(h) not in ("", "nan")})
        rows.append([case, solver, " ".join(str(int(n)) for n in sorted(g["n"])),
                     fmt(float(g["exponent"].iloc[0]), "o"), fmt(float(g["exponent_per_step"].iloc[0]), "o"),
                     f"{g['expected_kind'].iloc[0]} n^{g['expected_exponent'].iloc[0]:g}",
                     "across hosts" if len(hosts) > 1 else ", ".join(hosts)])
    page.table(["case", "solver", "n", "exponent (total)", "exponent (per step)", "expected", "host"], rows)


def failures_section(page: Page, data: ReportData):
    page.h(2, "Failures", "failures")
    unexpected, expected = failure_groups(data)
    if not unexpected and not expected:
        page.p("No run failed.")
        return
    page.p("One row per series: the n that failed, the kind of failure, when each run stopped (the time its "
           "reason names) and the full reason at the finest failed n.", "note")
    for rows, what, open_ in ((unexpected, "Failures nothing expected", True),
                              (expected, "Designed failures (the case file expects them)", False)):
        if not rows:
            continue
        page.details(f"{what}: {len(rows)} series, {sum(len(r[3].split(',')) for r in rows)} runs", open_)
        page.table(FAILURE_HEADERS, [[Link(r[0], case_anchor(r[0])), r[1], Verdict(r[2]), *r[3:]] for r in rows],
                   [r[2] for r in rows])
        page.end_details()


METRICS_NOTE = (
    "Errors are L1 norms against the exact solution at t_end (or, where a case says so, against a stored "
    "reference solution: such errors carry “vs reference (solver, n = ...)” and are never called exact). For a "
    "particle method the solver's own reconstruction between particles is compared on a uniform grid of "
    "max(10^4, 20 n) points; a grid method (the finite-volume baseline) is compared cell by cell with the "
    "exact cell averages. An error at most 1e-12 of the field's L1 norm is round-off (“exact”) and is drawn "
    "on a labelled floor. Drift is (Q(t) - Q(0) - boundary inflow) over the scale of the total, drawn as its "
    "running maximum. The fitted order is the least-squares slope of log error against log n; the last "
    "pairwise order is that of the two finest n. Wall time is the fastest of the repeats (numba compilation "
    "excluded: every solver is warmed up first); timings from several hosts are labelled so.")


def about_section(page: Page, data: ReportData):
    info = data.info
    page.h(2, "How to read this page", "about")
    page.p(METRICS_NOTE)
    page.add("raw", "<p>" + " ".join(f"{chip(v)} {esc(VERDICT_NOTE[v])}." for v in VERDICTS) + "</p>", "")
    items = [("pmbench", info.get("pmbench", "")), ("git commit", info.get("commit", "") or "none"),
             ("date", info.get("date", "")), ("machine", info.get("machine", "")),
             ("Python / numba / numpy", f"{info.get('python', '')} / {info.get('numba', '')} / {info.get('numpy', '')}"),
             ("commands", "; ".join(info.get("commands", [])) or info.get("command", "") or "(unknown)")]
    page.add("raw", '<dl class="meta">' + "".join(f"<dt>{esc(k)}</dt><dd>{esc(v)}</dd>" for k, v in items) + "</dl>",
             "\n".join(f"- **{k}**: {v}" for k, v in items) + "\n")


def floor_of(data: ReportData, case: str) -> float:
    f = primary(data, case)
    v = exact_floor(data.rows(case), f)
    return v if math.isfinite(v) else 1e-12
