"""Stability maps and cost scaling.

A stability map is the grid (parameter value) x n of one solver on one case,
each ok cell coloured by its L1 error (log scale, value printed), each failed
cell hatched grey with a letter for its failure kind (the legend below names
the kinds) and the time it stopped; the solver's default value is marked.

The scaling figure has two panels, total wall time and wall time per step
against n, each with guide slopes n^1 and n^2 and the fitted exponent of each
series in the legend."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LogNorm
from matplotlib.patches import Patch

from .colors import Palette
from .figstyle import COLUMN_IN, SUPERSCRIPT, legend_below, log_axes, no_data

FAILED_FACE = "#d9d9d9"


def stability_figure(cells, param: str, title: str, default=None, field="", kinds=()):
    """``cells``: [(value, n, status, l1, kind, t)]; ``kinds``: the failure kinds in letter order."""
    values = sorted({c[0] for c in cells})
    ns = sorted({c[1] for c in cells})
    width = min(COLUMN_IN, 1.9 + 0.8 * len(values))
    leg_in = (0.35 + 0.2 * len(kinds)) if kinds else 0.0
    height = 1.45 + 0.55 * len(ns) + leg_in
    fig = plt.figure(figsize=(width, height))
    ax = fig.add_axes([0.6 / width, (leg_in + 0.8) / height, 1 - 1.65 / width, 1 - (leg_in + 1.2) / height])
    cax = fig.add_axes([1 - 0.9 / width, (leg_in + 0.8) / height, 0.12 / width, 1 - (leg_in + 1.2) / height])
    errs = [c[3] for c in cells if c[2] == "ok" and math.isfinite(c[3]) and c[3] > 0]
    lo, hi = (min(errs), max(errs)) if errs else (1e-3, 1e-1)
    if not hi > lo:
        lo, hi = lo / 2, hi * 2
    norm = LogNorm(vmin=lo, vmax=hi)
    cmap = plt.get_cmap("viridis")
    letters = {k: chr(ord("A") + i) for i, k in enumerate(kinds)}
    for value, n, status, l1, kind, t in cells:
        i, k = values.index(value), ns.index(n)
        if status == "ok":
            e = l1 if math.isfinite(l1) and l1 > 0 else lo
            face = cmap(norm(min(max(e, lo), hi)))
            ax.add_patch(plt.Rectangle((i - 0.47, k - 0.45), 0.94, 0.9, facecolor=face, edgecolor="white"))
            lum = 0.299 * face[0] + 0.587 * face[1] + 0.114 * face[2]
            text = f"{l1:.1e}" if math.isfinite(l1) else "ok"
            ax.text(i, k, text, ha="center", va="center", fontsize=8, color="white" if lum < 0.55 else "black")
        else:
            ax.add_patch(plt.Rectangle((i - 0.47, k - 0.45), 0.94, 0.9, facecolor=FAILED_FACE, edgecolor="#555555",
                                       hatch="////", lw=0.6))
            tt = f"\nt={t:.2g}" if math.isfinite(t) else ""
            ax.text(i, k, f"{letters.get(kind, '?')}{tt}", ha="center", va="center", fontsize=8, color="#111111",
                    fontweight="bold", bbox=dict(facecolor="white", edgecolor="none", pad=0.8, alpha=0.85))
    ax.set_xlim(-0.5, len(values) - 0.5)
    ax.set_ylim(-0.5, len(ns) - 0.5)
    ticks = []
    for v in values:
        ticks.append(f"{v:g}\n(default)" if default is not None and math.isclose(v, default, rel_tol=1e-9) else f"{v:g}")
    ax.set_xticks(range(len(values)), ticks)
    ax.set_yticks(range(len(ns)), [str(n) for n in ns])
    if default is not None:
        for i, v in enumerate(values):
            if math.isclose(v, default, rel_tol=1e-9):
                ax.add_patch(plt.Rectangle((i - 0.5, -0.5), 1.0, len(ns), fill=False, edgecolor="#111111", lw=2.0,
                                           zorder=5, clip_on=False))
                ax.get_xticklabels()[i].set_fontweight("bold")
    ax.set_xlabel(param)
    ax.set_ylabel("n")
    ax.grid(False)
    ax.set_title(title)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = fig.colorbar(sm, cax=cax)
    cb.set_label(f"L1 error of {field}" if field else "L1 error", fontsize=8)
    handles = [Patch(facecolor=FAILED_FACE, edgecolor="#555555", hatch="////", label=f"{letters[k]}: {k}")
               for k in kinds]
    if handles:
        fig.legend(handles=handles, loc="lower left", bbox_to_anchor=(0.3 / width, 0.02), ncol=1,
                   title="failed (hatched), by kind; t = when it stopped", title_fontsize=8, alignment="left")
    return fig


def _guides(ax, ns, ts, slopes=(1, 2)):
    ns, ts = np.asarray(ns, float), np.asarray(ts, float)
    if len(ns) < 2 or not ns.max() > ns.min():
        return
    x0, x1 = ns.min(), ns.max()
    y0 = float(np.exp(np.median(np.log(ts))))
    xm = math.sqrt(x0 * x1)
    for p in slopes:
        xx = np.array([x0, x1])
        line, = ax.plot(xx, y0 * (xx / xm) ** p, color="0.45", lw=0.9, ls=(0, (4, 3)), zorder=1)
        line.set_gid(f"reference:n^{p}")
        ax.annotate(f"n{str(p).translate(SUPERSCRIPT)}", (x1, y0 * (x1 / xm) ** p), xytext=(3, 0), textcoords="offset points", fontsize=8,
                    color="0.3", va="center")


def scaling_figure(frame, palette: Palette):
    """Left: total wall time (fastest repeat) against n; right: per step."""
    groups = [(k, g[g["status"] == "ok"].sort_values("n")) for k, g in frame.groupby(["case", "solver"], sort=True)]
    groups = [(k, g) for k, g in groups if len(g)]
    leg_rows = (len(groups) + 1) // 2
    height = 3.4 + 0.25 + 0.22 * leg_rows
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(COLUMN_IN, height))
    fig.subplots_adjust(left=0.07, right=0.97, top=1 - 0.35 / height, bottom=(0.7 + 0.22 * leg_rows) / height,
                        wspace=0.25)
    all_n, all_t, all_s = [], [], []
    for (case, solver), g in groups:
        wall = g["wall_s_min"] if "wall_s_min" in g else g["wall_s"]
        per = g["seconds_per_step"] if "seconds_per_step" in g else wall / g["steps"].replace(0, np.nan)
        exp = float(g["exponent"].iloc[0]) if "exponent" in g else float("nan")
        exps = float(g["exponent_per_step"].iloc[0]) if "exponent_per_step" in g else float("nan")
        kind = str(g["expected_kind"].iloc[0]) if "expected_kind" in g else ""
        expected = g["expected_exponent"].iloc[0] if "expected_exponent" in g else float("nan")
        lab = f"{solver} on {case}: total n^{exp:.2f}, per step n^{exps:.2f}"
        if kind and np.isfinite(float(expected)):
            lab += f" (expected {kind} n^{float(expected):g})"
        c = palette.color(solver)
        line, = ax1.plot(g["n"], wall, marker="o", ms=4, color=c, label=lab)
        line.set_gid(f"data:{solver}:{case}")
        ax2.plot(g["n"], per, marker="s", ms=4, color=c, ls="--")
        all_n += list(g["n"])
        all_t += list(wall)
        all_s += list(per)
    for ax, ys, what in ((ax1, all_t, "total wall time of the solve [s]"),
                         (ax2, all_s, "wall time per step [s]")):
        ok = [(n, y) for n, y in zip(all_n, ys) if np.isfinite(y) and y > 0]
        if ok:
            log_axes(ax)
            _guides(ax, [n for n, _ in ok], [y for _, y in ok])
        else:
            no_data(ax, "no ok run")
        ax.set_xlabel("n")
        ax.set_ylabel(what)
    ax1.set_title("total cost (dashed: n¹, n²)")
    ax2.set_title("cost per time step (dashed: n¹, n²)")
    h, lb = ax1.get_legend_handles_labels()
    legend_below(fig, h, lb, ncol=2, y=0.005)
    return fig
