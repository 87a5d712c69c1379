"""Colours: one per solver across every figure, one line style per variant,
and one per verdict (a designed failure is grey-blue and striped, a real one
red, so the two never look alike)."""

from __future__ import annotations

BUILTIN = {
    "characteristics": "#1f77b4",
    "conservative-particles": "#2ca02c",
    "mls-shallow-water": "#9467bd",
    "sph": "#d62728",
    "fv-reference": "#ff7f0e",
}
OTHERS = ["#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f", "#393b79", "#637939", "#843c39"]
VARIANT_STYLES = ["--", ":", "-.", (0, (5, 1, 1, 1))]
EXACT = "#111111"
OK = "#2ca02c"

# verdict -> (background, text colour, css class); the order is that of pmbench.verdicts.VERDICTS
VERDICT_STYLE = {
    "pass": ("#cdebc5", "#114d0b", "v-pass"),
    "expected failure": ("#dde3ec", "#34465e", "v-expected"),
    "unexpected failure": ("#f6b3b0", "#6b0000", "v-unexpected"),
    "fails expectation": ("#fbd38d", "#5c3600", "v-fails"),
    "unexpected pass": ("#dcc8f0", "#3d1466", "v-upass"),
    "no expectation": ("#f1f1f1", "#333333", "v-none"),
}
VERDICT_NOTE = {
    "pass": "ran and met every expectation",
    "expected failure": "failed as the case file says it must (a designed failure)",
    "unexpected failure": "failed, and nothing said it would",
    "fails expectation": "ran, but missed a bound of the case file",
    "unexpected pass": "ran although a failure was expected",
    "no expectation": "ran; the case file declares nothing for it",
}


def verdict_class(verdict: str) -> str:
    return VERDICT_STYLE.get(verdict, VERDICT_STYLE["no expectation"])[2]


class Palette:
    def __init__(self, solvers):
        others = sorted(s for s in set(solvers) if s not in BUILTIN)
        self.colors = dict(BUILTIN)
        for i, s in enumerate(others):
            self.colors[s] = OTHERS[i % len(OTHERS)]

    def color(self, solver: str, variant: str = "", variants=()) -> str:
        """The solver's colour; its variants get darker and lighter shades of it (and their own line style)."""
        base = self.colors.get(solver, "#7f7f7f")
        named = sorted(v for v in variants if v)
        if not variant or variant not in named:
            return base
        i = named.index(variant)
        r, g, b = (int(base[k:k + 2], 16) / 255 for k in (1, 3, 5))
        amount = 0.3 + 0.25 * (i // 2)
        if i % 2 == 0:  # darker
            r, g, b = (c * (1 - amount) for c in (r, g, b))
        else:  # lighter
            r, g, b = (c + (1 - c) * amount for c in (r, g, b))
        return "#" + "".join(f"{round(255 * min(1.0, max(0.0, c))):02x}" for c in (r, g, b))

    @staticmethod
    def style(variant: str, variants: list[str]) -> str | tuple:
        if not variant:
            return "-"
        named = sorted(v for v in variants if v)
        i = named.index(variant) if variant in named else 0
        return VARIANT_STYLES[i % len(VARIANT_STYLES)]


def label(solver: str, variant: str) -> str:
    return f"{solver} [{variant}]" if variant else solver


def series_styles(palette: Palette, rows) -> dict:
    """``{series label: (colour, line style)}`` for one case's rows: a solver's
    variants (and parameter sets) in shades of its colour and their own dashes."""
    out = {}
    for solver, g in rows.groupby("solver", sort=True):
        labels = sorted(set(g["series"]))
        plain = [lab for lab in labels if lab == solver]
        others = [lab for lab in labels if lab != solver]
        for lab in plain:
            out[lab] = (palette.color(solver), "-")
        for i, lab in enumerate(others):
            out[lab] = (palette.color(solver, lab, others), VARIANT_STYLES[i % len(VARIANT_STYLES)])
    return out
