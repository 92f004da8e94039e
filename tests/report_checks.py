"""Checks of a written report folder, as a reader would meet it: every figure a page references
exists, every table has a header row, and no table heading is a raw metric id (the fast tier runs
them over a synthetic report, the full tier over the smoke profile's)."""
from __future__ import annotations

import html.parser
import re
from pathlib import Path


class _Page(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.tables, self._stack, self._text = [], [], [], None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.images.append(a.get("src", ""))
        elif tag == "table":
            self.tables.append({"thead": False, "th": [], "rows": 0})
            self._stack.append(self.tables[-1])
        elif tag == "thead" and self._stack:
            self._stack[-1]["thead"] = True
        elif tag == "tr" and self._stack:
            self._stack[-1]["rows"] += 1
        elif tag == "th" and self._stack:
            self._text = []

    def handle_endtag(self, tag):
        if tag == "table" and self._stack:
            self._stack.pop()
        elif tag == "th" and self._stack and self._text is not None:
            self._stack[-1]["th"].append("".join(self._text).strip())
            self._text = None

    def handle_data(self, data):
        if self._text is not None:
            self._text.append(data)


def read(page: Path) -> _Page:
    p = _Page()
    p.feed(Path(page).read_text())
    return p


def problems(report_dir, metric_ids=()) -> list[str]:
    """What is wrong with the pages of ``report_dir``; empty when nothing is."""
    out = []
    ids = {m for m in metric_ids if "_" in m}
    pages = sorted(Path(report_dir).glob("*.html"))
    if not pages:
        return [f"{report_dir}: no pages"]
    for page in pages:
        p = read(page)
        for src in p.images:
            if not src or src.startswith(("http:", "https:", "data:")):
                continue
            if not (page.parent / src).is_file():
                out.append(f"{page.name}: figure {src} does not exist")
        for i, t in enumerate(p.tables):
            if not t["thead"] or not t["th"]:
                out.append(f"{page.name}: table {i + 1} has no header row")
            for h in t["th"]:
                if h in ids or re.fullmatch(r"[a-z0-9]+(_[a-z0-9]+)+", h):
                    out.append(f"{page.name}: table {i + 1} is headed by the identifier {h!r}")
    return out
