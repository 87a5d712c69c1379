"""The error figure of a case: L1 error against n with guide slopes; the
work-precision plot (error against the fastest repeat's wall time, points
joined in order of cost, the spread of the repeats as error bars); and the
drift of each conserved total over time at the finest ok n.

Errors at round-off (at most ``floor``, see :func:`pmbench.report.data.exact_floor`)
or exactly zero are drawn on a labelled floor line instead of vanishing from
a log axis or stretching it to 1e-17. Drifts are drawn as their running
maximum ``max_{s <= t} |drift(s)|`` (round-off noise would otherwise be a
spiky comb), at the floor :data:`DRIFT_FLOOR` when below it."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.ticker import FixedFormatter, FixedLocator, NullFormatter

from .colors import Palette, series_styles
from .figstyle import COLUMN_IN, PANEL_H, SUPERSCRIPT, draw_floor, floored, legend_below, legend_rows, log_axes, no_data

DRIFT_FLOOR = 1e-15  # relative drift below this is round-off


def series(rows, x: str, y: str) -> dict:
    """``{series label: (x, y, solver, variant, spread)}`` of the ok rows with finite x, y (y >= 0)."""
    out = {}
    for lab, g in rows.groupby("series", sort=True):
        g = g[g["status"] == "ok"]
        if x not in g or y not in g:
            continue
        xs = pd.to_numeric(g[x], errors="coerce").to_numpy(dtype=float)
        ys = pd.to_numeric(g[y], errors="coerce").to_numpy(dtype=float)
        spread = pd.to_numeric(g.get("wall_s_spread", pd.Series(np.nan, index=g.index)), errors="coerce").to_numpy(dtype=float)
        ok = np.isfinite(xs) & np.isfinite(ys) & (xs > 0) & (ys >= 0)
        if ok.any():
            out[lab] = (xs[ok], ys[ok], g["solver"].iloc[0], g["variant"].iloc[0], spread[ok])
    return out


def _guide_slopes(ax, xs, ys, orders=(1, 2)):
    """Dashed grey lines n^-p through the middle of the data, labelled."""
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    if len(xs) < 2 or not xs.max() > xs.min():
        return
    x0, x1 = xs.min(), xs.max()
    xm, y0 = math.sqrt(x0 * x1), float(np.exp(np.mean(np.log(ys))))
    for p in orders:
        xx = np.array([x0, x1])
        line, = ax.plot(xx, y0 * (xx / xm) ** (-p), color="0.45", lw=0.9, ls=(0, (4, 3)), zorder=1)
        line.set_gid(f"reference:slope-{p}")
        ax.annotate(f"n{str(-p).translate(SUPERSCRIPT)}", (x1, y0 * (x1 / xm) ** (-p)), xytext=(3, 0), textcoords="offset points",
                    fontsize=8, color="0.3", va="center")


def convergence_figure(rows, field, palette: Palette, totals=(), load_profile=None, floor=1e-12, basis="",
                       across_hosts=False):
    """Rows: one case's results rows (with ``series``)."""
    drift_panels = list(totals) if load_profile is not None else []
    nrows = 2 if drift_panels else 1
    labels_n = rows["series"].nunique()
    leg_in = 0.25 + 0.22 * legend_rows(labels_n + 2, 3)
    height = PANEL_H * 1.15 + (PANEL_H * 0.85 + 0.55 if drift_panels else 0) + leg_in + 0.3
    fig = plt.figure(figsize=(COLUMN_IN, height))
    ncol = 6
    hr = [1.15, 0.85] if drift_panels else [1]
    grid = fig.add_gridspec(nrows, ncol, height_ratios=hr, left=0.07, right=0.985, top=1 - 0.3 / height,
                            bottom=(leg_in + 0.45) / height, hspace=0.5, wspace=1.3)
    ax1 = fig.add_subplot(grid[0, 0:3])
    ax2 = fig.add_subplot(grid[0, 3:6])
    styles = series_styles(palette, rows)
    what = f"L1 error of {field}" + (f" {basis}" if basis else "")
    conv = series(rows, "n", f"l1_{field}")
    any_floor = any((ys <= floor).any() for _, ys, *_ in conv.values())
    real = [y for _, ys, *_ in conv.values() for y in ys if y > floor]
    # round-off errors sit on a line one decade below the smallest real error (not at 1e-17, not dropped)
    shown = min(real) / 10 if real else floor
    floor_text = (f"round-off against the reference (≤ {floor:.0e})" if basis
                  else f"exact: 0 or round-off (≤ {floor:.0e})")
    allx, ally = [], []
    for lab, (xs, ys, solver, variant, _) in conv.items():
        o = np.argsort(xs)
        xs, ys = xs[o], ys[o]
        yv, low = floored(ys, floor)
        yv = np.where(low, shown, yv)
        c, ls = styles[lab]
        line, = ax1.plot(xs, yv, marker="o", ms=4, color=c, ls=ls, lw=1.3, label=lab)
        line.set_gid(f"data:{lab}")
        if low.any():
            ax1.plot(xs[low], yv[low], ls="none", marker="v", ms=6, mfc="white", mec=c, zorder=5)
        allx += list(xs[~low])
        ally += list(ys[~low])
    log_axes(ax1)
    _guide_slopes(ax1, allx, ally)
    if conv:
        ticks = sorted({int(v) for xs, *_ in conv.values() for v in xs})
        ax1.xaxis.set_major_locator(FixedLocator(ticks))  # not set_xticks: that makes a Tick object per label
        ax1.xaxis.set_major_formatter(FixedFormatter([str(v) for v in ticks]))
        ax1.xaxis.set_minor_formatter(NullFormatter())
    ax1.set_xlabel("n (particles or cells)")
    ax1.set_ylabel(what)
    ax1.set_title("convergence (dashed: slopes n⁻¹, n⁻²)")
    wp = series(rows, "wall_s_min" if "wall_s_min" in rows else "wall_s", f"l1_{field}")
    for lab, (xs, ys, solver, variant, spread) in wp.items():
        o = np.argsort(xs)  # in order of cost
        xs, ys, spread = xs[o], ys[o], spread[o]
        yv, low = floored(ys, floor)
        yv = np.where(low, shown, yv)
        c, ls = styles[lab]
        up = np.where(np.isfinite(spread), xs * spread, 0.0)
        ax2.errorbar(xs, yv, xerr=[np.zeros_like(xs), up], color=c, ls="none", elinewidth=0.8, capsize=2, alpha=0.6)
        line, = ax2.plot(xs, yv, marker="o", ms=4, color=c, ls=ls, lw=1.3, label=lab)
        line.set_gid(f"data:{lab}")
        if low.any():
            ax2.plot(xs[low], yv[low], ls="none", marker="v", ms=6, mfc="white", mec=c, zorder=5)
    log_axes(ax2)
    ax2.set_xlabel("wall time of the solve, fastest repeat [s] (bar: spread of repeats)"
                   + (", across hosts" if across_hosts else ""))
    ax2.set_ylabel(what)
    ax2.set_title("work-precision (lower left is better)" + (": timings from several hosts" if across_hosts else ""))
    for ax in (ax1, ax2):
        if not conv:
            no_data(ax, "no run finished ok")
        elif any_floor:
            draw_floor(ax, shown, floor_text)
    handles, labels = ax1.get_legend_handles_labels()
    if drift_panels:
        profs = _finest_profiles(rows, load_profile)
        width = 3 if len(drift_panels) <= 2 else 2
        for j, tot in enumerate(drift_panels):
            ax = fig.add_subplot(grid[1, j * width:(j + 1) * width])
            h, lb = _drift_panel(ax, tot, profs, styles)
            handles += h
            labels += lb
    legend_below(fig, handles, labels, ncol=3, y=0.005)
    return fig


