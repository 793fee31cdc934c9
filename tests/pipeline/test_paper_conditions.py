"""Issue 31's study in pieces (jamshear.pipeline.paper_conditions,
jamshear.report.paper_conditions): pieces read live or archived per piece, joined
without loss into one sample, and bad pieces refused in one line.

The data are real: the archived systematics baseline (N = 1000, seeds 1-2, mu = 1e-3,
1e-2, 0.1) cut into one piece per sample and mu, two of them live under a results root,
two in an archive, one not run. The combined study must give exactly the exponents
of the baseline's runs at those samples and mu analysed as one sample.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from jamshear.analysis import read_phi_c_csv
from jamshear.analysis.systematics import estimates, intervals, sample_from_dataset
from jamshear.errors import JamshearError
from jamshear.pipeline import paper_conditions as pcn
from jamshear.pipeline.archive import archive_study
from jamshear.pipeline.config import load_config
from jamshear.pipeline.paths import paths
from jamshear.report.paper_conditions import (
    apart_decide,
    build_summary,
    gap_reading,
    render_markdown,
)
from jamshear.report.verdict import FAILS, HOLDS, INCONCLUSIVE, NOT_TESTED, Outcome, outcome_of

REPO = Path(__file__).resolve().parents[2]
ARCHIVE = REPO / "docs" / "archive" / "results"
BASE_DS = ARCHIVE / "systematics" / "baseline" / "dataset.nc"
BASE_PC = ARCHIVE / "analysis" / "phi_c.csv"

PIECE = """systematics:
  name: {name}
  group: paper-conditions
  axis: paper-conditions
  label: "test piece {name}"
  base: {base}
  phi_c: own
seeds: [{seed}]
figure_seeds: [{seed}]
select:
  figures: [fig05]
  mu: [{mu}]
analysis:
  scaling_mu: [{mu}]
figures:
  fig05:
    runs:
      - mu: [{mu}]
        phi_offset: [5.0e-4, 2.0e-3, 1.0e-2, 3.0e-2]
        gamma0: [1.0e-6, 1.0e-5, 1.0e-4]
