"""The report of a small run (the harness-test solvers on two real cases):
the verdict comes first, every section is there and linked, failures are
grouped per series, figures are drawn from the CSV rows at >= 150 dpi, the
cheapest-method table interpolates and never extrapolates, older folders
and reference-based errors read right, and `pmbench report` rebuilds the
same page without any solver."""

import base64
import math
import re
import struct

import numpy as np
import pandas as pd
import pytest

from conftest import TEST_SOLVERS, run_cli
from pmbench.report import build_report, figures
from pmbench.report.colors import Palette
from pmbench.report.data import failure_kind, load
from pmbench.report.tables import order_note
from pmbench.report.winners import cost_to_reach
from pmbench.stability import default_plan
from pmbench.store import atomic_write_csv, read_csv


def small_run(out):
    """sod and dam-break-dry with exact-plus-bump (error ~ 1/n), sleeper and raiser (fails on purpose),
    a stability map of the sleeper and a scaling study."""
    common = ["--plugins", TEST_SOLVERS, "--out", out, "--quiet"]
    proc = run_cli("run", "sod", "dam-break-dry", "--solver", "exact-plus-bump", "--solver", "sleeper",
                   "--solver", "raiser", "--param", "seconds=0.01", "--param", "power=1.0", "--n", "40", "80",
                   "--jobs", "2", "--no-gate", *common)
    assert proc.returncode == 0, proc.stderr
    proc = run_cli("stability", "sod", "--solver", "sleeper", "--param-name", "seconds", "--cfl", "0.01", "0.2",
                   "--n", "40", "60", "--jobs", "2", "--no-report", *common)
    assert proc.returncode == 0, proc.stderr
    proc = run_cli("scaling", "sod", "--solver", "exact-plus-bump", "--n", "100", "200", "400", *common)
    assert proc.returncode == 0, proc.stderr
    return out


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    return small_run(tmp_path_factory.mktemp("report"))


@pytest.fixture(scope="module")
def page(report_dir):
    return (report_dir / "index.html").read_text()


def test_the_verdict_comes_first_with_every_kind_counted(report_dir, page):
    body = page.split("<body>", 1)[1]
    assert body.lstrip().startswith('<header class="verdict" id="verdict">')
    head = body.split("</header>", 1)[0]
    groups = read_csv(report_dir / "verdicts.csv")
    counts = groups["verdict"].value_counts().to_dict()
    for kind in ("pass", "expected failure", "unexpected failure", "fails expectation", "unexpected pass",
                 "no expectation"):
        assert f">{counts.get(kind, 0)} {kind}<" in head, kind
    assert counts["unexpected failure"] == 1  # raiser on sod
    assert "1 unexpected failure and 0 failing an expectation" in head and "the gate fails" in head
    assert "pmbench " in head and "numba" in head  # the build, one line
    assert 'Needs attention:</b> <a href="#case-sod">sod: raiser</a>' in page


def test_sections_in_order_every_link_resolves_and_images_are_150_dpi(report_dir, page):
    ids = re.findall(r'id="([^"]+)"', page)
    order = ["verdict", "overview", "winners", "cases", "case-dam-break-dry", "case-sod", "stability", "scaling",
             "failures", "about"]
    assert [i for i in ids if i in order] == order
    hrefs = re.findall(r'href="([^"]*)"', page)
    assert hrefs and all(h.startswith("#") and h[1:] in ids for h in hrefs)
    assert page.count('href="#verdict"') >= 8  # back-to-top links
    assert "http://" not in page and "https://" not in page and "<script" not in page
    imgs = re.findall(r'<img alt="[^"]*" width="(\d+)" height="(\d+)" src="data:image/png;base64,([^"]+)">', page)
    assert len(imgs) == 2 * 2 + 1 + 1  # two figures per case, one stability map, the scaling figure
    for w, h, b64 in imgs:
        png = base64.b64decode(b64)
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
        px_w, px_h = struct.unpack(">II", png[16:24])
        i = png.index(b"pHYs")
        ppm_x, _, unit = struct.unpack(">IIB", png[i + 4:i + 13])
        assert unit == 1 and ppm_x * 0.0254 >= 149.9  # the PNG says 150 dpi
        assert px_w * 96 / int(w) >= 150 and px_h * 96 / int(h) >= 150  # and is shown at it (96 CSS px per inch)
        assert int(w) <= 1160  # within the column
    md = (report_dir / "index.md").read_text()
    assert md.count("![") == len(imgs)
    for name in re.findall(r"\]\((figures/[^)]+)\)", md):
        assert (report_dir / name).exists()


