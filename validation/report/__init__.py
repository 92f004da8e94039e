"""The HTML report and the PDF: figures, a page per benchmark, the index.

- ``style``: the palette (one colour per solver and phase, shades per resolution);
- ``text``: how numbers and checks read (significant digits, a check's words);
- ``tables``: the Jinja2 templates (``templates/``), the one stylesheet (``report.css``)
  and the one table builder;
- ``figures``: the generic figures of a benchmark's page and of the index;
- ``pages``: a benchmark's page and the index, from the templates;
- ``pdf``: the pages typeset as one PDF (WeasyPrint).

``style`` and ``tables`` are what a benchmark's own figures and tables
(``validation.benchmarks``) use too; the rest stands above the scoring
(``validation.scoring``) and reads what it wrote.
"""
