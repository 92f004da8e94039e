"""The HTML report and the PDF: figures, a page per benchmark, the index."""
