"""Tests of the coarse-to-fine phi_c search: jamshear.analysis.phi_c_search.

Synthetic G(phi): a tanh step of height 0.2 at a known phi_c (width 1e-5, far below the
fine step 1e-4, so the answer is the first fine phi above phi_c) plus Gaussian noise of
2e-4 (the size PHYSICS.md reports at gamma0 = 1e-6) with that noise estimate; G_th =
1e-3 = 5 sigma, so no unmodified point below the jump passes by chance (seed fixed).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from jamshear.analysis.phi_c import PHI_C_COLUMNS, find_phi_c
from jamshear.analysis.phi_c_search import (
    SEARCH_COLUMNS,
    coarse_bracket,
    refine_one,
    refined_table,
)
from jamshear.naming import canon_float

PHI_C = 0.84237  # true jump; first fine state above it: 0.8424
FINE = 1e-4
COARSE = 2e-3
NOISE = 2e-4


def grid(start: float, stop: float, step: float) -> np.ndarray:
    n = round((stop - start) / step)
    return np.array([canon_float(start + i * step) for i in range(n + 1)])


def step_G(phi: np.ndarray, rng: np.random.Generator, pc: float = PHI_C) -> np.ndarray:
    return 0.1 * (1.0 + np.tanh((phi - pc) / 1e-5)) + rng.normal(0.0, NOISE, phi.size)


def search(fine_all: np.ndarray, G_all: np.ndarray, coarse: np.ndarray) -> dict:
    """The coarse-to-fine procedure on a brute-force data set (the subset it would run)."""
    lookup = dict(zip(fine_all.tolist(), G_all.tolist(), strict=True))
    Gc = np.array([lookup[p] for p in coarse])
    pc_coarse = find_phi_c(coarse, Gc, np.full(coarse.size, NOISE))
    phis = sorted(set(coarse.tolist()) | set(scan_of_bracket(coarse, pc_coarse)))
    G = np.array([lookup[p] for p in phis])
    return refine_one(phis, G, np.full(len(phis), NOISE), coarse, FINE)


def scan_of_bracket(coarse: np.ndarray, pc_coarse: float, persist: int = 1) -> list[float]:
    """Every fine state inside the coarse bracket and ``persist`` above it: the largest
    subset a bisection can run (refine_one must handle any subset)."""
    lo, hi = coarse_bracket(coarse, pc_coarse)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return []
    k = round((hi - lo) / FINE)
    pts = [lo + j * FINE for j in range(1, k)] + [hi + j * FINE for j in range(1, persist + 1)]
    return [canon_float(p) for p in pts if p <= coarse.max() + 1e-12]


def test_bracket():
    coarse = grid(0.83, 0.85, COARSE)
    assert coarse_bracket(coarse, 0.844) == (0.842, 0.844)
    assert len(scan_of_bracket(coarse, 0.844)) == 20
    # open bracket (jump at the first scan point) and no jump: nothing to refine
    assert math.isnan(coarse_bracket(coarse, 0.83)[0])
    assert all(math.isnan(x) for x in coarse_bracket(coarse, math.nan))


def test_search_equals_brute_force_on_tanh_step():
    rng = np.random.default_rng(3)
    fine_all = grid(0.83, 0.85, FINE)
    G_all = step_G(fine_all, rng)
    brute = find_phi_c(fine_all, G_all, np.full(fine_all.size, NOISE))
    assert brute == 0.8424  # the first fine state above the true jump 0.84237
    r = search(fine_all, G_all, grid(0.83, 0.85, COARSE))
    assert r["phi_c"] == brute
    assert r["phi_c_coarse"] == 0.844 and r["phi_lo"] == 0.842
    assert r["n_fine"] == 21  # 19 inside, phi_hi, one above
    assert r["n_crossings"] == 1 and not r["ambiguous"]


def test_non_monotonic_step_is_flagged():
    rng = np.random.default_rng(3)
    fine_all = grid(0.83, 0.85, FINE)
    G_all = step_G(fine_all, rng)
    i = int(np.flatnonzero(fine_all == 0.8427)[0])
    G_all[i] = 0.0  # a dip above the jump: G crosses G_th three times
    r = search(fine_all, G_all, grid(0.83, 0.85, COARSE))
    assert r["phi_c"] == 0.8424  # 0.8424 and 0.8425 pass: persist = 1 still accepts it
    assert r["n_crossings"] == 2 and r["ambiguous"]
    # an isolated spike inside the bracket below the jump: rejected by persist, flagged
    G_all = step_G(fine_all, np.random.default_rng(3))
    G_all[int(np.flatnonzero(fine_all == 0.8422)[0])] = 0.05
    r = search(fine_all, G_all, grid(0.83, 0.85, COARSE))
    assert r["phi_c"] == 0.8424 and r["n_crossings"] == 2 and r["ambiguous"]


def test_open_bracket_is_ambiguous():
    rng = np.random.default_rng(4)
    fine_all = grid(0.83, 0.85, FINE)
    G_all = step_G(fine_all, rng, pc=0.8295)  # jammed over the whole window
    r = search(fine_all, G_all, grid(0.83, 0.85, COARSE))
    assert r["phi_c"] == 0.83 and math.isnan(r["phi_lo"]) and r["ambiguous"]


def _dataset(rows: list[tuple[float, int, float, float]]) -> xr.Dataset:
    mu, seed, phi, G = (np.array(c) for c in zip(*rows, strict=True))
    n = len(rows)
    return xr.Dataset(
        {
            "G_storage": ("run", G.astype(float)),
            "G_storage_noise": ("run", np.full(n, NOISE)),
        },
        coords={
            "mu": ("run", mu.astype(float)),
            "seed": ("run", seed.astype(int)),
            "phi": ("run", phi.astype(float)),
            "gamma0": ("run", np.full(n, 1e-7)),
            "omega": ("run", np.full(n, 1e-3)),
        },
    )


def test_refined_table_columns_and_mean_rows():
    rng = np.random.default_rng(5)
    coarse = grid(0.83, 0.85, COARSE)
    crow, frow = [], []
    truth = {1: 0.84237, 2: 0.84465}  # -> 0.8424 and 0.8447
    for seed, pc in truth.items():
        fine_all = grid(0.83, 0.85, FINE)
        G_all = dict(zip(fine_all.tolist(), step_G(fine_all, rng, pc).tolist(), strict=True))
        pc_coarse = find_phi_c(coarse, [G_all[p] for p in coarse], np.full(coarse.size, NOISE))
        crow += [(0.01, seed, p, G_all[p]) for p in coarse]
        frow += [(0.01, seed, p, G_all[p]) for p in scan_of_bracket(coarse, pc_coarse)]
    df = refined_table(_dataset(crow), _dataset(frow), FINE)
    assert list(df.columns) == list(PHI_C_COLUMNS) + list(SEARCH_COLUMNS)
    per = df[df["seed"] != "mean"].set_index("seed")
    assert per.loc["1", "phi_c"] == 0.8424 and per.loc["2", "phi_c"] == 0.8447
    assert per["phi_c_err"].tolist() == [FINE / 2, FINE / 2]
    assert per["ambiguous"].tolist() == [0, 0] and per["n_crossings"].tolist() == [1, 1]
    mean = df[df["seed"] == "mean"].iloc[0]
    assert mean["phi_c"] == pytest.approx((0.8424 + 0.8447) / 2, abs=1e-12)
    # standard error of two values = |a - b| / 2
    assert mean["phi_c_err"] == pytest.approx(abs(0.8447 - 0.8424) / 2, rel=1e-9)
    assert mean["ambiguous"] == 0