"""


def _piece(tmp: Path, seed: int, mu: float) -> Path:
    name = f"s{seed}-mu{mu:g}"
    path = tmp / "configs" / f"{name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(PIECE.format(name=name, base=REPO / "config" / "config.yaml", seed=seed, mu=mu))
    return path


def _write_outputs(root: Path, cfg: dict, seed: int, mu: float) -> None:
    """The piece's outputs as a run would leave them: the baseline's runs of this sample
    and mu, the phi_c rows of this sample and mu, the resolved config."""
    p = paths(cfg)
    with xr.open_dataset(BASE_DS, engine="h5netcdf") as ds:
        keep = (ds["seed"].values == seed) & np.isclose(ds["mu"].values, mu)
        part = ds.isel(run=np.flatnonzero(keep)).load()
    (root / p["dataset"]).parent.mkdir(parents=True, exist_ok=True)
    part.to_netcdf(root / p["dataset"], engine="h5netcdf")
    pc = pd.read_csv(BASE_PC, dtype={"seed": str})
    pc = pc[(pc["seed"] == str(seed)) & np.isclose(pc["mu"], mu)]
    (root / p["phi_c"]).parent.mkdir(parents=True, exist_ok=True)
    pc.to_csv(root / p["phi_c"], index=False)
    (root / p["config"]).write_text(yaml.safe_dump(cfg))


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("paper_conditions")
    root, stage, archive = tmp / "root", tmp / "stage", tmp / "archive"
    configs = []
    for seed, mu, where in (
        (1, 0.01, root),
        (1, 0.1, root),
        (2, 0.01, stage),
        (2, 0.1, stage),
        (3, 0.01, None),
    ):
        path = _piece(tmp, seed, mu)
        configs.append(path)
        if where is not None:
            cfg = load_config(path)
            _write_outputs(where, cfg, seed, mu)
            if where == stage:
                archive_study(cfg, stage, archive)
    root.mkdir(exist_ok=True)
    return root, archive, configs


def test_pieces_are_read_live_or_archived_each_on_its_own(study):
    root, archive, configs = study
    found = pcn.pieces(root, archive, configs)
    assert [(p.seed, p.mu, p.source) for p in found] == [
        (1, 0.01, pcn.LIVE),
        (1, 0.1, pcn.LIVE),
        (2, 0.01, pcn.ARCHIVED),
        (2, 0.1, pcn.ARCHIVED),
        (3, 0.01, pcn.MISSING),
    ]
    # without the archive only the live pieces count
    assert [p.finished for p in pcn.pieces(root, None, configs)] == [1, 1, 0, 0, 0]


def test_the_combined_study_is_the_baseline_at_those_samples(study):
    """Joining the pieces loses nothing: b1, b2, c and their intervals are those of
    the baseline's runs at seeds 1-2 and mu 0.01, 0.1 analysed as one sample."""
    root, archive, configs = study
    found = pcn.pieces(root, archive, configs)
    st = pcn.scaling_settings(found)
    assert st["scaling_mu"] == [0.01, 0.1]
    joined = pcn.combined_sample(found, root, archive)
    assert joined.seeds == [1, 2] and joined.n == 1000
    with xr.open_dataset(BASE_DS, engine="h5netcdf") as ds:
        ds.load()
    cfg = load_config(configs[0])
    pc = read_phi_c_csv(BASE_PC)  # the rows of the pieces' samples and mu
    pc = pc[pc["seed"].isin(["1", "2"]) & pc["mu"].isin([0.01, 0.1])]
    whole = sample_from_dataset("whole", ds, pc, cfg)
    whole.runs = whole.runs[whole.runs["mu"].isin([0.01, 0.1])]
    a, b = intervals(joined, st), intervals(whole, st)
    for k in ("E1.b1", "E1.b2", "E1.c", "model_free.b1", "model_free.b2", "model_free.c"):
        for f in ("value", "low", "high", "n_samples"):
            assert a[k][f] == pytest.approx(b[k][f], rel=1e-12, nan_ok=True), (k, f)
    assert np.isfinite(a["E1.b2"]["value"]) and a["E1.b2"]["n_samples"] == 2


