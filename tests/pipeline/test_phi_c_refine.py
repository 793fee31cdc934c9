"""The coarse-to-fine phi_c search of the pipeline (``phi_c.refine``,
``compression.fine``): the fine compression grid, the bisection jobs, the config checks,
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
from jamshear.analysis.phi_c_bisect import bisect, fine_grid, grid_index
from jamshear.analysis.phi_c_search import coarse_bracket, passes, refined_table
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


def test_default_config_is_refined():
    cfg = load_config(DEFAULT)
    assert cfg["phi_c"]["refine"] is True and cfg["compression"]["fine"] == {"dphi": 1e-4}
    for mu in sweep.phi_c_mus(cfg):
        assert sweep.compression_spec(cfg, mu)["fine"][2] == 1e-4
    counts = cost.job_counts(cfg, pre_checkpoint=True)
    n = len(sweep.phi_c_mus(cfg)) * len(sweep.phi_c_seeds(cfg))
    assert counts["phi_c_bisect"] == n and counts["aggregate_scan_fine"] == 1


def test_smoke_fine_window():
    cfg = load_config(SMOKE)
    assert cfg["phi_c"]["refine"] is True
    spec = sweep.compression_spec(cfg, 0.01)
    assert spec["fine"] == (0.82, 0.88, 0.005)  # the mu's scan window, fine.dphi
    saved = sweep.saved_phis(cfg, 0.01)
    assert {0.825, 0.845, 0.875} <= set(saved) and 0.885 not in saved
    # a mu without phi_c keeps the coarse compression
    assert sweep.compression_spec(cfg, 0.004)["fine"] is None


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


def test_cost_counts_fine_compression_and_bisections():
    cfg = load_config(SMOKE)
    # mu = 0.01: 0.75 -> 0.9 is 15 coarse steps, the window 0.82..0.88 has 12 fine
    # steps instead of 6 coarse ones
    assert cost.compress_steps(cfg, 0.01) == (15 - 6 + 12) * cfg["cost"]["relax_steps"]
    assert cost.compress_steps(cfg, 0.004) == 15 * cfg["cost"]["relax_steps"]
    # per (mu, seed) a bracket of 0.02 / 0.005 = 4 fine steps: ceil(log2 4) + persist 1
    assert cost.bisect_runs_bound(cfg) == 3
    # with phi_c.T_start (the smoke config has it): the two rechecked bracket ends, and
    # cost.quiet_start_steps of relaxation per run
    one = cost.shear_steps(cfg, 0.1, 1e-7) + cfg["cost"]["quiet_start_steps"]
    assert cost.bisect_steps(cfg) == (3 + 2) * one
    pre = cost.job_counts(cfg, pre_checkpoint=True)
    assert pre["phi_c_bisect"] == 2 * 2  # two phi_c mus, two seeds
    assert pre["aggregate_scan_fine"] == pre["phi_c"] == 1
    per_rule = cost.cost(cfg)
    assert per_rule["phi_c_bisect"]["particle_steps"] == 4 * 5 * one * cfg["system"]["N"]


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
    # the bisection on the same (deterministic) runs, as phi-c-bisect does it
    lo, hi = coarse_bracket(coarse, pc_coarse)
    grid = fine_grid(lo, FINE_STEP, b)
    cG = [G[p]["G_storage"] for p in coarse]
    cN = [G[p]["G_storage_noise"] for p in coarse]
    known = {
        grid_index(grid, p): bool(ok)
        for p, ok in zip(coarse, passes(coarse, cG, cN, 1e-3, 3.0), strict=True)
        if p >= lo
    }

    def run(p: float) -> bool:
        return bool(passes([p], [G[p]["G_storage"]], [G[p]["G_storage_noise"]], 1e-3, 3.0)[0])

    sub, _ = bisect(grid, known, grid_index(grid, lo), grid_index(grid, hi), run)
    assert len(sub) <= 6  # against 20 for a scan of the bracket
    df = refined_table(_ds([(p, G[p]) for p in coarse]), _ds([(p, G[p]) for p in sub]), FINE_STEP)
    row = df[df["seed"] == str(SEED)].iloc[0]
    assert row["phi_c"] == brute
    assert row["phi_c_err"] == FINE_STEP / 2


# --------------------------------------------------------------- phi-c-bisect, bad input


def test_phi_c_bisect_refuses_a_config_without_refine(tmp_path, jamshear_main):
    """One error line, exit 2, no output folder: the fine pass needs phi_c.refine."""
    import yaml

    raw = copy.deepcopy(load_config(SMOKE))
    raw["phi_c"]["refine"] = False
    raw["phi_c"]["T_start"] = None  # (it needs refine)
    cfg = tmp_path / "config.yaml"
    cfg.write_text(yaml.safe_dump(raw))
    ds = tmp_path / "scan.nc"
    ds.write_bytes(b"")
    comp = tmp_path / "comp.h5"
    comp.write_bytes(b"")
    args = ["phi-c-bisect", "--in", comp, "--dataset", ds, "--config", cfg]
    rc, _, err = jamshear_main(
        [*args, "--mu", "0.01", "--seed", "1", "--out-dir", "fine"], tmp_path
    )
    assert rc == 2 and err.count("\n") == 1 and "phi_c.refine is off" in err
    assert not (tmp_path / "fine").exists()


def test_bisection_runs_need_a_finished_folder(tmp_path):
    from jamshear.pipeline.bisect import bisection_runs

    (tmp_path / "half").mkdir()
    with pytest.raises(JamshearError, match="not a finished phi_c bisection"):
        bisection_runs([tmp_path / "half"])


# ------------------------------------------------- the quiet start (phi_c.T_start)


@pytest.mark.parametrize("jump", [0, 1, 3, 4, 6, 7, 9])
@pytest.mark.parametrize("start", [0, 2, 5, 9])
def test_quiet_bracket_walks_to_the_jump(jump: int, start: int) -> None:
    """States 0..9, those at index >= ``jump`` pass with the quiet start; the scan said
    phi_c = state ``start``. The walk must end on the jump (lo = jump - 1 fails, hi =
    jump passes), open below (lo None) when state 0 passes, None above when none passes,
    running each state at most once and no state beyond the jump's neighbours."""
    from jamshear.pipeline.bisect import quiet_bracket

    coarse = [canon_float(0.83 + 0.002 * i) for i in range(10)]
    calls: list[float] = []

    def run(p: float) -> bool:
        calls.append(p)
        return coarse.index(p) >= jump

    lo, hi = quiet_bracket(coarse, start, run)
    assert len(calls) == len(set(calls))
    if jump == 0:
        assert (lo, hi) == (None, 0)
    else:
        assert (lo, hi) == (jump - 1, jump)
    ran = sorted(coarse.index(p) for p in calls)
    if jump < start:  # walked down: start - 1 .. jump - 1
        want = range(max(jump - 1, 0), start)
    else:  # start - 1 (fails), then up from start to the jump
        want = range(max(start - 1, 0), jump + 1)
    assert ran == list(want)


