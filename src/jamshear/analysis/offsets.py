"""Which nominal phi - phi_c a run belongs to: the one home of offset matching.

A run of a ``phi_offset`` block sits on the saved compression state nearest phi_c +
offset (:func:`jamshear.pipeline.sweep.snap_phi`), so its phi - phi_c differs from the
nominal offset by up to half the grid step (0.0097 for 0.01), by sample. The figures,
the report and the systematics all find such runs again with these functions; the
tolerance itself (:func:`jamshear.pipeline.sweep.snap_tolerance`) comes from the
pipeline layer above, passed in by the caller.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

#: tolerance of a computed phi - phi_c against a requested offset: relative and absolute
#: (phi_c carries ~1e-9 of round-off, an offset may be as small as 1e-4)
OFFSET_RTOL = 1e-6
OFFSET_ATOL = 1e-9


def offset_match(
    o: np.ndarray, off: float, seed: np.ndarray | None = None, tol: float = 0.0
) -> np.ndarray:
    """Which of the offsets ``o`` are the runs at the nominal offset ``off``.

    Equal within :data:`OFFSET_RTOL`, :data:`OFFSET_ATOL`; with ``tol > 0`` (the snap
    tolerance) per seed the offset nearest ``off`` if it lies within ``tol`` (the
    nearest only: the phi_c scan's 1e-4 states near phi_c + 5e-4 must not all count as
    that offset). ``seed`` groups the runs (any hashable labels: a seed, or a (mu,
    seed) code where one array holds several mu).
    """
    o = np.asarray(o, dtype=float)
    off = float(off)
    eps = OFFSET_RTOL * abs(off) + OFFSET_ATOL
    d = np.abs(o - off)
    exact = d <= eps
    if tol <= 0 or o.size == 0:
        return exact
    sd = np.zeros(o.size, dtype=int) if seed is None else np.asarray(seed)
    out = np.zeros(o.size, dtype=bool)
    for s in np.unique(sd):
        idx = (sd == s) & np.isfinite(d)
        if idx.any():
            dmin = float(d[idx].min())
            if dmin <= tol + eps:
                out |= idx & (d <= dmin + eps)
    return out


def offset_match_any(
    o: np.ndarray, offs: Any, seed: np.ndarray | None = None, tol: float = 0.0
) -> np.ndarray:
    """Which of the offsets ``o`` are runs at any of the nominal offsets ``offs``
    (:func:`offset_match` of each, or-ed: a figure's ``phi_offset`` list)."""
    keep = np.zeros(np.asarray(o).size, dtype=bool)
    for off in offs:
        keep |= offset_match(o, off, seed, tol)
    return keep


def assign_nominal(
    o: np.ndarray, nominal: Sequence[float], seed: np.ndarray | None = None, tol: float = 0.0
) -> np.ndarray:
    """Each offset of ``o`` replaced by the nominal offset it is a run of
    (:func:`offset_match` per nominal; where two nominals claim one run, the nearer),
    an offset no nominal claims kept as it is (a phi_c-scan run between the blocks is
    no curve's run)."""
    o = np.asarray(o, dtype=float)
    out = o.copy()
    best = np.full(o.size, np.inf)
    for nom in sorted(float(v) for v in nominal):
        hit = offset_match(o, nom, seed, tol)
        d = np.abs(o - nom)
        take = hit & (d < best)
        out[take], best[take] = nom, d[take]
    return out
