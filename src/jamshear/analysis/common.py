"""Small helpers shared by the estimators: least-squares errors and JSON-safe values.

* :func:`lsq_cov` -- the parameter covariance of a least-squares fit, scaled by the
  reduced chi^2 (as ``scipy.optimize.curve_fit``); used by every fit of the analysis.
* :func:`value_error` -- the ``{"value", "stderr"}`` pair of every fitted number.
* :func:`null_value` -- the ``{"value": None, "stderr": None, "reason"}`` of a number
  that could not be computed.
* :func:`jsonable` -- numpy scalars/arrays to Python, NaN/inf to None, for strict JSON.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["finite_or_none", "jsonable", "lsq_cov", "null_value", "value_error"]


def lsq_cov(jac: np.ndarray, resid: np.ndarray) -> tuple[np.ndarray, float]:
    """Covariance (J^T J)^-1 scaled by the reduced chi^2, as scipy's curve_fit does.

    Returns (covariance, reduced chi^2). The pseudo-inverse drops singular values
    below machine precision; a rank-deficient Jacobian gives an all-NaN covariance,
    and no degree of freedom (n = p) a NaN chi^2 (so NaN errors), rather than a
    covariance that looks meaningful.
    """
    n, p = jac.shape
    dof = n - p
    chi2_red = float(np.sum(resid**2) / dof) if dof > 0 else float("nan")
    _, s, vt = np.linalg.svd(jac, full_matrices=False)
    thresh = np.finfo(float).eps * max(jac.shape) * (s[0] if s.size else 0.0)
    keep = s > thresh
    s, vt = s[keep], vt[keep]
    cov = (vt.T / s**2) @ vt
    if keep.sum() < p:
        cov = np.full((p, p), np.nan)
    return cov * chi2_red, chi2_red


def value_error(value: float, stderr: float) -> dict[str, float]:
    """The ``{"value", "stderr"}`` pair used throughout the outputs."""
    return {"value": float(value), "stderr": float(stderr)}


def null_value(reason: str) -> dict[str, Any]:
    """A number that could not be computed: value and stderr None, and why."""
    return {"value": None, "stderr": None, "reason": reason}


def finite_or_none(x: Any) -> float | None:
    """A JSON-safe float: NaN/inf (or not a number) -> None."""
    if x is None:
        return None
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def jsonable(obj: Any) -> Any:
    """Recursively convert numpy scalars/arrays to Python and NaN/inf to None."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [jsonable(v) for v in obj.tolist()]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return finite_or_none(obj)
    return obj
