"""Canonical formatting of floats for file paths and wildcards.

``canon(0.1 + 0.7)`` gives ``'0.8'`` rather than ``'0.7999999999999999'``; the
inverse is ``float``. Numbers are rounded to 10 significant digits, then printed
with Python's shortest round-trip repr (``1e-07``, ``0.87``, ``0``).
"""

from __future__ import annotations

import re

#: regular expression matching every string that :func:`canon` can produce
CANON_FLOAT_RE = r"(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:e[-+][0-9]+)?"


def canon(x: float) -> str:
    """Return the canonical string of a non-negative float (10 significant digits)."""
    v = float(f"{float(x):.10g}")
    if v == 0.0:
        return "0"
    s = repr(v)
    if s.endswith(".0"):
        s = s[:-2]
    return s


def is_canon(s: str) -> bool:
    """True if ``s`` is exactly the canonical form of the number it denotes."""
    if not re.fullmatch(CANON_FLOAT_RE, s):
        return False
    return canon(float(s)) == s
