"""How numbers and checks read on the report's figures and pages.

``fmt``: three significant digits, "–" for a missing or non-finite value; ``finite``: a
number that is neither NaN nor infinite (nor a bool); ``check_label``: a check's words
(``validation.vocabulary.metric_label``) without the "(–)" of a dimensionless norm.
"""
from __future__ import annotations

import numpy as np

from validation import vocabulary


def fmt(v, digits=3):
    """``digits`` significant digits; "–" for None, NaN or infinity."""
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "–"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, (int, float)):
        return f"{v:.{digits}g}"
    return str(v)


def finite(v) -> bool:
    """A number (not a bool) that is neither NaN nor infinite."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)


def check_label(m: dict) -> str:
    """A check's words without the '(–)' of a dimensionless norm."""
    words = m.get("label") or vocabulary.metric_label(m.get("kind", ""), None, m.get("name") or m.get("metric"))
    return words.removesuffix(" (–)")