def test_summary_and_page(study):
    root, archive, configs = study
    found = pcn.pieces(root, archive, configs)
    s = build_summary(found, root, archive, ns_per_particle_step=25.0)
    assert s["samples"] == [1, 2] and sorted(s["claims"]) == ["b1", "b2", "c"]
    for c in s["claims"].values():
        assert [r["estimate"] for r in c["rows"]] == ["E1 fit", "model-free"]
        assert outcome_of(c["verdict"]) in (HOLDS, FAILS, INCONCLUSIVE, NOT_TESTED)
        # the paired gap E1 - model-free: the two values' difference, read against 0.05
        g = c["gap"]
        ex = s["exponents"]
        name = next(k for k, v in s["claims"].items() if v is c)
        assert g["value"] == pytest.approx(
            ex["E1"][name]["value"] - ex["model_free"][name]["value"], abs=1e-12
        )
        assert g["reading"] == gap_reading(g, 0.05) and g["n_samples"] == 2
    page = render_markdown(s)
    assert "| exponent | paper (band) | E1 fit | model-free | E1 - model-free | verdict |" in page
    assert "| s3-mu0.01 | 3 | 0.01 | not run |" in page
    assert "| s2-mu0.1 | 2 | 0.1 | archived (" in page
    assert "| b2 | 0.9 (" in page  # the paper's value and band beside ours
    # the residuals per x range, each with the E1 refit on the points outside it; the
    # plateau holds no point of the tail's slope, so leaving it out keeps c finite
    assert s["residuals"] and all(set(r["without"]) == {"b1", "b2", "c"} for r in s["residuals"])
    assert math.isfinite(s["residuals"][0]["without"]["c"])
    assert "| x range | points | mean | rms | E1 without it: b1 | b2 | c |" in page
    # c of each mu alone, over the samples that have it (both seeds here have both mu;
    # a mu whose one-seed replicates hold too few tail points has no interval)
    assert sorted(s["tail_c_per_mu"]) == ["0.01", "0.1"]
    assert "| mu | c (model-free tail) |" in page
    for e in s["tail_c_per_mu"].values():
        assert e["low"] is None or (e["n_samples"] == 2 and e["low"] <= e["value"] <= e["high"])
    # the two mu's tails on their common x range, with the reading of "one F"
    (pair,) = s["tail_collapse"]
    assert (pair["mu_low"], pair["mu_high"]) == (0.01, 0.1)
    assert pair["x_window"][0] == s["tail_rule"]["x_min"] < pair["x_window"][1]
    assert "| mu | x range (x_ref) | points | slope c on it | F at x_ref |" in page
    assert "| 0.1 vs 0.01 | | | difference " in page
    # b1, b2 at each level of G/G_lin, the first level's the model-free estimate's
    lv = s["by_level"]
    assert [r["level"] for r in lv] == [0.5, 0.3, 0.2, 0.1]
    assert lv[0]["b1"]["value"] == pytest.approx(s["exponents"]["model_free"]["b1"]["value"])
    assert "| level F | curves | b1 | b1 minus b1 at 1/2 (paired) | the same, each " in page
    assert all(sorted(r["b1_shift_per_sample"]) == ["1", "2"] for r in lv)
    assert sorted(pair["per_sample"]) == ["1", "2"] and "Each sample alone: 0.1 vs 0.01" in page
    # the second plateau by App. B's index: every curve of the pieces with its Q_peak,
    # and both estimates without the region
    sp = s["second_plateau"]
    assert sp["curves"] and set(sp["per_mu"]) == {"0.01", "0.1"}
    assert set(sp["exponents"]) == {"E1", "model_free"}
    assert "| mu | sample | phi - phi_c | Q_peak (error) |" in page
    # and per curve: one row per (mu, offset) of the pieces' runs
    curves = {(r["mu"], r["phi_offset"]) for r in s["residuals_per_curve"]}
    assert {m for m, _ in curves} == {0.01, 0.1} and len(curves) >= 4
    assert "| mu | phi - phi_c | points | mean | rms | E1 without it: b1 | b2 | c |" in page
    # each sample alone: both seeds have both mu, each row the estimates on that seed
    joined = pcn.combined_sample(found, root, archive)
    st = pcn.scaling_settings(found)
    assert [(r["seed"], r["mu"]) for r in s["per_sample"]] == [(1, [0.01, 0.1]), (2, [0.01, 0.1])]
    for r in s["per_sample"]:
        one = estimates(joined, st, [r["seed"]])
        for est in ("E1", "model_free"):
            for q in ("b1", "b2", "c"):
                assert r[est][q] == pytest.approx(one[f"{est}.{q}"], rel=1e-12), (est, q)
    assert "| sample | mu | E1 b1 | E1 b2 | E1 c | model-free b1 | model-free b2 |" in page
    assert "- E1 fit: b1 " in page and "- model-free: b1 " in page


