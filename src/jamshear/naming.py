"""Canonical floats and float-tolerant selection: the one home of both.

* :func:`canon` -- the canonical string of a float for file paths, wildcards and
  JSON keys: ``canon(0.1 + 0.7)`` gives ``'0.8'`` rather than ``'0.7999999999999999'``.
  Numbers are rounded to 10 significant digits, then printed with Python's shortest
  round-trip repr (``1e-07``, ``0.87``, ``0``); the inverse is ``float``.
* :func:`canon_float` -- ``float(canon(x))``, the value that run keys carry.
* :func:`close` -- ``a == b`` with the one relative tolerance :data:`REL_TOL`
  (scalars or arrays; exact for 0; NaN matches nothing).
* :func:`select` -- the rows of a dataset (dimension ``run`` or ``loop``) whose
  coordinates match given values with that tolerance.

Every run key is canonical (10 significant digits), so two keys that denote the same
number differ by at most one unit in the tenth digit: 1e-9 relative separates every
pair of distinct canonical values and matches every pair of equal ones.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from jamshear.errors import JamshearError

#: regular expression matching every string that :func:`canon` can produce
CANON_FLOAT_RE = r"(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:e[-+][0-9]+)?"

#: the relative tolerance of every float comparison of coordinates (see module doc)
REL_TOL = 1e-9


def canon(x: float) -> str:
    """Return the canonical string of a non-negative float (10 significant digits)."""
    v = float(f"{float(x):.10g}")
    if v == 0.0:
        return "0"
    s = repr(v)
    if s.endswith(".0"):
        s = s[:-2]
    return s


def canon_float(x: float) -> float:
    """The canonical float ``float(canon(x))`` (10 significant digits)."""
    return float(f"{float(x):.10g}")


def is_canon(s: str) -> bool:
    """True if ``s`` is exactly the canonical form of the number it denotes."""
    if not re.fullmatch(CANON_FLOAT_RE, s):
        return False
    return canon(float(s)) == s


def close(a: Any, b: Any, rel: float = REL_TOL) -> Any:
    """``a == b`` within ``rel`` relative to the larger magnitude (exact for 0).

    Works elementwise on arrays (returns a bool array) and on scalars (returns a bool);
    NaN is close to nothing.
    """
    a_arr = np.asarray(a, dtype=float)
    b_arr = np.asarray(b, dtype=float)
    with np.errstate(invalid="ignore"):
        out = np.abs(a_arr - b_arr) <= rel * np.maximum(np.abs(a_arr), np.abs(b_arr))
    return bool(out) if out.ndim == 0 else out


def row_dim(ds: Any) -> str:
    """The row dimension of a pipeline dataset: ``run`` (dataset.nc) or ``loop``."""
    for dim in ("run", "loop"):
        if dim in ds.dims:
            return dim
    raise JamshearError(
        f"select: the dataset has neither a 'run' nor a 'loop' dimension (dims: {list(ds.dims)})"
    )


def select(ds: Any, **coords: Any) -> Any:
    """Rows of ``ds`` whose coordinates match, with float tolerance :data:`REL_TOL`.

    Each value is a number (or string), a sequence of them (any of which matches) or
    ``None`` (no constraint). Works on a dataset with or without the MultiIndex, on
    ``run`` or on ``loop``. A coordinate the dataset lacks is an error naming what it
    has. Example: ``select(ds, mu=0.01, gamma0=[1e-7, 1e-6])``.
    """
    dim = row_dim(ds)
    n = int(ds.sizes[dim])
    mask = np.ones(n, dtype=bool)
    for name, value in coords.items():
        if value is None:
            continue
        if name not in ds.coords and name not in ds.data_vars:
            raise JamshearError(
                f"select: no coordinate {name!r}; available: "
                f"{sorted(str(c) for c in ds.coords if ds[c].dims == (dim,))}"
            )
        arr = np.asarray(ds[name].values)
        values = value if isinstance(value, (list, tuple, np.ndarray)) else [value]
        m = np.zeros(n, dtype=bool)
        for v in values:
            if np.issubdtype(arr.dtype, np.number) and not isinstance(v, str):
                m |= close(arr, float(v))
            else:
                m |= arr == v
        mask &= m
    return ds.isel({dim: np.flatnonzero(mask)})
