"""The opt-in coarse-to-fine phi_c search of the pipeline (``phi_c.refine``,
``compression.fine``): the fine compression grid, the fine scan runs, the config checks,
the cost model, and one (mu, seed) where the search must find what a brute-force scan
at dphi = 1e-4 finds (the engine run at N = 64)."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from jamshear.analysis.phi_c import find_phi_c
from jamshear.analysis.phi_c_search import fine_phis, refined_table
from jamshear.engine import io
from jamshear.engine.params import ContactParams
from jamshear.engine.protocols import compress, compression_grid, prepare, shear
from jamshear.errors import JamshearError
from jamshear.naming import canon_float
from jamshear.pipeline import cost, sweep
from jamshear.pipeline.config import load_config

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "config" / "smoke.yaml"
DEFAULT = ROOT / "config" / "config.yaml"


def test_fine_compression_grid():
    g = compression_grid(0.75, 0.9, 0.01, fine=(0.82, 0.84, 0.005))
    assert g[:8] == [0.76, 0.77, 0.78, 0.79, 0.8, 0.81, 0.82, 0.825]
    assert g[8:12] == [0.83, 0.835, 0.84, 0.85]  # coarse again from the window's stop
    assert g[-1] == 0.9 and len(g) == len(set(g)) == 15 - 2 + 4  # 2 coarse steps -> 4 fine
    assert compression_grid(0.75, 0.9, 0.01) == compression_grid(0.75, 0.9, 0.01, None)


def test_default_config_is_unrefined():
    cfg = load_config(DEFAULT)
    assert cfg["phi_c"]["refine"] is False and cfg["compression"]["fine"] is None
    for mu in sweep.phi_c_mus(cfg):
        assert sweep.compression_spec(cfg, mu)["fine"] is None
    counts = cost.job_counts(cfg, pre_checkpoint=True)
    assert "phi_c_coarse" not in counts and "aggregate_scan_fine" not in counts


def test_smoke_fine_window_and_fine_runs():
    cfg = load_config(SMOKE)
    assert cfg["phi_c"]["refine"] is True
    spec = sweep.compression_spec(cfg, 0.01)
    assert spec["fine"] == (0.82, 0.88, 0.005)  # the mu's scan window, fine.dphi
    saved = sweep.saved_phis(cfg, 0.01)
    assert {0.825, 0.845, 0.875} <= set(saved) and 0.885 not in saved
    # a mu without phi_c keeps the coarse compression
    assert sweep.compression_spec(cfg, 0.004)["fine"] is None
    # coarse phi_c 0.86 (seed 1) -> bracket (0.84, 0.86]: 0.845, 0.85, 0.855, and 0.865
    table = {(0.01, 1): 0.86, (0.01, 2): math.nan, (0.1, 1): 0.78, (0.1, 2): 0.82}
    keys = sweep.fine_scan_runs(cfg, table)
    got = sorted((k.mu, k.seed, k.phi) for k in keys)
    assert [p for mu, s, p in got if (mu, s) == (0.01, 1)] == [0.845, 0.85, 0.855, 0.865]
    assert not [k for k in keys if (k.mu, k.seed) == (0.01, 2)]  # never jammed
    assert not [k for k in keys if (k.mu, k.seed) == (0.1, 1)]  # open bracket
    assert [p for mu, s, p in got if (mu, s) == (0.1, 2)] == [0.805, 0.81, 0.815, 0.825]
    assert all(k.gamma0 == 1e-7 and k.omega == 0.1 for k in keys)
    assert not set(keys) & set(sweep.scan_runs(cfg))


def test_refine_config_checks():
    raw = copy.deepcopy(load_config(SMOKE))
    raw["compression"]["fine"] = {"dphi": 0.003}
    with pytest.raises(JamshearError, match="compression.fine.dphi: 0.003 does not divide"):
        load_config(raw)
    raw = copy.deepcopy(load_config(SMOKE))
    raw["compression"]["fine"] = None  # fine step = dphi = 0.005, saved only every 0.01
    raw["compression"]["dphi"] = 0.005
    with pytest.raises(JamshearError, match="phi_c.refine: fine state 0.825 "):
        load_config(raw)
    raw["compression"]["dphi"] = 0.01  # fine step 0.01: every state saved, refine allowed
    assert sweep.fine_step(load_config(raw)) == 0.01


def test_cost_counts_fine_compression_and_fine_runs():
    cfg = load_config(SMOKE)
    # mu = 0.01: 0.75 -> 0.9 is 15 coarse steps, the window 0.82..0.88 has 12 fine
    # steps instead of 6 coarse ones
    assert cost.compress_steps(cfg, 0.01) == (15 - 6 + 12) * cfg["cost"]["relax_steps"]
    assert cost.compress_steps(cfg, 0.004) == 15 * cfg["cost"]["relax_steps"]
    # upper bound: per (mu, seed) 0.02 / 0.005 - 1 states in the bracket + persist (1)
    assert len(cost.fine_scan_bound(cfg)) == 2 * 2 * 4
    pre = cost.job_counts(cfg, pre_checkpoint=True)
    full = cost.job_counts(cfg)
    assert pre["phi_c_coarse"] == pre["aggregate_scan_fine"] == pre["phi_c"] == 1
    assert full["shear"] - pre["shear"] >= 16


# --------------------------------------------------------- the search vs brute force

N, MU, SEED = 64, 0.01, 1
# the jump of this packing lies inside: a scan every 0.005 at omega = 0.01 gives
# G(gamma0 = 1e-7) = -0.04 +- 0.03 at phi = 0.84 and 0.42 +- 0.01 at 0.845 (below 0.84
# the unjammed states give G within a few noise levels of 0)
WINDOW = (0.835, 0.855)
COARSE_STEP, FINE_STEP = 2e-3, 1e-4
#: 2 periods at omega = 0.01 (at omega = 0.1 the N = 64 moduli are noise, G ~ +-1)
OMEGA = 0.01


def _ds(rows: list[tuple[float, dict]]) -> xr.Dataset:
    n = len(rows)
    return xr.Dataset(
        {
            "G_storage": ("run", np.array([r["G_storage"] for _, r in rows])),
            "G_storage_noise": ("run", np.array([r["G_storage_noise"] for _, r in rows])),
        },
        coords={
            "mu": ("run", np.full(n, MU)),
            "seed": ("run", np.full(n, SEED)),
            "phi": ("run", np.array([p for p, _ in rows])),
            "gamma0": ("run", np.full(n, 1e-7)),
            "omega": ("run", np.full(n, OMEGA)),
        },
    )


@pytest.mark.slow
def test_search_finds_the_brute_force_phi_c(tmp_path):
    """N = 64, mu = 0.01, seed 1: compress with dphi = 1e-4 over the window, G at
    gamma0 = 1e-7 on every state (brute force); the coarse-to-fine search on the subset
    it runs (coarse scan every 2e-3, then the bracket) must give the same phi_c. Shear
    runs are deterministic, so the subset's G are those of the brute-force runs."""
    st, _ = prepare(N, 0.75, SEED, ContactParams(mu=MU), quiet=True)
    a, b = WINDOW
    fine = [canon_float(a + j * FINE_STEP) for j in range(round((b - a) / FINE_STEP) + 1)]
    comp = tmp_path / "comp.h5"
    compress(st, comp, MU, b, 0.01, save_phis=fine, fine=(a, b, FINE_STEP), quiet=True)
    G = {}
    for p in fine:
        r = shear(
            io.load_state(comp, phi=p), tmp_path / "run.h5", 1e-7, OMEGA, periods=2, quiet=True
        )
        G[p] = r
    brute = find_phi_c(
        fine, [G[p]["G_storage"] for p in fine], [G[p]["G_storage_noise"] for p in fine]
    )
    assert math.isfinite(brute) and a < brute < b
    coarse = [canon_float(a + j * COARSE_STEP) for j in range(round((b - a) / COARSE_STEP) + 1)]
    pc_coarse = find_phi_c(
        coarse, [G[p]["G_storage"] for p in coarse], [G[p]["G_storage_noise"] for p in coarse]
    )
    sub = fine_phis(coarse, pc_coarse, FINE_STEP)
    assert len(sub) == round(COARSE_STEP / FINE_STEP)  # 19 inside + 1 above
    df = refined_table(_ds([(p, G[p]) for p in coarse]), _ds([(p, G[p]) for p in sub]), FINE_STEP)
    row = df[df["seed"] == str(SEED)].iloc[0]
    assert row["phi_c"] == brute
    assert row["phi_c_err"] == FINE_STEP / 2