def test_a_bad_piece_is_one_line_and_nothing_is_written(tmp_path: Path, study):
    _, _, configs = study
    two = tmp_path / "two.yaml"
    two.write_text(Path(configs[0]).read_text().replace("seeds: [1]", "seeds: [1, 2]"))
    with pytest.raises(JamshearError, match="one sample and one mu"):
        pcn.pieces(tmp_path, None, [two])
    wrong = REPO / "config" / "systematics" / "baseline.yaml"
    out = tmp_path / "page.md"
    r = subprocess.run(
        [sys.executable, "-m", "jamshear.cli", "paper-conditions", "--configs", str(wrong),
         "--root", str(tmp_path), "--out", str(out), "--json", str(tmp_path / "s.json")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "not 'paper-conditions'" in lines[0], r.stderr
    assert not out.exists() and not (tmp_path / "s.json").exists()
    assert not (tmp_path / "gallery" / "paper_conditions_tails.png").exists()


def test_the_page_figure_is_drawn_from_the_summary(tmp_path: Path, study):
    # the model-free collapse: every point of the curves whose crossing is measured,
    # x = gamma0 / gamma_c(curve) (so F = 1/2 at x = 1 on every curve, by construction
    # of gamma_c, to the log-linear interpolation between its two bracketing points)
    from jamshear.figures.tails import write_tails_figure

    root, archive, configs = study
    s = build_summary(pcn.pieces(root, archive, configs), root, archive)
    rows = s["collapse"]
    assert rows and {r["mu"] for r in rows} == {0.01, 0.1}
    assert all(set(r) == {"mu", "seed", "dphi", "gamma0", "x", "F"} for r in rows)
    lin = [r["F"] for r in rows if r["x"] < 1e-2]
    assert lin and all(abs(f - 1) < 0.1 for f in lin)  # the linear plateau
    assert all(r["F"] < 0.5 for r in rows if r["x"] > 1.5 and r["F"] > 0)
    png = tmp_path / "gallery" / "t.png"
    write_tails_figure(png, rows, s["tail_collapse"])
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_the_shipped_pieces_cover_three_samples_and_two_mu():
    found = pcn.pieces(REPO, None)
    assert sorted({p.seed for p in found}) == [1, 2, 3]
    assert sorted({p.mu for p in found}) == [0.01, 0.1]
    for p in found:
        c = p.cfg
        assert c["system"]["N"] == 4000 and c["shear"]["omega"] == pytest.approx(1e-4)
        offs = {o for b in c["figures"]["fig05"]["runs"] for o in b["phi_offset"]}
        assert {1e-4, 2e-4, 5e-4, 1e-3, 1e-2, 3e-2} <= offs


def test_gap_reading():
    # apart: the whole interval beyond the band's half-width on either side; agree:
    # inside it; unresolved: across its edge; no interval: one sample
    assert gap_reading({"low": 0.06, "high": 0.2}, 0.05) == "apart"
    assert gap_reading({"low": -0.4, "high": -0.051}, 0.05) == "apart"
    assert gap_reading({"low": -0.05, "high": 0.05}, 0.05) == "agree"
    assert gap_reading({"low": 0.01, "high": 0.08}, 0.05) == "unresolved"
    assert gap_reading({"low": -0.3, "high": 0.3}, 0.05) == "unresolved"
    assert gap_reading({"value": 0.3, "low": None, "high": None}, 0.05) == "no interval"


def test_estimates_apart_are_decided_by_their_agreement_not_by_a_width():
    # E1 out of the band, the model-free estimate undecided, the two apart: the line
    # says each one's verdict and that their agreement decides, not the model-free's
    # half-width (a narrower model-free interval would leave E1 where it is)
    parts = [Outcome(FAILS), Outcome(INCONCLUSIVE, "needs an interval half-width <= 0.003")]
    line = apart_decide(parts, {"value": -0.39, "low": -0.51, "high": -0.28, "reading": "apart"})
    assert line == (
        "E1 fit: does not hold; model-free: inconclusive at this resolution; decided once "
        "the estimates agree (E1 - model-free -0.39 [-0.51, -0.28] now)"
    )
    assert "half-width" not in line


def test_docs_paper_conditions_md_is_the_commands_output(tmp_path: Path):
    """docs/paper_conditions.md is what `jamshear paper-conditions` writes from the
    committed archive alone (docs/archive, an empty --root): every number on the page
    comes from archived pieces. Regenerate with the command after archiving a piece."""
    out = tmp_path / "paper_conditions.md"
    r = subprocess.run(
        [sys.executable, "-m", "jamshear.cli", "paper-conditions", "--root", str(tmp_path),
         "--out", str(out), "--json", str(tmp_path / "s.json")],
        cwd=REPO, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert (REPO / "docs" / "paper_conditions.md").read_text() == out.read_text(), (
        "docs/paper_conditions.md is not the command's output from docs/archive: "
        "jamshear paper-conditions --root <empty dir>"
    )
    assert (tmp_path / "gallery" / "paper_conditions_tails.png").stat().st_size > 10_000
