"""The report's PDF: its HTML pages (index, every benchmark, the studies) as one document,
typeset by WeasyPrint (A4) with the print rules of the one stylesheet: a table of contents,
each page from a new page, the machine records (resolved scenes, OpenFOAM records) in an
appendix, a link to another of the pages turned into a link inside the document.
"""
from __future__ import annotations

import html
import re
from pathlib import Path

from validation.report.pages import CSS


def _body(page: Path) -> str:
    text = Path(page).read_text()
    m = re.search(r"<body[^>]*>(.*)</body>", text, re.S)
    return m.group(1) if m else text


RECORDS = re.compile(r"<!--records-->(.*?)<!--/records-->", re.S)


def pdf_html(pages) -> str:
    """The report's own pages (index first) as one HTML document for print: a table of contents, each
    page's body in a section of its own (each from a new page), the machine records (resolved scenes,
    OpenFOAM records) moved to an appendix, and a link to another of the pages turned into a link inside
    the document. The pages lie in one folder, so their figures' relative paths hold."""
    pages = [Path(p) for p in pages]
    names = {p.name for p in pages}

    def local(m):
        target = m.group(2)
        return f'{m.group(1)}"#page-{Path(target).stem}"' if target in names else m.group(0)

    sections, appendix, toc = [], [], []
    for p in pages:
        body = _body(p)
        title = re.search(r"<h1[^>]*>(.*?)</h1>", body, re.S)
        toc.append((p.stem, re.sub(r"<[^>]+>", "", title.group(1)).strip() if title else p.stem))
        for rec in RECORDS.findall(body):
            # open the <details> for print, each record under its benchmark's name
            rec = rec.replace("<details>", "<details open>")
            appendix.append(f'<h2>{html.escape(toc[-1][1])}</h2>{rec}')
        body = RECORDS.sub('<p class="small">The resolved SPH scene, the OpenFOAM run record and the versions are in '
                           'the <a href="#appendix">appendix</a>.</p>', body)
        sections.append(f'<section class="report-page" id="page-{p.stem}">'
                        + re.sub(r'(href=)["\']([^"\'#]+)["\']', local, body) + "</section>")
    toc_html = ('<section class="toc" id="contents"><h1>SPH-LES validation report: contents</h1><ol>'
                + "".join(f'<li><a href="#page-{stem}">{html.escape(t)}</a></li>' for stem, t in toc)
                + ('<li><a href="#appendix">Appendix: machine records</a></li>' if appendix else "") + "</ol></section>")
    appendix_html = ('<section class="appendix" id="appendix"><h1>Appendix: machine records</h1>'
                     '<p class="small">The resolved SPH scene of each benchmark\'s finest SPH run and the run record of '
                     'its finest OpenFOAM run, as the pages\' "What made these results" names them.</p>'
                     + "".join(appendix) + "</section>") if appendix else ""
    return (f'<!doctype html><html><head><meta charset="utf-8"><title>SPH-LES validation report</title>'
            f"<style>{CSS}</style></head><body>{toc_html}{''.join(sections)}{appendix_html}</body></html>")


def write_pdf(pages, out_path) -> int:
    """The PDF: the report's HTML pages (index, every benchmark, the studies), in that order, typeset
    by WeasyPrint with the print part of the stylesheet; returns the number of PDF pages."""
    import weasyprint

    pages = [Path(p) for p in pages]
    document = weasyprint.HTML(string=pdf_html(pages), base_url=str(pages[0].parent.resolve())).render()
    document.write_pdf(out_path)
    return len(document.pages)
