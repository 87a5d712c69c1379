"""The report read in a real browser (headless Chromium, 1400 px wide), as a
reader opens it: the verdict is the body's first block and on the first
screen, every link lands on an element, every figure decodes and is shown
at 150 dpi or more, and the page asks the network for nothing.

The page itself has no script: the test reads the rendered page through a
copy with one inline probe script that writes what it measured into the
DOM (``--dump-dom``). Skipped, saying so, where chromium is not installed."""

import html
import json
import re
import shutil
import subprocess

import matplotlib.image
import numpy as np
import pytest

from conftest import TEST_SOLVERS, run_cli

CHROMIUM = shutil.which("chromium")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install chromium): "
                                "the report was not checked in a browser")
WIDTH, HEIGHT = 1400, 1800
PROBE = """<script>
window.addEventListener("load", function () {
  function box(e) { var r = e.getBoundingClientRect(); return [r.top + window.scrollY, r.bottom + window.scrollY]; }
  var first = document.body.firstElementChild, line = document.getElementById("verdict-line");
  var out = {first: first.tagName + "#" + first.id, first_box: box(first), line_box: line ? box(line) : null,
             line_text: line ? line.textContent : "", body_width: document.body.getBoundingClientRect().width};
  out.images = Array.prototype.map.call(document.images, function (i) {
    var r = i.getBoundingClientRect();
    return {complete: i.complete, nw: i.naturalWidth, nh: i.naturalHeight, w: r.width, h: r.height};
  });
  out.ids = Array.prototype.map.call(document.querySelectorAll("[id]"), function (e) { return e.id; });
  out.hrefs = Array.prototype.map.call(document.querySelectorAll("[href]"), function (e) { return e.getAttribute("href"); });
  out.srcs = Array.prototype.map.call(document.querySelectorAll("[src]"), function (e) { return e.getAttribute("src").slice(0, 30); });
  var pre = document.createElement("pre");
  pre.id = "probe-result";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>"""


def chromium(tmp, *args):
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--no-first-run", f"--user-data-dir={tmp / 'profile'}",
           '--host-resolver-rules=MAP * ~NOTFOUND', f"--window-size={WIDTH},{HEIGHT}", "--hide-scrollbars", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def page_requests(net_log) -> list[str]:
    """The URLs the page asked for: requests whose initiator is an origin (the browser's own
    background requests, e.g. its component updater, are "not an origin")."""
    log = json.loads(net_log.read_text())
    names = {v: k for k, v in log["constants"]["logEventTypes"].items()}
    return [e["params"]["url"] for e in log["events"]
            if names.get(e["type"]) == "URL_REQUEST_START_JOB" and "url" in e.get("params", {})
            and e["params"].get("initiator") != "not an origin"]


def probed(tmp, source, name):
    """Open a copy of the page with the probe; returns (what the probe measured, the page's network requests)."""
    copy = tmp / f"{name}.html"
    copy.write_text(source.replace("</body>", PROBE + "</body>"))
    net = tmp / f"{name}-net.json"
    proc = chromium(tmp, f"--log-net-log={net}", "--virtual-time-budget=10000", "--dump-dom", copy.as_uri())
    assert proc.returncode == 0, proc.stderr[-2000:]
    m = re.search(r'<pre id="probe-result">(.*?)</pre>', proc.stdout, re.S)
    assert m, "the probe did not run: " + proc.stdout[-500:]
    return json.loads(html.unescape(m.group(1))), page_requests(net)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("browser")
    common = ["--plugins", TEST_SOLVERS, "--out", out, "--quiet"]
    proc = run_cli("run", "sod", "dam-break-dry", "--solver", "exact-plus-bump", "--solver", "sleeper", "--solver",
                   "raiser", "--param", "seconds=0.01", "--n", "40", "80", "--jobs", "2", "--no-gate", "--no-report",
                   *common)  # raiser fails on purpose
    assert proc.returncode == 0, proc.stderr
    proc = run_cli("stability", "sod", "--solver", "exact-plus-bump", "--param-name", "height", "--cfl", "0.01", "0.1",
                   "--n", "40", "80", "--jobs", "2", *common)
    assert proc.returncode == 0, proc.stderr
    return out


@pytest.fixture(scope="module")
def browsed(report, tmp_path_factory):
    return probed(tmp_path_factory.mktemp("chromium"), (report / "index.html").read_text(), "page")


def test_the_verdict_is_the_first_block_and_on_the_first_screen(report, browsed, tmp_path):
    probe, _ = browsed
    assert probe["first"] == "HEADER#verdict"
    top, bottom = probe["line_box"]
    assert 0 <= top < bottom <= HEIGHT
    assert "unexpected failure" in probe["line_text"] and "the gate fails" in probe["line_text"]
    shot = tmp_path / "first-screen.png"
    proc = chromium(tmp_path, f"--screenshot={shot}", (report / "index.html").as_uri())
    assert proc.returncode == 0 and shot.exists(), proc.stderr[-2000:]
    pixels = (matplotlib.image.imread(shot)[..., :3] * 255).round()
    assert pixels.shape[:2] == (HEIGHT, WIDTH)
    # the verdict line is drawn there, in its colour (the failing gate's #8b0000)
    band = pixels[int(top):int(bottom) + 1]
    red = np.all(np.abs(band - np.array([139, 0, 0])) <= 40, axis=-1)
    assert red.sum() > 500, red.sum()


def test_every_link_resolves_to_an_element(browsed):
    probe, _ = browsed
    ids = set(probe["ids"])
    assert len(ids) == len(probe["ids"])  # ids are unique
    assert probe["hrefs"], "no links at all"
    bad = [h for h in probe["hrefs"] if not (h.startswith("#") and h[1:] in ids)]
    assert not bad
    for section in ("overview", "winners", "cases", "case-sod", "case-dam-break-dry", "stability", "failures"):
        assert f"#{section}" in probe["hrefs"], section


def test_every_image_decodes_at_150_dpi_or_more(browsed):
    probe, _ = browsed
    assert len(probe["images"]) == 2 * 2 + 1  # profiles and errors per case, one stability map
    for img in probe["images"]:
        assert img["complete"] and img["nw"] > 0 and img["nh"] > 0
        assert img["w"] <= probe["body_width"]  # within the column
        assert img["nw"] * 96 / img["w"] >= 150 - 1e-6 and img["nh"] * 96 / img["h"] >= 150 - 1e-3


def test_the_page_asks_the_network_for_nothing(browsed, tmp_path, report):
    probe, requests = browsed
    assert requests == []
    assert all(s.startswith("data:image/png;base64,") for s in probe["srcs"])
    # the check sees a request when there is one: the same page with one remote image and style sheet
    source = (report / "index.html").read_text().replace(
        "</body>", '<img src="http://example.invalid/x.png"><link rel="stylesheet" href="https://example.invalid/a.css">'
        "</body>")
    _, requests = probed(tmp_path, source, "remote")
    assert sorted(requests) == ["http://example.invalid/x.png", "https://example.invalid/a.css"]
