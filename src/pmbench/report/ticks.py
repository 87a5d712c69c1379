"""Ticks drawn by a few artists per axis instead of one Tick object per tick.

matplotlib keeps five artists per tick (two marks, a gridline, two labels),
built and laid out one by one at every draw: for the report's line plots
that was half the drawing time. :func:`flatten_ticks` computes, once the
figure is complete, the same ticks the axis would draw (its own locators,
formatters and tick properties, only those within the view) and replaces
them with one artist per axis (:class:`AxisTicks`): one line of tick marks
and one of gridlines per tick kind (major, minor), one text drawn at every
label's place; the axis label goes where matplotlib puts it (``labelpad``
below or left of the tick labels). The picture is the same; the figure is
then only for drawing.

An axis is left to matplotlib when something might be lost: a scale
offset text (``1e5`` at the axis end), ticks styled one by one (an axis
whose individual ticks were asked for, e.g. a bold tick label), or labels
on the top or right."""

from __future__ import annotations

import numpy as np
from matplotlib.artist import Artist
from matplotlib.lines import Line2D
from matplotlib.text import Text
from matplotlib.ticker import NullFormatter, NullLocator
from matplotlib.transforms import Bbox, _interval_contains_close


def _in_view(axis, locs):
    """Those of ``locs`` inside the view interval (as matplotlib decides: in scale space, with a tolerance)."""
    lo, hi = sorted(axis.get_view_interval())
    tr = axis.get_transform()
    interval = tr.transform([lo, hi])
    return [i for i, v in enumerate(locs) if _interval_contains_close(interval, tr.transform(v))]


def _plain(axis) -> bool:
    """True when the axis has only its template ticks (nobody styled a tick of its own) and labels at the bottom/left."""
    ticks = [*axis.majorTicks, *axis.minorTicks]
    if len(axis.majorTicks) > 1 or len(axis.minorTicks) > 1:
        return False
    return all(not (t.label2.get_visible() or t.tick2line.get_visible()) for t in ticks)


class AxisTicks(Artist):
    """Every tick of one axis: its lines (marks, gridlines) and one text per kind drawn at each label's place."""

    def __init__(self, lines, labels):
        super().__init__()
        self.lines = lines
        self.labels = labels  # [(text, x, y, s)]: text drawn at (x, y) (its own transform) reading s

    def set_figure(self, fig):
        super().set_figure(fig)
        for a in self.lines + [t for t, *_ in self.labels]:
            a.set_figure(fig)

    def label_boxes(self, renderer):
        """The display box of each label (an empty one: its anchor, as matplotlib counts it)."""
        boxes = []
        for text, x, y, s in self.labels:
            text.set_position((x, y))
            text.set_text(s)
            boxes.append(text.get_window_extent(renderer))
        return boxes

    def draw(self, renderer):
        if not self.get_visible():
            return
        for line in self.lines:
            line.draw(renderer)
        for text, x, y, s in self.labels:
            if s:
                text.set_position((x, y))
                text.set_text(s)
                text.draw(renderer)
        self.stale = False


def _kind(axis, template, locs, labels):
    """The marks, gridlines and labels of one tick kind (major or minor) at ``locs``: (lines, labels)."""
    lines, texts = [], []
    if not len(locs):
        return lines, texts
    x_axis = axis.axis_name == "x"
    zeros = np.zeros(len(locs))
    if template.tick1line.get_visible():
        marks = Line2D([], [])
        marks.update_from(template.tick1line)
        marks.set_data((locs, zeros) if x_axis else (zeros, locs))
        marks.set_clip_on(False)  # marks sit outside the axes
        lines.append(marks)
    if template.gridline.get_visible():
        xs = np.repeat(np.asarray(locs, float), 3)
        ys = np.tile([0.0, 1.0, np.nan], len(locs))
        grid = Line2D([], [])
        grid.update_from(template.gridline)  # clipped to the axes, as the template
        grid.set_data((xs, ys) if x_axis else (ys, xs))  # one line, broken between ticks
        lines.append(grid)
    if template.label1.get_visible():
        text = Text()
        text.update_from(template.label1)
        text.set_clip_on(False)
        texts = [(text, v, 0.0, s) if x_axis else (text, 0.0, v, s) for v, s in zip(locs, labels)]
    return lines, texts


def _flatten_axis(ax, axis, renderer) -> bool:
    if not axis.get_visible() or not _plain(axis):
        return False
    major, minor = axis.get_major_ticks(1)[0], axis.get_minor_ticks(1)[0]
    kinds = []
    for template, locator, formatter, locs_of in (
            (major, axis.get_major_locator(), axis.get_major_formatter(), axis.get_majorticklocs),
            (minor, axis.get_minor_locator(), axis.get_minor_formatter(), axis.get_minorticklocs)):
        if isinstance(locator, NullLocator):
            continue
        locs = np.asarray(locs_of())
        labels = formatter.format_ticks(locs)
        if formatter.get_offset():
            return False  # matplotlib places the offset text; keep its axis
        keep = _in_view(axis, locs)
        kinds.append((template, locs[keep], [labels[i] for i in keep]))
    lines, labels = [], []
    for template, locs, texts in kinds:
        a, t = _kind(axis, template, locs, texts)
        lines += a
        labels += t
    axis.set_major_locator(NullLocator())
    axis.set_minor_locator(NullLocator())
    axis.set_major_formatter(NullFormatter())
    axis.set_minor_formatter(NullFormatter())
    ticks = AxisTicks(lines, labels)
    ticks.set_zorder(axis.get_zorder())
    ax.add_artist(ticks)
    if axis.label.get_visible() and axis.label.get_text():  # an empty label needs no place
        _place_label(ax, axis, renderer, ticks.label_boxes(renderer), kinds)
    return True


def _place_label(ax, axis, renderer, label_boxes, kinds):
    """The axis label ``labelpad`` points beyond the tick labels and marks (what matplotlib's automatic placement does)."""
    spine = ax.spines.get("bottom" if axis.axis_name == "x" else "left")
    base = spine.get_window_extent(renderer) if spine is not None else ax.get_window_extent(renderer)
    dpi = ax.get_figure(root=True).dpi
    length = max((tpl.tick1line.get_markersize() for tpl, locs, _ in kinds
                  if len(locs) and tpl.tick1line.get_visible()), default=0.0) * dpi / 72
    if axis.axis_name == "x":
        marks = Bbox.from_bounds(base.x0, base.y0 - length, base.width, 0)
    else:
        marks = Bbox.from_bounds(base.x0 - length, base.y0, 0, base.height)
    box = Bbox.union([base, marks, *label_boxes])
    pad = axis.labelpad * dpi / 72
    x, y = axis.label.get_position()
    transform = axis.label.get_transform()
    if axis.axis_name == "x":
        axis.set_label_coords(x, box.y0 - pad, transform=transform)
    else:
        axis.set_label_coords(box.x0 - pad, y, transform=transform)


def flatten_ticks(fig) -> int:
    """Replace the Tick objects of every plain axis of ``fig`` (its final limits, at its final dpi) by a few
    artists that draw the same; returns how many axes were flattened. Call right before drawing."""
    renderer = fig.canvas.get_renderer()
    done = 0
    for ax in fig.axes:
        if ax.get_label() == "<colorbar>" or not ax.get_visible() or not ax.axison:
            continue
        ax.get_xlim(), ax.get_ylim()  # apply any pending autoscale: the ticks are for these limits
        for axis in (ax.xaxis, ax.yaxis):
            done += _flatten_axis(ax, axis, renderer)
    return done
