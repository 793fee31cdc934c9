"""Tests of run_analysis and exponents.json: jamshear.analysis.exponents.

The synthetic sets (``analysis_synthetic``) come from the paper's own forms with a
fixed random seed; tolerances are justified next to each assertion.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr
from analysis_synthetic import A0, A1, B1, B2, make_dataset

from jamshear import analysis as an

# --------------------------------------------------------------------------- driver


def _assert_strict_json(path):
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    return json.loads(text)


def test_run_analysis_synthetic(tmp_path):
    ds, truth = make_dataset()
    cfg = {"analysis": {"Q_phis": [0.845, 0.87], "extra_key": 1}}
    res = an.run_analysis(ds, cfg, tmp_path)
    assert res["phi_c_csv"] == tmp_path / "phi_c.csv"
    tab = an.read_phi_c_csv(tmp_path / "phi_c.csv")
    assert an.phi_c_lookup(tab, 0.01, 1) == truth[1]
    exps = _assert_strict_json(tmp_path / "exponents.json")
    assert exps == res["exponents"]
    for key in (
        "scaling",
        "a",
        "G0",
        "Z0",
        "Q_peak",
        "crossing_mu",
        "paper",
        "reasons",
        "settings",
        "jamshear_version",
        "git_commit",
        "created_utc",
    ):
        assert key in exps
    assert exps["settings"]["ignored_keys"] == ["extra_key"]
    assert exps["settings"]["G_th"] == 1e-3 and exps["settings"]["persist"] == 1
    sc = exps["scaling"]
    assert sc["reason"] is None and sc["n_points"] > 100
    # G_lin is itself estimated (plateau mean up to 1e-6, biased ~1 % where the
    # crossover is close), so only 10 % agreement is asked for here; the exact
    # recovery is tested on known G_lin above
    assert sc["b1"]["value"] == pytest.approx(B1, rel=0.1)
    assert sc["b2"]["value"] == pytest.approx(B2, rel=0.1)
    assert sc["c"]["value"] == pytest.approx(A1, rel=0.1)
    assert sc["paper"]["b2"] == {"value": 0.9, "stderr": 0.02}
    assert set(exps["G0"]) == {"0.1", "0.01"}
    # G0 = 0.2 - 0.5 mu; from the Eq. 24 fit over 16 G_lin points with 1 % noise
    assert exps["G0"]["0.01"]["value"] == pytest.approx(0.195, abs=0.02)
    assert exps["a"]["overall"]["value"] == pytest.approx(0.5, rel=0.2)
    assert exps["Z0"]["0.1"]["value"] == pytest.approx(3 + 2 * 0.15 + 0.01, abs=0.01)
    assert exps["G0_vs_Z0"]["slope"]["value"] > 0
    # phi = 0.845 and 0.87 exist for seed 0 only; F of Eq. E1 has Q < 0 everywhere,
    # so Q_peak < 0 for every mu and there is no crossing (null with a reason)
    for phi in ("0.845", "0.87"):
        assert set(exps["Q_peak"][phi]) == {"0.1", "0.01"}
        assert all(v["value"] < 0 for v in exps["Q_peak"][phi].values())
        assert exps["crossing_mu"][phi]["value"] is None
        assert "sign" in exps["crossing_mu"][phi]["reason"]
    assert exps["crossing_mu"]["0.845"]["paper"] == 0.004
    assert exps["crossing_mu"]["0.87"]["paper"] == 0.009
    assert exps["paper"]["a"] == {"value": 0.52, "stderr": 0.1}


def test_run_analysis_exact_data_linear_glin(tmp_path):
    # noise-free data + the extrapolating G_lin estimator: the end-to-end chain
    # (phi_c -> dphi -> G_lin -> Eq. 17 fit, Eq. 24 fit) returns the generating values;
    # what remains is the ~0.1 % residual bias of G_lin (curvature of 1 - F)
    ds, _ = make_dataset(noise=0.0)
    exps = an.run_analysis(ds, {"analysis": {"glin_method": "linear"}}, tmp_path)["exponents"]
    sc = exps["scaling"]
    assert sc["b1"]["value"] == pytest.approx(B1, rel=0.005)
    assert sc["b2"]["value"] == pytest.approx(B2, rel=0.005)
    assert sc["c"]["value"] == pytest.approx(A1, rel=0.005)
    assert sc["A0"]["value"] == pytest.approx(A0, abs=0.02)
    for mu, g0 in (("0.1", 0.15), ("0.01", 0.195)):
        assert exps["G0"][mu]["method"] == "fit"
        assert exps["G0"][mu]["value"] == pytest.approx(g0, rel=0.005)
        assert exps["a"]["per_mu"][mu]["value"] == pytest.approx(0.5, rel=0.01)


def test_run_analysis_given_phi_c_is_not_rewritten(tmp_path):
    ds, _ = make_dataset()
    pc_path = an.write_phi_c_csv(an.phi_c_table(ds), tmp_path / "given.csv")
    out = tmp_path / "out"
    res = an.run_analysis(ds, {}, out, phi_c=pc_path)
    assert res["phi_c_csv"] is None and not (out / "phi_c.csv").exists()
    assert res["exponents"]["phi_c_source"] == "given"
    assert res["exponents"]["scaling"]["b1"]["value"] == pytest.approx(B1, rel=0.1)


@pytest.mark.parametrize("kind", ["no_runs", "bare"])
def test_run_analysis_empty_dataset(tmp_path, kind):
    if kind == "no_runs":
        e = np.empty(0)
        ds = xr.Dataset(
            {"G_storage": ("run", e), "G_storage_noise": ("run", e)},
            coords={c: ("run", e) for c in ("mu", "phi", "gamma0", "omega", "phi_offset")}
            | {"seed": ("run", np.empty(0, dtype=int))},
        )
    else:
        ds = xr.Dataset()
    res = an.run_analysis(ds, {"analysis": None}, tmp_path)
    tab = an.read_phi_c_csv(tmp_path / "phi_c.csv")
    assert tab.empty and list(tab.columns) == list(an.PHI_C_COLUMNS)
    exps = _assert_strict_json(tmp_path / "exponents.json")
    assert exps == res["exponents"]
    sc = exps["scaling"]
    # INTERFACE10.md: a number that cannot be computed is still a block, value null
    for blk in (sc, exps["scaling_model_free"]):
        assert all(blk[k]["value"] is None for k in ("b1", "b2", "c"))
        assert all(isinstance(blk[k]["reason"], str) for k in ("b1", "b2", "c"))
        assert all(blk[k]["interval"] is None for k in ("b1", "b2", "c"))
    assert isinstance(sc["reason"], str) and sc["paper"]["c"]["value"] == 1.13
    assert exps["a"]["overall"]["value"] is None and isinstance(exps["a"]["reason"], str)
    assert exps["G0"] is None and exps["Z0"] is None
    assert exps["Q_peak"] == {"0.845": None, "0.87": None}
    assert exps["crossing_mu"]["0.87"]["value"] is None
    assert isinstance(exps["crossing_mu"]["0.87"]["reason"], str)
    for k in ("dataset", "phi_c", "scaling", "a", "G0", "Z0", "Q_peak"):
        assert isinstance(exps["reasons"][k], str)


def test_exponents_interval_blocks(tmp_path):
    # INTERFACE10.md: every compared number has value, stderr, interval, n_points, reason
    ds, truth = make_dataset()
    exps = an.run_analysis(ds, {}, tmp_path)["exponents"]
    keys = {"value", "stderr", "interval", "n_points", "reason"}
    ivk = {"low", "high", "level", "method", "n_samples", "phi_c_shift"}
    blocks = [exps["scaling"][k] for k in ("b1", "b2", "c", "A0")]
    blocks += [exps["scaling_model_free"][k] for k in ("b1", "b2", "c")]
    blocks += list(exps["G0"].values()) + list(exps["Z0"].values())
    blocks += list(exps["phi_c"].values()) + [exps["a"]["overall"]]
    for b in blocks:
        assert keys <= set(b), b
        iv = b["interval"]
        assert set(iv) == ivk and iv["n_samples"] == 2 and iv["level"] == 0.68
        assert iv["low"] <= b["value"] <= iv["high"]
        assert iv["phi_c_shift"] is not None
    # phi_c per seed is 0.84 / 0.8405 (scan step 1e-4): mean 0.84025, interval from the two
    pc = exps["phi_c"]["0.01"]
    assert pc["value"] == pytest.approx(0.84025) and pc["resolution"] == pytest.approx(1e-4)
    assert pc["interval"]["low"] < 0.84 and pc["interval"]["high"] > 0.8405
    assert {e["source"] for e in exps["phi_c_errors"]} == {"scan"}
    # G_lin at the fixed-phi points (the scans): at phi = 0.8403 seed 0 (phi_c = 0.84) is
    # jammed, seed 1 (0.8405) is not (G ~ 0, not reliable): one sample, no interval
    g = exps["G_lin"]["0.01"]["0.8403"]
    assert keys <= set(g) and g["n_points"] == 1
    assert g["interval"] is None and "fewer than 2" in g["reason"]
    assert "0.8397" not in exps["G_lin"]["0.01"]  # nobody jammed there
    # the E1 fit excludes the G_lin points (gamma0 <= 1e-6) and yielding (>= 1e-2)
    assert "glin_max_gamma0 < gamma0" in exps["scaling"]["selection"]
