"""What every figure shares: the resolution and sizes (figures are drawn
for the page's column at :data:`DPI` and shown at their size in CSS pixels,
96 per inch, so text is as large on screen as its point size says), legends
below the axes, the round-off floor of log axes, and the PNG encoder."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from cycler import cycler  # noqa: E402
from matplotlib.ticker import AutoLocator, Formatter, LogLocator, MaxNLocator, NullLocator  # noqa: E402

DPI = 150  # pixels per inch of the PNG; the page shows 96 CSS pixels per inch: 1.56 device pixels per CSS pixel
CSS_PER_INCH = 96
COLUMN_IN = 11.5  # the page's column (1104 CSS px)
PANEL_H = 2.9
plt.rcParams.update({"font.size": 9, "axes.titlesize": 9.5, "axes.labelsize": 9, "legend.fontsize": 8.5,
                     "xtick.labelsize": 8.5, "ytick.labelsize": 8.5, "axes.grid": True, "grid.alpha": 0.3,
                     "figure.dpi": DPI, "savefig.dpi": DPI, "legend.frameon": False, "path.simplify": True,
                     "agg.path.chunksize": 20000,
                     # a fixed title height: matplotlib otherwise measures every tick label to place titles
                     "axes.titley": 1.0, "axes.titlepad": 5.0,
                     # glyphs as drawn (no grid fitting): at 150 dpi the same to read, and matplotlib's
                     # font hinting was a third of the time of drawing text, the most expensive part of a figure
                     "text.hinting": "no_hinting",
                     "axes.prop_cycle": cycler(color=["#444444"])})  # every series sets its own colour
EXACT_STYLE = {"color": "#111111", "lw": 0.8, "zorder": 10}
FLOOR_COLOR = "#7a7a7a"


def legend_below(fig, handles, labels, ncol=None, y=0.0):
    """A legend under the axes (never over data); returns it."""
    seen, hs, ls = set(), [], []
    for h, lab in zip(handles, labels):
        if lab and not lab.startswith("_") and lab not in seen:
            seen.add(lab)
            hs.append(h)
            ls.append(lab)
    if not hs:
        return None
    ncol = ncol or max(1, min(len(hs), 4 if max(len(s) for s in ls) < 34 else 3))
    return fig.legend(hs, ls, loc="lower center", bbox_to_anchor=(0.5, y), ncol=ncol, handlelength=2.6,
                      columnspacing=1.4)


def legend_rows(n_entries: int, ncol: int = 4) -> int:
    return (n_entries + ncol - 1) // ncol if n_entries else 0


def floored(values, floor: float):
    """(values with those <= floor placed at the floor, mask of the floored ones)."""
    v = np.asarray(values, dtype=float)
    low = np.isfinite(v) & (v <= floor)
    return np.where(low, floor, v), low


def draw_floor(ax, at: float, text: str):
    """A labelled grey band at the bottom of a log axis: values drawn at ``at``
    were round-off or exactly zero (their true value is below the axis; the
    axis has no tick labels inside the band)."""
    lo, hi = ax.get_ylim()
    ax.set_ylim(at / 8, max(hi, at * 10))
    ax.axhspan(at / 8, at * 1.8, color="0.92", zorder=0, lw=0)
    ax.axhline(at, color=FLOOR_COLOR, lw=0.9, ls=(0, (1, 1.5)), zorder=1)
    ax.annotate(text, (0.5, at), xycoords=("axes fraction", "data"), xytext=(0, -5), textcoords="offset points",
                fontsize=8, color="#333333", va="top", ha="center")
    for fmt in (ax.yaxis.get_major_formatter(), ax.yaxis.get_minor_formatter()):
        if isinstance(fmt, LogLabels):
            fmt.minimum = at * 1.8


SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def power_text(v: float) -> str:
    """10⁻³, 2×10⁻³: a log-axis label in plain text (no mathtext to parse)."""
    if not v > 0:
        return ""
    e = int(np.floor(np.log10(v) + 1e-9))
    m = v / 10.0 ** e
    head = "" if abs(m - 1) < 1e-6 else f"{m:.0f}×"
    return f"{head}10{str(e).translate(SUPERSCRIPT)}"


class LogLabels(Formatter):
    """Decades always labelled; minor ticks (2, 5) only when the axis spans less than two decades."""

    def __init__(self, minor=False):
        self.minor = minor
        self.minimum = 0.0  # no label below this (the band of a round-off floor)

    def __call__(self, v, pos=None):
        if v < self.minimum:
            return ""
        if self.minor:
            lo, hi = self.axis.get_view_interval()
            if not (lo > 0 and hi / lo < 100):
                return ""
        return power_text(v)


def log_axes(ax, x=True, y=True):
    """Log scales labelled in plain text: decades, and minor ticks (2, 5) only
    where the axis spans less than two decades (call after plotting)."""
    axes = [(axis, lim) for use, axis, scale, lim in ((x, ax.xaxis, ax.set_xscale, ax.get_xlim),
                                                      (y, ax.yaxis, ax.set_yscale, ax.get_ylim)) if use and not scale("log")]
    ax.autoscale_view()
    for axis, lim in axes:
        axis.set_major_locator(LogLocator(base=10, numticks=10))
        axis.set_major_formatter(LogLabels())
        lo, hi = sorted(lim())
        if lo > 0 and hi / lo < 100:
            axis.set_minor_locator(LogLocator(base=10, subs=(2.0, 5.0), numticks=12))
            axis.set_minor_formatter(LogLabels(minor=True))
        else:
            axis.set_minor_locator(NullLocator())


def no_data(ax, text):
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="#555555")


def fewer_ticks(fig, nbins=5):
    """At most ``nbins`` intervals on every linear axis with automatic ticks (tick objects are most of the drawing time)."""
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_scale() == "linear" and isinstance(axis.get_major_locator(), AutoLocator):
                axis.set_major_locator(MaxNLocator(nbins=nbins, steps=[1, 2, 2.5, 5, 10]))


def png_bytes(fig) -> bytes:
    """The figure as a PNG at :data:`DPI` (pHYs says so), drawn once and stored with a
    256-colour palette: a third of the bytes of RGBA for line plots, at no visible loss."""
    from PIL import Image

    from .ticks import flatten_ticks

    fewer_ticks(fig)
    fig.set_dpi(DPI)
    flatten_ticks(fig)
    fig.canvas.draw()
    w, h = fig.canvas.get_width_height(physical=True)
    rgb = Image.frombytes("RGB", (w, h), fig.canvas.buffer_rgba(), "raw", "RGBX")  # alpha dropped while copying
    plt.close(fig)
    img = rgb.quantize(colors=256, method=Image.Quantize.FASTOCTREE)
    buf = io.BytesIO()
    img.save(buf, format="png", dpi=(DPI, DPI), compress_level=6)
    return buf.getvalue()


def css_size(png: bytes) -> tuple[int, int]:
    """The CSS size (width, height) a PNG drawn at :data:`DPI` is shown at (never above DPI per CSS inch)."""
    w = int.from_bytes(png[16:20], "big")
    h = int.from_bytes(png[20:24], "big")
    return w * CSS_PER_INCH // DPI, h * CSS_PER_INCH // DPI
