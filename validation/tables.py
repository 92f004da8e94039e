"""One HTML table builder for the report pages' sections (every cell escaped)."""
from __future__ import annotations

import html


def html_table(head, rows) -> str:
    """<table> with the header ``head`` and one row per entry of ``rows`` (cells as str())."""
    h = "".join(f"<th>{html.escape(str(c))}</th>" for c in head)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><tr>{h}</tr>{body}</table>"
