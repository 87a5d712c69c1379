"""The report draws its figures fast without drawing other figures: ticks
flattened into a few artists give the same pixels, and the axis labels the
same places, as matplotlib's own Tick objects (the same artists with the
same properties are drawn, so the bound is exact equality); an axis that
flattening could change is left to matplotlib; a figure's PNG does not
depend on which process drew it; a figure that fails stops the page and
leaves no worker behind."""

import multiprocessing

import matplotlib
import numpy as np
import pandas as pd
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FixedFormatter, FixedLocator  # noqa: E402

from pmbench.report import figstyle  # noqa: E402  (the report's rcParams)
from pmbench.report.colors import Palette  # noqa: E402
from pmbench.report.page import Page  # noqa: E402
from pmbench.report.ticks import flatten_ticks  # noqa: E402


def line_and_log_figure():
    """A linear panel and a log-log convergence panel with fixed n ticks and a round-off floor."""
    fig = plt.figure(figsize=(7, 3))
    ax1, ax2 = fig.subplots(1, 2)
    x = np.linspace(0.0, 1.0, 200)
    ax1.plot(x, np.sin(6 * x), color="#1f77b4")
    ax1.set_xlabel("x")
    ax1.set_ylabel("u")
    ax1.set_title("u at t = 0.2")
    n = np.array([100, 200, 400, 800])
    ax2.plot(n, 3.0 / n, marker="o", color="#d62728")
    figstyle.log_axes(ax2)
    ax2.xaxis.set_major_locator(FixedLocator(n))
    ax2.xaxis.set_major_formatter(FixedFormatter([str(v) for v in n]))
    ax2.set_xlabel("n")
    ax2.set_ylabel("L1 error of u")
    figstyle.draw_floor(ax2, 3e-4, "exact: 0 or round-off")
    figstyle.fewer_ticks(fig)
    fig.set_dpi(figstyle.DPI)
    return fig


def pixels(fig):
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba()).copy()


def label_boxes(fig):
    return [axis.label.get_window_extent().extents for ax in fig.axes for axis in (ax.xaxis, ax.yaxis)]


def test_flattened_ticks_draw_the_same_pixels_and_axis_labels_as_matplotlib():
    plain, flat = line_and_log_figure(), line_and_log_figure()
    want = pixels(plain)
    assert flatten_ticks(flat) == 4  # both axes of both panels
    assert all(len(axis.majorTicks) <= 1 for ax in flat.axes for axis in (ax.xaxis, ax.yaxis))
    got = pixels(flat)
    assert (got != want).any(axis=-1).sum() == 0
    np.testing.assert_allclose(label_boxes(flat), label_boxes(plain), atol=1e-6)
    plt.close(plain)
    plt.close(flat)


def test_axes_flattening_could_change_are_left_to_matplotlib():
    def figure():
        fig = plt.figure(figsize=(7, 3))
        ax1, ax2 = fig.subplots(1, 2)
        ax1.plot([0, 1, 2], [1e5, 1e5 + 1, 1e5 + 2])  # y labels 0, 1, 2 and an offset text "+1e5"
        ax2.plot([0, 1, 2], [0, 1, 0])
        ax2.get_xticklabels()[1].set_fontweight("bold")  # a tick styled on its own
        fig.set_dpi(figstyle.DPI)
        return fig

    plain, flat = figure(), figure()
    want = pixels(plain)
    assert flatten_ticks(flat) == 2  # only ax1's x axis and ax2's y axis
    assert (pixels(flat) != want).any(axis=-1).sum() == 0
    assert flat.axes[0].yaxis.get_offset_text().get_text() == plain.axes[0].yaxis.get_offset_text().get_text() != ""
    assert flat.axes[1].get_xticklabels()[1].get_fontweight() == "bold"
    plt.close(plain)
    plt.close(flat)


def rows(errors):
    n = [100, 200, 400][: len(errors)]
    return pd.DataFrame({"case": "c", "solver": "s", "variant": "", "series": "s", "status": "ok", "n": n,
                         "l1_u": errors, "wall_s_min": [1e-3, 2e-3, 4e-3][: len(errors)], "wall_s_spread": 0.1,
                         "norm_l1_u": 1.0})


def drawn(out, jobs, bad=False):
    with Page("t", out_dir=out, jobs=jobs) as page:
        for i in range(7):
            page.img(f"errors-{i}", "alt", "convergence_figure", rows([1e-2 / (i + 1), 4e-3 / (i + 1), 1e-3]), "u",
                     Palette(["s"]), floor=1e-12)
        if bad:  # rows without the columns a convergence figure needs
            page.img("broken", "alt", "convergence_figure", pd.DataFrame({"x": [1]}), "u", Palette(["s"]))
        page.render_images()
    return page.images


def test_a_figure_is_the_same_png_whichever_process_draws_it(tmp_path):
    alone = drawn(tmp_path / "one", jobs=1)
    assert len(alone) == 7 and all(png[:8] == b"\x89PNG\r\n\x1a\n" for png in alone.values())
    assert drawn(tmp_path / "two", jobs=2) == alone  # a worker from the head, the main process from the tail
    assert drawn(tmp_path / "three", jobs=3) == alone


def test_a_failing_figure_stops_the_page_and_leaves_no_worker(tmp_path):
    for jobs in (1, 2):
        with pytest.raises(KeyError):
            drawn(tmp_path / f"bad{jobs}", jobs=jobs, bad=True)
        assert multiprocessing.active_children() == []
