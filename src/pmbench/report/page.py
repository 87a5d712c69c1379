"""One document, two renderings: a self-contained HTML page (PNG figures
embedded as data URIs, no script, nothing fetched) and Markdown (figures as
files in ``figures/``). Blocks are added in reading order; figures are
drawn in parallel processes from the moment they are added (:mod:`.drawer`)."""

from __future__ import annotations

import base64
import html

from .colors import verdict_class
from .drawer import Drawer
from .page_css import CSS

TOP = "verdict"  # the id of the first block: where every "top" link goes


def esc(x) -> str:
    return html.escape(str(x))


class Link:
    """A table cell that links to an anchor of the page."""

    def __init__(self, text, href):
        self.text, self.href = str(text), href

    def __str__(self):
        return self.text


class Verdict:
    """A table cell showing a verdict as a coloured chip."""

    def __init__(self, verdict):
        self.verdict = str(verdict)

    def __str__(self):
        return self.verdict


class Page:
    """``out_dir`` given: figures are drawn (or taken from the cache) from the moment they are
    added, in ``jobs`` processes (default: cores), while the rest of the page is laid out."""

    def __init__(self, title: str, out_dir=None, jobs: int | None = None):
        self.title = title
        self.blocks: list[tuple] = []
        self.images: dict[str, bytes] = {}
        self._jobs: list[tuple] = []
        self._drawer = Drawer(out_dir, jobs) if out_dir is not None else None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._drawer is not None:
            self._drawer.close()

    def add(self, *block):
        self.blocks.append(block)

    def h(self, level, text, anchor=None, top=True):
        self.add("h", level, text, anchor, top)

    def p(self, text, cls=""):
        self.add("p", text, cls)

    def table(self, headers, rows, classes=None, cls=""):
        self.add("table", headers, rows, classes or [""] * len(rows), cls)

    def details(self, summary, open_=False):
        self.add("details", summary, open_)

    def end_details(self):
        self.add("/details")

    def img(self, name, alt, builder: str, *args, profiles: bool = False, caption: bool = True, **kwargs):
        """A figure drawn by ``figures.<builder>(*args, **kwargs[, load_profile=...])``."""
        self._jobs.append((name, builder, args, kwargs, profiles))
        self.add("img", name, alt, caption)
        if self._drawer is not None:
            self._drawer.add(name, builder, args, kwargs, profiles)

    def render_images(self, out_dir=None, jobs: int | None = None) -> None:
        """Wait for every figure (:mod:`.drawer`): those whose inputs changed since they were last
        drawn (:mod:`.figcache`) are drawn, the others read from the cache. A page made without
        ``out_dir`` starts drawing here, in ``out_dir``."""
        if self._drawer is None:
            self._drawer = Drawer(out_dir, jobs)
            for job in self._jobs:
                self._drawer.add(*job)
        self.images.update(self._drawer.finish())
        self.keys, self.drawn = self._drawer.keys, self._drawer.drawn

    # --- HTML -----------------------------------------------------------------------
    def html(self) -> str:
        out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
               '<meta name="viewport" content="width=device-width, initial-scale=1">',
               f"<title>{esc(self.title)}</title><style>{CSS}</style></head><body>"]
        for b in self.blocks:
            out.append(getattr(self, "_html_" + b[0].replace("/", "end_"))(*b[1:]))
        out.append("</body></html>")
        return "\n".join(out) + "\n"

    def _html_raw(self, text, md=""):
        return text

    def _html_h(self, level, text, anchor, top):
        aid = f' id="{esc(anchor)}"' if anchor else ""
        link = f'<a class="top" href="#{TOP}">↑ top</a>' if top else ""
        return f"<h{level}{aid}>{esc(text)}{link}</h{level}>"

    def _html_p(self, text, cls):
        return f'<p class="{cls}">{esc(text)}</p>' if cls else f"<p>{esc(text)}</p>"

    def _html_details(self, summary, open_):
        return f"<details{' open' if open_ else ''}><summary>{esc(summary)}</summary>"

    def _html_end_details(self):
        return "</details>"

    def _html_table(self, headers, rows, classes, cls):
        out = [f'<table class="{cls}">' if cls else "<table>", "<thead><tr>"
               + "".join(f"<th>{esc(h)}</th>" for h in headers) + "</tr></thead><tbody>"]
        for r, c in zip(rows, classes):
            attr = f' class="{verdict_class(c)}"' if c else ""
            out.append(f"<tr{attr}>" + "".join(f"<td>{cell_html(x)}</td>" for x in r) + "</tr>")
        out.append("</tbody></table>")
        return "".join(out)

    def _html_img(self, name, alt, caption=True):
        from .figstyle import css_size

        data = self.images[name]
        w, h = css_size(data)
        b64 = base64.b64encode(data).decode("ascii")
        cap = f"<figcaption>{esc(alt)}</figcaption>" if caption else ""
        return f'<figure><img alt="{esc(alt)}" width="{w}" height="{h}" src="data:image/png;base64,{b64}">{cap}</figure>'

    # --- Markdown ---------------------------------------------------------------------
    def markdown(self) -> str:
        out = []
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                out.append("#" * b[1] + " " + b[2] + "\n")
            elif kind == "p":
                out.append(b[1] + "\n")
            elif kind == "raw":
                if b[2]:
                    out.append(b[2] + "\n")
            elif kind == "details":
                out.append(f"**{b[1]}**\n")
            elif kind == "table":
                headers, rows = b[1], b[2]
                out.append("| " + " | ".join(headers) + " |")
                out.append("|" + "---|" * len(headers))
                for r in rows:
                    out.append("| " + " | ".join(_md_cell(x) for x in r) + " |")
                out.append("")
            elif kind == "img":
                out.append(f"![{b[2]}](figures/{b[1]}.png)\n")
        return "\n".join(out).rstrip() + "\n"


def cell_html(x) -> str:
    if isinstance(x, Link):
        return f'<a href="#{esc(x.href)}">{esc(x.text)}</a>'
    if isinstance(x, Verdict):
        return chip(x.verdict)
    return esc(x)


def chip(verdict: str, text: str | None = None) -> str:
    return f'<span class="chip {verdict_class(verdict)}">{esc(text if text is not None else verdict)}</span>'


def _md_cell(x) -> str:
    return str(x).replace("|", "\\|").replace("\n", " ")
