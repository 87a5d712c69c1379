"""The report of a small run: every section, embedded PNGs that decode, a
summary row per run (failed ones included), figures drawn from the CSV rows,
and `pmbench report` rebuilding the same page without any solver."""

import base64
import io
import os
import re

import matplotlib.image
import numpy as np
import pytest

from conftest import run_cli
from pmbench.report import figures
from pmbench.report.colors import Palette
from pmbench.store import read_csv


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    plugins = os.path.join(os.path.dirname(__file__), "fixtures", "solvers")
    proc = run_cli("run", "sod", "dam-break-dry", "--solver", "exact-plus-bump", "--solver", "sleeper",
                   "--solver", "raiser", "--plugins", plugins, "--param", "seconds=0.01", "--param", "power=1.0",
                   "--n", "40", "80", "--out", out, "--jobs", "2", "--quiet", "--no-gate")  # raiser fails on purpose
    assert proc.returncode == 0, proc.stderr
    proc = run_cli("stability", "sod", "--solver", "sleeper", "--param-name", "seconds", "--cfl", "0.01", "0.02",
                   "--n", "40", "60", "--plugins", plugins, "--out", out, "--jobs", "2", "--quiet")
    assert proc.returncode == 0, proc.stderr
    return out


def test_page_has_every_section_and_embedded_pngs(report_dir):
    page = (report_dir / "index.html").read_text()
    for heading in ("Summary", "Cases", "sod: Sod shock tube", "Profiles at the finest n",
                    "Convergence, work-precision and conservation", "Stability maps", "family test", "Cost scaling",
                    "Failures"):
        assert f">{heading}<" in page, heading
    for item in ("git commit", "machine", "Python / numba / numpy", "commands", "pmbench run sod dam-break-dry"):
        assert item in page
    imgs = re.findall(r'<img alt="[^"]*" src="([^"]+)">', page)
    assert len(imgs) == 2 * 2 + 1  # two figures per case, one stability map
    for src in imgs:
        assert src.startswith("data:image/png;base64,")
        data = base64.b64decode(src.split(",", 1)[1])
        arr = matplotlib.image.imread(io.BytesIO(data), format="png")
        assert arr.ndim == 3 and arr.shape[0] > 100 and arr.shape[1] > 100
    assert "http://" not in page and "https://" not in page  # nothing fetched from the network
    md = (report_dir / "index.md").read_text()
    for name in re.findall(r"\]\((figures/[^)]+)\)", md):
        assert (report_dir / name).exists()
    assert md.count("![") == len(imgs)


def test_summary_has_a_row_per_run_including_failed(report_dir):
    page = (report_dir / "index.html").read_text()
    summary = page.split(">Summary<", 1)[1].split("</table>", 1)[0]
    rows = re.findall(r"<tr( class=\"[a-z]+\")?><td>([^<]*)</td><td>([^<]*)</td>", summary)
    pairs = {(r[1], r[2]) for r in rows}
    assert pairs == {("sod", "exact-plus-bump"), ("sod", "sleeper"), ("sod", "raiser"), ("dam-break-dry", "exact-plus-bump")}
    failed = [r for r in rows if r[0] == ' class="failed"']
    assert [(r[1], r[2]) for r in failed] == [("sod", "raiser")]
    assert "FAILED: raised ZeroDivisionError" in summary


def test_figures_plot_the_rows_of_results_csv(report_dir):
    results = read_csv(report_dir / "results.csv")
    fig = figures.convergence_figure(results, "sod", "rho", Palette(results["solver"]))
    conv, wp = fig.axes[0], fig.axes[1]
    for ax, xcol in ((conv, "n"), (wp, "wall_s")):
        plotted = {ln.get_gid()[5:]: (ln.get_xdata(), ln.get_ydata()) for ln in ax.get_lines()
                   if (ln.get_gid() or "").startswith("data:")}
        expected = results[(results.case == "sod") & (results.status == "ok")]
        assert set(plotted) == set(expected["solver"])
        for solver, (xs, ys) in plotted.items():
            rows = expected[expected.solver == solver]
            got = sorted(zip(np.asarray(xs, float), np.asarray(ys, float)))
            want = sorted(zip(rows[xcol].astype(float), rows["l1_rho"].astype(float)))
            np.testing.assert_array_equal(np.array(got), np.array(want))


def test_report_rebuilds_the_same_page_without_solvers(report_dir):
    before = (report_dir / "index.html").read_bytes()
    pngs = {p.name: p.read_bytes() for p in (report_dir / "figures").glob("*.png")}
    env = {"PMBENCH_PLUGINS": ""}  # the test solvers are not even loadable now
    proc = run_cli("report", report_dir, env=env)
    assert proc.returncode == 0, proc.stderr
    assert (report_dir / "index.html").read_bytes() == before
    assert {p.name: p.read_bytes() for p in (report_dir / "figures").glob("*.png")} == pngs


def test_stability_csv_holds_the_swept_grid(report_dir):
    stab = read_csv(report_dir / "stability.csv")
    assert set(zip(stab["value"], stab["n"])) == {(0.01, 40), (0.01, 60), (0.02, 40), (0.02, 60)}
    assert set(stab["param"]) == {"seconds"} and set(stab["status"]) == {"ok"}
