"""The region of the second plateau in a sample, and b1, b2, c without it (issue 31).

The paper, under Eq. 20: "the scaling law cannot be applied to the region of the second
plateau in Fig. 1"; App. B: Q_peak > 0 (an inflection point of ln G against ln gamma0,
Eq. B1) is the sign of a second plateau, which at phi = 0.845 exists for mu below
~0.004 and at phi = 0.870 below ~0.009. A curve G(gamma0) of the Eq. 17 set that has
one holds, past its first inflection, points that Eq. 17's F does not describe; a fit
that keeps them bends its exponents to them.

* :func:`second_plateau_curves` -- per curve (mu, seed, phi) of a sample: Q_peak, its
  error from G's noise and the gamma0 where the second plateau's region begins
  (:func:`jamshear.analysis.q.second_plateau_onset`), NaN where it has none;
* :func:`without_second_plateau` -- the sample without those regions;
* :func:`second_plateau_summary` -- both, with both estimates' b1, b2, c refitted on
  what is left, intervals over the samples (:func:`jamshear.analysis.systematics.
  intervals`).

Which curves have a second plateau is read from the data by the paper's own index, not
chosen; the refit is a diagnostic of what drives the estimates, not a second verdict.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from jamshear.analysis.common import finite_or_none
from jamshear.analysis.frame import reliable
from jamshear.analysis.q import second_plateau_onset
from jamshear.analysis.systematics import Sample, intervals, nest
from jamshear.naming import canon

__all__ = ["second_plateau_curves", "second_plateau_summary", "without_second_plateau"]

_COLUMNS = ["mu", "seed", "phi", "dphi", "Q_peak", "Q_err", "gamma0_peak", "gamma_c", "onset"]


def second_plateau_curves(sample: Sample, st: Mapping[str, Any]) -> pd.DataFrame:
    """One row per curve (mu, seed, phi) with at least 3 reliable gamma0: ``dphi`` (phi -
    phi_c), ``Q_peak``, ``Q_err``, ``gamma0_peak``, ``gamma_c`` and ``onset`` (the
    gamma0 where its second plateau's region begins; NaN: none)."""
    r = sample.runs
    ok = reliable(
        r["G_storage"].to_numpy(), r["G_storage_noise"].to_numpy(), float(st["noise_factor"])
    )
    rows = []
    for (mu, seed, phi), g in r[ok].groupby(["mu", "seed", "phi"], sort=True):
        g = g.groupby("gamma0", as_index=False).agg(
            G_storage=("G_storage", "mean"),
            G_storage_noise=("G_storage_noise", "max"),
            dphi=("dphi", "first"),
        )
        if len(g) < 3:
            continue
        o = second_plateau_onset(
            g["gamma0"].to_numpy(dtype=float),
            g["G_storage"].to_numpy(dtype=float),
            g["G_storage_noise"].to_numpy(dtype=float),
            dict(st),
        )
        rows.append(
            {
                "mu": float(mu),
                "seed": int(seed),
                "phi": float(phi),
                "dphi": float(g["dphi"].iloc[0]),
                "Q_peak": o["Q_peak"],
                "Q_err": o["Q_err"],
                "gamma0_peak": o["gamma0"],
                "gamma_c": o["gamma_c"],
                "onset": o["onset"],
            }
        )
    return pd.DataFrame(rows, columns=_COLUMNS)


def without_second_plateau(sample: Sample, curves: pd.DataFrame) -> Sample:
    """``sample`` without the points at gamma0 >= onset of the curves that have a second
    plateau (``curves``: :func:`second_plateau_curves` of it). G_lin is untouched: its
    points lie far below any onset (the onset follows the crossover)."""
    r = sample.runs
    on = curves[np.isfinite(curves["onset"].to_numpy(dtype=float))]
    drop = np.zeros(len(r), dtype=bool)
    for c in on.itertuples(index=False):
        drop |= (
            (r["mu"].to_numpy() == c.mu)
            & (r["seed"].to_numpy() == c.seed)
            & (r["phi"].to_numpy() == c.phi)
            & (r["gamma0"].to_numpy(dtype=float) >= c.onset * (1.0 - 1e-9))
        )
    return Sample(f"{sample.name} without the second plateau", r[~drop], sample.pc, sample.n)


def second_plateau_summary(sample: Sample, st: Mapping[str, Any]) -> dict[str, Any]:
    """``curves`` (the rows of :func:`second_plateau_curves`, JSON-safe), ``per_mu``
    (canon(mu) -> {curves, with_plateau}), ``points_left_out`` and ``exponents``:
    both estimates' b1, b2, c, b2c on the sample without the second plateau's regions,
    nested as :func:`jamshear.analysis.systematics.nest` gives them."""
    curves = second_plateau_curves(sample, st)
    kept = without_second_plateau(sample, curves)
    has = np.isfinite(curves["onset"].to_numpy(dtype=float))
    mus = curves["mu"].to_numpy(dtype=float)
    per_mu = {
        canon(m): {"curves": int((mus == m).sum()), "with_plateau": int(has[mus == m].sum())}
        for m in sorted(set(mus.tolist()))
    }
    rows = [
        {k: v if k == "seed" else finite_or_none(v) for k, v in row.items()}
        for row in curves.to_dict(orient="records")
    ]
    return {
        "curves": rows,
        "per_mu": per_mu,
        "points_left_out": int(len(sample.runs) - len(kept.runs)),
        "exponents": nest(intervals(kept, st)) if len(kept.runs) else None,
    }