def test_overview_cells_link_to_their_case_with_error_and_order(page):
    grid = page.split('<table class="overview">', 1)[1].split("</table>", 1)[0]
    cell = re.search(r'<a class="cell v-none" href="#case-dam-break-dry" title="exact-plus-bump on dam-break-dry: '
                     r'no expectation">([^<]+)<small>p ([-0-9.]+)</small>', grid)
    assert cell, grid[:2000]
    # exact-plus-bump's error is a hat of height 0.01 (100/n) and half-width 0.1 at x = 0, inside the dam
    # break's domain [-5, 5], on a particle set that holds the hat's vertices: L1 = 0.01 * (100/80) * 0.1
    # = 1.25e-3 at the finest n = 80, order exactly 1 (the 2% margin covers the quadrature of the error)
    assert float(cell.group(1)) == pytest.approx(1.25e-3, rel=0.02)
    assert float(cell.group(2)) == pytest.approx(1.0, abs=0.02)
    assert re.search(r'<a class="cell v-unexpected" href="#case-sod"[^>]*>failed<small>raised ZeroDivisionError', grid)


def test_failures_are_one_row_per_series_with_its_ns_and_collapsible(page):
    failures = page.split('id="failures"', 1)[1].split('id="about"', 1)[0]
    assert "<details open><summary>Failures nothing expected: 1 series, 2 runs</summary>" in failures
    rows = re.findall(r"<tr class=\"v-unexpected\">(.*?)</tr>", failures)
    assert len(rows) == 1
    assert ">raiser<" in rows[0] and ">40, 80<" in rows[0] and ">raised ZeroDivisionError<" in rows[0]


def test_case_table_shows_both_orders_and_the_failure_once(page):
    sod = page.split('id="case-sod"', 1)[1].split("<figure>", 1)[0]
    assert "order (fit)" in sod and "order (last pair)" in sod
    assert sod.count("ZeroDivisionError") == 1  # "failed at n = 40, 80: raised ZeroDivisionError", not once per n
    assert "failed at n = 40, 80: raised ZeroDivisionError" in sod


def test_figures_plot_the_rows_of_results_csv(report_dir):
    data = load(report_dir)
    rows = data.rows("sod")
    fig = figures.convergence_figure(rows, "rho", Palette(rows["solver"]))
    conv, wp = fig.axes[0], fig.axes[1]
    ok = rows[rows.status == "ok"]
    for ax, xcol in ((conv, "n"), (wp, "wall_s_min")):
        plotted = {ln.get_gid()[5:]: (ln.get_xdata(), ln.get_ydata()) for ln in ax.get_lines()
                   if (ln.get_gid() or "").startswith("data:")}
        assert set(plotted) == set(ok["series"])
        for lab, (xs, ys) in plotted.items():
            want = ok[ok.series == lab].sort_values(xcol)
            np.testing.assert_array_equal(np.asarray(xs, float), want[xcol].astype(float).to_numpy())
            np.testing.assert_array_equal(np.asarray(ys, float), want["l1_rho"].astype(float).to_numpy())
        if ax is wp:  # joined in order of cost
            assert all(np.all(np.diff(np.asarray(xs, float)) >= 0) for xs, _ in plotted.values())


def _rows(errors, times=None, spread=0.1):
    n = [100, 200, 400][: len(errors)]
    return pd.DataFrame({"case": "c", "solver": "s", "variant": "", "series": "s", "status": "ok", "n": n,
                         "l1_u": errors, "wall_s_min": times or [1e-3, 2e-3, 4e-3][: len(errors)],
                         "wall_s_spread": spread, "norm_l1_u": 1.0})


