"""The report's one table builder: the Jinja2 macro ``table`` of ``validation/templates/macros.html``
(a header row in <thead>, repeated on every PDF page a table spans; every cell escaped unless given as
{"html": ...}), for the pages' templates and for the sections that Python writes."""
from __future__ import annotations

from pathlib import Path

TEMPLATES = Path(__file__).resolve().parent / "templates"


def env():
    import jinja2

    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)), autoescape=True,
                              trim_blocks=True, lstrip_blocks=True)


def html_table(head, rows, cls="") -> str:
    """<table> with the header ``head`` and one row per entry of ``rows`` (cells as str(), escaped,
    or {"html": ..., "class": ..., "title": ...})."""
    t = env().from_string('{% from "macros.html" import table %}{{ table(head, rows, cls=cls) }}')
    return t.render(head=[str(h) for h in head],
                    rows=[[c if isinstance(c, dict) else str(c) for c in row] if not isinstance(row, dict) else row
                          for row in rows], cls=cls)