def test_quiet_bracket_never_jammed() -> None:
    from jamshear.pipeline.bisect import quiet_bracket

    coarse = [0.83, 0.832, 0.834]
    assert quiet_bracket(coarse, 1, lambda p: False) == (2, None)


def test_rechecked_coarse_states_replace_the_scan_runs() -> None:
    """A coarse state run again by the bisection (phi_c.T_start) counts with the rerun's
    G, not the mean with the scan's: here the scan's noisy 0.842 (a spike) and 0.844
    (fails) are both redone, so phi_c comes out below 0.844 only through the reruns."""
    coarse = [(0.838, 0.0, 1e-3), (0.84, 0.0005, 1e-3), (0.842, 0.002, 2e-3), (0.844, 0.004, 3e-3),
              (0.846, 0.2, 1e-3), (0.848, 0.25, 1e-3)]  # fmt: skip
    fine = [(0.842, 1e-5, 1e-5), (0.844, 0.18, 1e-3), (0.843, 0.15, 1e-3), (0.8425, 0.1, 1e-3),
            (0.8422, 1e-5, 1e-5), (0.8424, 0.09, 1e-3), (0.8423, 2e-5, 1e-5)]  # fmt: skip

    def ds(rows: list[tuple[float, float, float]]) -> xr.Dataset:
        n = len(rows)
        return xr.Dataset(
            {
                "G_storage": ("run", np.array([r[1] for r in rows])),
                "G_storage_noise": ("run", np.array([r[2] for r in rows])),
            },
            coords={
                "mu": ("run", np.full(n, MU)),
                "seed": ("run", np.full(n, SEED)),
                "phi": ("run", np.array([r[0] for r in rows])),
                "gamma0": ("run", np.full(n, 1e-7)),
                "omega": ("run", np.full(n, OMEGA)),
            },
        )

    coarse_only = refined_table(ds(coarse), None, FINE_STEP)
    assert coarse_only.iloc[0]["phi_c"] == 0.846
    row = refined_table(ds(coarse), ds(fine), FINE_STEP).iloc[0]
    assert row["phi_c"] == 0.8424
    # the coarse grid after the recheck: 0.842 fails, 0.844 passes
    assert (row["phi_c_coarse"], row["phi_lo"]) == (0.844, 0.842)
    assert row["n_crossings"] == 1 and not row["ambiguous"]