def test_round_off_and_zero_errors_sit_on_a_labelled_floor_without_stretching_the_axis():
    fig = figures.convergence_figure(_rows([1e-3, 0.0, 1e-17]), "u", Palette(["s"]), floor=1e-12)
    ax = fig.axes[0]
    (line,) = [ln for ln in ax.get_lines() if ln.get_gid() == "data:s"]
    ys = np.asarray(line.get_ydata(), float)
    assert ys[0] == 1e-3 and ys[1] == ys[2] == pytest.approx(1e-4)  # a decade below the smallest real error
    lo, _ = ax.get_ylim()
    assert lo >= 1e-5  # not stretched to 1e-17
    texts = [t.get_text() for t in ax.texts]
    assert any(t.startswith("exact: 0 or round-off") for t in texts)
    fig = figures.convergence_figure(_rows([1e-3, 0.0, 1e-17]), "u", Palette(["s"]), floor=1e-12,
                                     basis="vs reference (fv-reference, n = 12800)")
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert not any("exact" in t for t in texts) and any("round-off against the reference" in t for t in texts)
    assert "vs reference" in fig.axes[0].get_ylabel()


def test_cost_to_reach_interpolates_in_log_log_and_never_extrapolates():
    # error ~ 1/time between the two runs: 1e-2 at 1 s, 1e-4 at 100 s -> 1e-3 at 10 s
    c = cost_to_reach([100, 200], [1e-2, 1e-4], [1.0, 100.0], 1e-3)
    assert c.seconds == pytest.approx(10.0) and not c.upper_bound
    assert cost_to_reach([100, 200], [1e-2, 1e-3], [1.0, 2.0], 1e-4) is None  # finest n still above: not reached
    c = cost_to_reach([100, 200], [1e-5, 1e-6], [3.0, 5.0], 1e-4)
    assert c.seconds == 3.0 and c.upper_bound  # already below at the coarsest n: at most that run
    c = cost_to_reach([100, 200], [1e-2, 0.0], [1.0, 4.0], 1e-3)
    assert c.seconds == 4.0  # exactly zero: reached at that run's time
    c = cost_to_reach([200, 100], [1e-4, 1e-2], [100.0, 1.0], 1e-3)
    assert c.seconds == pytest.approx(10.0)  # in order of n, whatever the row order


def test_which_method_wins_names_the_cheapest_and_the_runner_up(page):
    table = page.split('<table class="winners">', 1)[1].split("</table>", 1)[0]
    sod = re.search(r'<a href="#case-sod">sod</a></td><td>rho</td><td>([^<]*)</td><td>([^<]*)</td><td>([^<]*)</td>', table)
    assert sod, table
    # L1 of exact-plus-bump = 1e-3 (100/n) <= 1e-2 at both n; the sleeper's error is its sampling, also below
    assert sod.group(1).startswith("exact-plus-bump: ≤ ") and "faster than sleeper" in sod.group(1)
    assert sod.group(3) == "not reached"  # 1e-4 would need n = 1000: never extrapolated


def test_order_note_when_fit_and_last_pair_disagree():
    assert order_note(-0.19, 1.07).startswith("fit and last pair differ by 1.26")
    assert order_note(1.95, 2.01) == ""


def test_failure_kinds_have_no_numbers_or_templates():
    assert failure_kind("time step collapsed to 1.79e-09 (particles closing in: gap 7.94e-09) at t = 0.0149") == \
        "time step collapsed"
    assert failure_kind("total energy changed by +0.89 of its scale (blow-up) at t = 0.02") == "total energy changed"
    assert failure_kind("negative pressure in the cell at x = 0.504375 at t = 0.0046") == "negative pressure in the cell"
    assert failure_kind("time limit of 120 s exceeded (the run did not stop)") == "time limit exceeded"


def test_stability_map_marks_the_default_and_hatches_failures():
    cells = [(0.5, 100, "ok", 1e-3, "", math.nan), (1.0, 100, "ok", 2e-3, "", math.nan),
             (2.0, 100, "failed", math.nan, "non-finite values in rho", 0.03)]
    fig = figures.stability_figure(cells, "cfl", "s on c", default=1.0, field="rho", kinds=["non-finite values in rho"])
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels == ["0.5", "1\n(default)", "2"]
    hatched = [p for p in ax.patches if p.get_hatch()]
    assert len(hatched) == 1
    assert "A\nt=0.03" in [t.get_text() for t in ax.texts]
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend == ["A: non-finite values in rho"]


