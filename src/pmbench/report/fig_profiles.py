"""The profile figure of a case: each series' field at its finest ok n
against the exact (or reference) solution at t_end, drawn on top, thin and
dark; a zoom on the sharpest feature with the particles (or cell values) as
markers; and, in a panel of their own, the failed runs' last state at the
time each stopped (never on the "at t_end" panels). Shallow water over a
bottom draws the free surface eta = h + b in place of h, over the bottom b."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .colors import Palette, series_styles
from .figstyle import COLUMN_IN, EXACT_STYLE, PANEL_H, legend_below, legend_rows, no_data


def series_profiles(rows, load_profile):
    """(ok, failed, stateless): [(series, solver, variant, n, profile)]: per
    series its finest ok run with a profile; for a series without any ok run,
    its finest failed run that left a state; the labels of failed series
    that left none."""
    ok, failed, stateless = [], [], []
    for lab, g in rows.groupby("series", sort=True):
        g = g.sort_values("n", ascending=False)
        solver, variant = g["solver"].iloc[0], g["variant"].iloc[0]
        found = False
        for _, row in g[g["status"] == "ok"].iterrows():
            prof = load_profile(row)
            if prof is not None:
                ok.append((lab, solver, variant, int(row["n"]), prof))
                found = True
                break
        if found:
            continue
        for _, row in g[g["status"] != "ok"].iterrows():
            prof = load_profile(row)
            if prof is not None and len(prof.get("particle_x", ())):
                t = row.get("failed_at", float("nan"))
                failed.append((lab, solver, variant, int(row["n"]), {**prof, "failed_at": t}))
                break
        else:
            if (g["status"] != "ok").any():
                stateless.append(lab)
    return ok, failed, stateless


def _lift(prof, f, where):
    """What to add to field f's values at the points ``where`` (grid, zoom,
    particle): the bottom, where h is drawn as the free surface h + b."""
    return prof.get(f"bottom_{where}", 0.0) if f == "h" else 0.0


def _draw_exact(ax, prof, f, xkey, ykey, name):
    if ykey in prof:
        ax.plot(prof[xkey], prof[ykey] + _lift(prof, f, xkey[:-2]), label=name, **EXACT_STYLE)


def _draw_bottom(ax, prof, xkey):
    """The bottom b(x), filled, under the free surface."""
    b = prof.get(f"bottom_{xkey[:-2]}")
    if b is not None:
        lo = float(np.min(b)) - 0.05 * max(float(np.ptp(b)), 1e-12)
        ax.fill_between(prof[xkey], lo, b, color="0.82", lw=0, zorder=0, label="bottom b")
        ax.plot(prof[xkey], b, color="0.45", lw=0.8, zorder=0.5)


def _waves(ax, prof, lo=None, hi=None):
    for xw in np.atleast_1d(prof.get("wave_x", [])):
        if lo is None or lo <= xw <= hi:
            ax.axvline(xw, color="0.55", lw=0.6, ls=":", zorder=0)


def profile_figure(rows, fields, palette: Palette, load_profile, t_end=None, reference=""):
    """Rows: one case's results rows (with ``series`` and ``failed_at``)."""
    ok, failed, stateless = series_profiles(rows, load_profile)
    styles = series_styles(palette, rows)
    nf = max(1, len(fields))
    exact_name = (reference[3:] if reference.startswith("vs ") else reference) if reference else "exact"
    zoom = any("zoom_x" in p for *_, p in ok)
    # layout: one field -> [t_end | zoom]; several -> a row of t_end panels, a row of zooms
    if nf == 1:
        ncols, main_rows = 2 if zoom else 1, 1
    else:
        ncols, main_rows = nf, 2 if zoom else 1
    fail_rows = 1 if failed else 0
    nrows = main_rows + fail_rows
    n_leg = len(ok) + len(failed) + 1
    leg_in = 0.25 + 0.22 * legend_rows(n_leg, 3)
    height = PANEL_H * main_rows + 0.75 * PANEL_H * fail_rows + 0.4 * (nrows - 1) + leg_in + 0.3
    fig = plt.figure(figsize=(COLUMN_IN, height))
    widths = [7, 4.5] if (nf == 1 and zoom) else [1] * ncols
    grid = fig.add_gridspec(nrows, ncols, width_ratios=widths, height_ratios=[1] * main_rows + [0.75] * fail_rows, left=0.065, right=0.99, top=1 - 0.3 / height,
                            bottom=(leg_in + 0.45) / height, hspace=0.42, wspace=0.22)
    handles, labels = [], []
    when = f" = {t_end:.4g}" if t_end is not None else ""
    for j, f in enumerate(fields):
        ax = fig.add_subplot(grid[0, j if nf > 1 else 0])
        axz = None
        if zoom:
            axz = fig.add_subplot(grid[1, j] if nf > 1 else grid[0, 1])
        for lab, solver, variant, n, prof in ok:
            c, ls = styles[lab]
            if f"recon_{f}" in prof:
                ax.plot(prof["grid_x"], prof[f"recon_{f}"] + _lift(prof, f, "grid"), color=c, lw=1.3, ls=ls,
                        label=f"{lab}, n = {n}")
            if axz is not None and f"zoomrecon_{f}" in prof:
                axz.plot(prof["zoom_x"], prof[f"zoomrecon_{f}"] + _lift(prof, f, "zoom"), color=c, lw=1.1, ls=ls)
                if f"particle_{f}" in prof:
                    px, pv = prof["particle_x"], prof[f"particle_{f}"] + _lift(prof, f, "particle")
                    sel = (px >= prof["zoom_x"][0]) & (px <= prof["zoom_x"][-1])
                    axz.plot(px[sel], pv[sel], ls="none", marker="o", ms=3, mfc="none", mew=0.8, color=c)
        first = ok[0][4] if ok else (failed[0][4] if failed else {})
        surface = f == "h" and "bottom_grid" in first
        name = "free surface h + b" if surface else f
        if surface:
            _draw_bottom(ax, first, "grid_x")
        _draw_exact(ax, first, f, "grid_x", f"exact_{f}", exact_name)
        _waves(ax, first)
        ax.set_title(f"{name} at t{when}" + ("" if ok else ": no ok run"))
        ax.set_xlabel("x")
        ax.set_ylabel("h + b" if surface else f)
        if not ok:
            no_data(ax, "no run finished ok")
        if axz is not None:
            if surface and "zoom_x" in first:
                _draw_bottom(axz, first, "zoom_x")
            _draw_exact(axz, first, f, "zoom_x", f"zoomexact_{f}", exact_name)
            if "zoom_x" in first:
                _waves(axz, first, first["zoom_x"][0], first["zoom_x"][-1])
            what = next((p.get("zoom_what") for *_, p in ok if p.get("zoom_what")), "the sharpest feature")
            axz.set_title(f"{name}, zoom on {what} (markers: particles or cells)")
            axz.set_xlabel("x")
        h, lb = ax.get_legend_handles_labels()
        handles += h
        labels += lb
    if failed:  # the first field only: enough to see where and how each run broke
        f = fields[0]
        ax = fig.add_subplot(grid[main_rows, :])
        for lab, solver, variant, n, prof in failed:
            if f"particle_{f}" not in prof:
                continue
            t = prof.get("failed_at", float("nan"))
            tt = f"{t:.3g}" if np.isfinite(t) else "?"
            c, ls = styles[lab]
            ax.plot(prof["particle_x"], prof[f"particle_{f}"] + _lift(prof, f, "particle"), ls=ls, lw=0.9, marker=".", ms=2.5, color=c,
                    label=f"{lab}, n = {n}: failed at t = {tt}")
        ax.set_title(f"{f} of the failed runs: the state when each stopped (not t_end)"
                     + (f"; no state left by {', '.join(stateless)}" if stateless else ""))
        ax.set_xlabel("x")
        ax.set_ylabel("h + b" if f == "h" and any("bottom_particle" in p for *_, p in failed) else f)
        h, lb = ax.get_legend_handles_labels()
        handles += h
        labels += lb
    legend_below(fig, handles, labels, ncol=3, y=0.005)
    return fig
