"""The report's templates, its one stylesheet and its one table builder.

The Jinja2 templates lie in ``templates/`` beside this module (``env``), with the
stylesheet ``report.css`` (screen and print; ``stylesheet``) that every page inlines, the
study page included. ``html_table`` is the macro ``table`` of ``templates/macros.html`` (a
header row in <thead>, repeated on every PDF page a table spans; every cell escaped unless
given as {"html": ...}), for the pages' templates and for the sections that Python writes
(a benchmark's own tables too)."""
from __future__ import annotations

from pathlib import Path

TEMPLATES = Path(__file__).resolve().parent / "templates"


def env():
    import jinja2

    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)), autoescape=True,
                              trim_blocks=True, lstrip_blocks=True)


def stylesheet() -> str:
    """The report's one stylesheet (screen and print), inlined in every page."""
    return (TEMPLATES / "report.css").read_text()


def html_table(head, rows, cls="") -> str:
    """<table> with the header ``head`` and one row per entry of ``rows`` (cells as str(), escaped,
    or {"html": ..., "class": ..., "title": ...})."""
    t = env().from_string('{% from "macros.html" import table %}{{ table(head, rows, cls=cls) }}')
    return t.render(head=[str(h) for h in head],
                    rows=[[c if isinstance(c, dict) else str(c) for c in row] if not isinstance(row, dict) else row
                          for row in rows], cls=cls)