def test_stability_section_takes_the_default_from_the_rows(page):
    assert "sleeper on sod: seconds × n" in page
    # the sleeper's default seconds is 0.2: its rows carry no "seconds" in their parameters
    stab = page.split('id="stability"', 1)[1].split('id="scaling"', 1)[0]
    assert "stability of sleeper on sod over seconds and n" in stab


def test_default_maps_reach_the_case_finest_default_n():
    class Declared:
        stability_defaults = {"case": "sod", "param": "dt", "values": [1e-3, 1e-2], "n": [100, 200, 400]}

    class Case:
        class run:
            resolutions = (100, 200, 400, 800)

    assert default_plan(Declared(), {"sod": Case()})[3] == [100, 200, 400, 800]


def test_a_folder_without_verdicts_reads_failed_rows_as_unexpected(report_dir, tmp_path):
    old = tmp_path / "old"
    old.mkdir()
    frame = read_csv(report_dir / "results.csv").drop(columns=["verdict", "verdict_detail"], errors="ignore")
    atomic_write_csv(old / "results.csv", frame)
    proc = run_cli("report", old)  # a process of its own, as a user runs it
    assert proc.returncode == 0, proc.stderr
    page = (old / "index.html").read_text()
    assert ">1 unexpected failure<" in page and f">{frame.groupby(['case', 'solver']).ngroups - 1} no expectation<" in page


def test_reference_errors_and_several_hosts_are_labelled(report_dir, tmp_path):
    ref = tmp_path / "ref"
    ref.mkdir()
    frame = read_csv(report_dir / "results.csv")
    sod = frame["case"] == "sod"
    frame.loc[sod, "error_basis"] = "vs reference (fv-reference, n = 12800)"
    frame.loc[sod & (frame["solver"] == "sleeper"), "host"] = "node-b"
    atomic_write_csv(ref / "results.csv", frame)
    proc = run_cli("report", ref)
    assert proc.returncode == 0, proc.stderr
    page = (ref / "index.html").read_text()
    sod_section = page.split('id="case-sod"', 1)[1].split('id="stability"', 1)[0]
    assert "Errors of this case are measured vs reference (fv-reference, n = 12800)" in sod_section
    assert "e-03 vs reference (fv-reference, n = 12800)" in sod_section
    assert "exact" not in sod_section.split("<figure>", 1)[0].lower().replace("exact-plus-bump", "")
    winners = page.split('<table class="winners">', 1)[1].split("</table>", 1)[0]
    assert "rho vs reference (fv-reference, n = 12800) (timings across hosts)" in winners
    assert "wall [s] (fastest repeat) across hosts" in sod_section


def test_report_rebuilds_the_same_page_without_solvers(report_dir):
    before = (report_dir / "index.html").read_bytes()
    pngs = {p.name: p.read_bytes() for p in (report_dir / "figures").glob("*.png")}
    (report_dir / "figures" / "keys.json").unlink()  # draw every figure again
    proc = run_cli("report", report_dir, env={"PMBENCH_PLUGINS": ""})  # the test solvers are not even loadable now
    assert proc.returncode == 0, proc.stderr
    assert (report_dir / "index.html").read_bytes() == before
    assert {p.name: p.read_bytes() for p in (report_dir / "figures").glob("*.png")} == pngs


def test_a_rebuild_draws_only_the_figures_whose_rows_changed(report_dir, tmp_path):
    import json
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(report_dir, copy)
    keys = json.loads((copy / "figures" / "keys.json").read_text())
    frame = read_csv(copy / "results.csv")
    frame.loc[(frame["case"] == "dam-break-dry") & (frame["n"] == 80), "l1_h"] *= 2
    atomic_write_csv(copy / "results.csv", frame)
    build_report(copy, jobs=1)
    new = json.loads((copy / "figures" / "keys.json").read_text())
    changed = {name for name in keys if keys[name] != new[name]}
    assert changed == {"errors-dam-break-dry", "profile-dam-break-dry"}  # both take that case's rows
    for name in ("errors-sod", "profile-sod", "scaling"):
        assert (copy / "figures" / f"{name}.png").read_bytes() == (report_dir / "figures" / f"{name}.png").read_bytes()