def _finest_profiles(rows, load_profile):
    out = []
    for lab, g in rows.groupby("series", sort=True):
        for _, row in g[g["status"] == "ok"].sort_values("n", ascending=False).iterrows():
            prof = load_profile(row)
            if prof is not None:
                out.append((lab, g["solver"].iloc[0], g["variant"].iloc[0], int(row["n"]), prof))
                break
    return out


def _drift_panel(ax, total, profs, styles):
    key = f"drifthist_{total}"
    zero, missing = [], []
    drawn = 0
    for lab, solver, variant, n, prof in profs:
        if key not in prof or "drifthist_t" not in prof or not len(prof[key]):
            missing.append(lab)
            continue
        d = np.abs(np.asarray(prof[key], dtype=float))
        d = np.where(np.isfinite(d), d, np.nan)
        env = np.fmax.accumulate(np.nan_to_num(d, nan=0.0))
        if not env.max() > 0:
            zero.append(lab)
        c, ls = styles[lab]
        ax.plot(prof["drifthist_t"], np.maximum(env, DRIFT_FLOOR), color=c, ls=ls, lw=1.2, label=lab)
        drawn += 1
    title = f"{total}: running max of |drift|"
    if not drawn:
        ax.set_title(title)
        ax.set_xticks([])
        ax.set_yticks([])
        no_data(ax, "no history of the totals recorded")
        return [], []
    log_axes(ax, x=False)
    if zero:
        names = ", ".join(zero)
        title += "\nexactly 0: " + (names if len(names) < 48 else f"{len(zero)} series")
    if missing:
        names = ", ".join(missing)
        title += "\nno history: " + (names if len(names) < 48 else f"{len(missing)} series")
    ax.set_title(title)
    ax.set_xlabel("t")
    ax.axhspan(DRIFT_FLOOR / 3, DRIFT_FLOOR * 1.0001, color="0.9", zorder=0)
    lo, hi = ax.get_ylim()
    ax.set_ylim(DRIFT_FLOOR / 3, max(hi, DRIFT_FLOOR * 100))
    ax.annotate(f"≤ {DRIFT_FLOOR:.0e}: round-off", (0.01, DRIFT_FLOOR), xycoords=("axes fraction", "data"),
                xytext=(0, 3), textcoords="offset points", fontsize=7.5, color="#444444", va="bottom")
    return ax.get_legend_handles_labels()