def test_quiet_start_config_and_cost():
    raw = copy.deepcopy(load_config(SMOKE))
    raw["phi_c"]["refine"] = False
    raw["phi_c"]["T_start"] = 1e-11
    with pytest.raises(JamshearError, match=r"phi_c.T_start: 1e-11 .* needs phi_c.refine: true"):
        load_config(raw)
    raw["phi_c"]["T_start"] = -1.0
    with pytest.raises(JamshearError, match="phi_c.T_start"):
        load_config(raw)
    raw = copy.deepcopy(load_config(SMOKE))
    raw["phi_c"]["T_start"] = None
    plain = cost.bisect_steps(load_config(raw))
    raw["phi_c"]["T_start"] = 1e-11
    quiet = load_config(raw)
    one = cost.shear_steps(quiet, 0.1, 1e-7)
    assert plain == 3 * one
    assert cost.bisect_steps(quiet) == (3 + 2) * (one + quiet["cost"]["quiet_start_steps"])
    # phi_c.T_start_max_steps caps the relaxation the cost model assumes
    raw["phi_c"]["T_start_max_steps"] = 1000
    assert cost.bisect_steps(load_config(raw)) == (3 + 2) * (one + 1000)
    raw["phi_c"]["T_start_max_steps"] = 0
    with pytest.raises(JamshearError, match="phi_c.T_start_max_steps"):
        load_config(raw)


def test_an_answer_beyond_the_refined_region_is_flagged_with_its_gap() -> None:
    """mu = 0.1, seed 2 of the default run: the quiet bisection closed on 0.83 (passes)
    but 0.8301 failed its persistence check and no state above was run again, so phi_c
    is the scan's 0.832. Not resolved to the fine step: ambiguous, and its error is half
    the gap to the highest point below it (0.8301), not half the fine step."""
    coarse = [(0.826, 1e-4, 1e-3), (0.828, 2e-4, 1e-3), (0.83, 0.002, 2e-3), (0.832, 0.01, 1e-3),
              (0.834, 0.05, 1e-3), (0.836, 0.1, 1e-3)]  # fmt: skip
    fine = [(0.828, 1e-5, 1e-5), (0.83, 0.0035, 5e-4), (0.829, 1e-5, 1e-5), (0.8295, 2e-5, 1e-5),
            (0.8297, 1e-5, 2e-5), (0.8298, 1e-5, 1e-5), (0.8299, 1e-5, 1e-5),
            (0.8301, 3e-5, 1e-5)]  # fmt: skip
    rows = coarse + [f for f in fine if f[0] not in {c[0] for c in coarse}]
    phis = [r[0] for r in coarse if r[0] not in {f[0] for f in fine}] + [f[0] for f in fine]
    G = {r[0]: r[1] for r in rows} | {f[0]: f[1] for f in fine}
    N = {r[0]: r[2] for r in rows} | {f[0]: f[2] for f in fine}
    from jamshear.analysis.phi_c_search import refine_one

    r = refine_one(
        phis, [G[p] for p in phis], [N[p] for p in phis], [c[0] for c in coarse], FINE_STEP
    )
    assert r["phi_c"] == 0.832 and r["ambiguous"]
    assert r["gap_below"] == pytest.approx(0.832 - 0.8301)
    # a clean bisection: the gap is the fine step
    clean = {**G, 0.8301: 0.004}
    r = refine_one(
        phis, [clean[p] for p in phis], [N[p] for p in phis], [c[0] for c in coarse], FINE_STEP
    )
    assert r["phi_c"] == 0.83 and not r["ambiguous"]
    assert r["gap_below"] == pytest.approx(FINE_STEP)
