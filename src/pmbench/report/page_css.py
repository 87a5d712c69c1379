"""The page's style sheet (inline: the page fetches nothing). Verdict
colours come from :data:`pmbench.report.colors.VERDICT_STYLE`; a designed
(expected) failure is striped so it never reads as a real one."""

from __future__ import annotations

from .colors import VERDICT_STYLE


def _verdict_rules() -> str:
    out = []
    for verdict, (bg, fg, cls) in VERDICT_STYLE.items():
        fill = (f"repeating-linear-gradient(135deg, {bg} 0 6px, #eef1f6 6px 12px)" if verdict == "expected failure"
                else bg)
        out.append(f".{cls}.chip, a.cell.{cls}, .mini.{cls} {{ background: {fill}; color: {fg}; }}")
        out.append(f"tr.{cls} td:first-child {{ box-shadow: inset 5px 0 0 {fg if cls != 'v-none' else '#bbb'}; }}")
    out.append("tr.v-unexpected td, tr.v-fails td { background: #fff4f3; }")
    return "\n".join(out)


CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; max-width: 1160px; margin: 0 auto;
       padding: 0 18px 40px; color: #1d1d1d; line-height: 1.4; }
header.verdict { padding: 14px 0 8px; border-bottom: 2px solid #333; }
header.verdict h1 { font-size: 1.55em; margin: 0 0 6px; }
header.verdict .counts { font-size: 1.02em; margin: 4px 0; }
header.verdict .build { font-size: 0.86em; color: #444; margin: 4px 0 0; }
.gate-fail { color: #8b0000; } .gate-pass { color: #185c12; }
nav.toc { font-size: 0.9em; margin: 8px 0 4px; padding: 6px 0; border-bottom: 1px solid #ddd; }
nav.toc a { margin-right: 1.1em; white-space: nowrap; }
nav.cases { font-size: 0.84em; columns: 4; margin: 6px 0 12px; }
nav.cases a { display: block; }
h2 { margin: 1.6em 0 0.4em; border-bottom: 1px solid #ccc; font-size: 1.3em; }
h3 { margin: 1.8em 0 0.3em; font-size: 1.12em; background: #f4f4f4; padding: 4px 6px; }
h4 { margin: 1em 0 0.3em; font-size: 0.98em; }
a.top { font-size: 0.7em; font-weight: normal; margin-left: 0.8em; color: #666; }
table { border-collapse: collapse; font-size: 0.84em; margin: 0.5em 0; }
th, td { border: 1px solid #d4d4d4; padding: 3px 6px; text-align: left; vertical-align: top; }
th { background: #f0f0f0; font-weight: 600; }
.chip { display: inline-block; padding: 0 6px; border-radius: 3px; font-size: 0.92em; white-space: nowrap;
        font-weight: 600; }
table.overview { font-size: 0.8em; }
table.overview th.case { text-align: left; white-space: nowrap; }
table.overview td { padding: 1px; min-width: 108px; }
a.cell { display: block; padding: 2px 5px; text-decoration: none; border-radius: 2px; line-height: 1.25;
         min-height: 2.5em; }
a.cell small { display: block; font-size: 0.92em; opacity: 0.9; }
td.na { color: #c4c4c4; text-align: center; background: #fff; vertical-align: middle; }
p.attention { font-size: 0.88em; margin: 6px 0 0; }
table.winners td:first-child { white-space: nowrap; }
.mini { display: inline-block; width: 10px; height: 10px; margin: 1px 1px 0 0; border: 1px solid #888;
        vertical-align: middle; }
.legend { font-size: 0.85em; margin: 4px 0 6px; }
.legend .chip { margin-right: 0.4em; }
p.note { font-size: 0.88em; color: #444; }
p.basis { font-size: 0.9em; color: #5c3600; background: #fff7e6; padding: 3px 6px; }
figure { margin: 0.5em 0 1.2em; }
div.maps { display: flex; flex-wrap: wrap; gap: 0 18px; align-items: flex-start; }
div.map { flex: 0 0 auto; max-width: 100%; }
figure img { max-width: 100%; height: auto; display: block; }
figcaption { font-size: 0.82em; color: #555; }
details { margin: 0.4em 0 0.8em; }
summary { cursor: pointer; font-weight: 600; font-size: 0.92em; }
dl.meta { display: grid; grid-template-columns: max-content auto; gap: 0 1em; font-size: 0.88em; }
dl.meta dt { font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
""" + _verdict_rules()
