"""Tests of the jamming point (App. D) and phi_c.csv: jamshear.analysis.phi_c.

The synthetic sets (``analysis_synthetic``) come from the paper's own forms with a
fixed random seed; tolerances are justified next to each assertion.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from analysis_synthetic import make_dataset, phi_grid, step_G

from jamshear import analysis as an
from jamshear.errors import JamshearError
from jamshear.naming import select

# --------------------------------------------------------------------------- phi_c


def test_find_phi_c_exact_on_step_unsorted():
    rng = np.random.default_rng(0)
    phi = phi_grid()
    G = step_G(phi, rng)
    noise = np.full(phi.size, 2e-4)
    perm = rng.permutation(phi.size)
    assert an.find_phi_c(phi[perm], G[perm], noise[perm]) == 0.8415


def test_find_phi_c_rejects_spike_with_large_noise():
    rng = np.random.default_rng(0)
    phi = phi_grid()
    G = step_G(phi, rng)
    noise = np.full(phi.size, 2e-4)
    i = int(np.flatnonzero(phi == 0.841)[0])
    G[i], noise[i] = 5e-3, 6e-3  # above G_th, but within its own noise
    G[i + 1], noise[i + 1] = 4e-3, 5e-3  # a second one, so persist alone cannot help
    assert an.find_phi_c(phi, G, noise) == 0.8415
    # the literal App. D rule (no noise test, no persistence) is fooled by the spike
    assert an.find_phi_c(phi, G, None, persist=0) == 0.841


def test_find_phi_c_persist_rejects_isolated_spike():
    rng = np.random.default_rng(0)
    phi = phi_grid()
    G = step_G(phi, rng)
    noise = np.full(phi.size, 2e-4)
    i = int(np.flatnonzero(phi == 0.8405)[0])
    G[i] = 5e-3  # well above G_th and its noise, but the next point is unjammed
    assert an.find_phi_c(phi, G, noise, persist=1) == 0.8415
    assert an.find_phi_c(phi, G, noise, persist=0) == 0.8405


def test_find_phi_c_edge_cases():
    phi = phi_grid()
    assert math.isnan(an.find_phi_c(phi, np.zeros(phi.size), np.zeros(phi.size)))
    assert math.isnan(an.find_phi_c([], [], []))
    # the jump at the very last point: no following point exists to confirm it
    G = np.zeros(phi.size)
    G[-1] = 0.2
    assert an.find_phi_c(phi, G, None) == phi[-1]
    # NaN G fails, NaN noise counts as unknown
    G = np.where(phi >= 0.8415, 0.2, 0.0)
    G[phi == 0.8415] = np.nan
    noise = np.full(phi.size, np.nan)
    assert an.find_phi_c(phi, G, noise) == 0.8416
    with pytest.raises(JamshearError):
        an.find_phi_c([0.84, 0.85], [0.1], None)


@pytest.mark.parametrize("multiindex", [False, True])
def test_select_on_analysis_dataset(multiindex):
    # the analysis selects with jamshear.naming.select (one tolerance, 1e-9 relative):
    # half a 1e-12 relative offset matches, a missing coordinate raises
    ds, _ = make_dataset(multiindex=multiindex)
    sub = select(ds, phi=0.84 + 1e-12 * 0.84 * 0.5, gamma0=1e-7, mu=0.01)
    assert sub.sizes["run"] == 3  # seed 0 at omega 1e-3 and 1e-2, seed 1 (0.84 in scan)
    assert select(ds, mu=[0.1, 0.01]).sizes["run"] == ds.sizes["run"]
    assert select(ds, mu=0.5).sizes["run"] == 0
    with pytest.raises(JamshearError, match="no coordinate"):
        select(ds, temperature=1.0)


@pytest.mark.parametrize("multiindex", [False, True])
def test_phi_c_table(multiindex):
    ds, truth = make_dataset(multiindex=multiindex)
    tab = an.phi_c_table(ds, gamma0=1e-7)
    assert list(tab.columns) == list(an.PHI_C_COLUMNS)
    assert set(tab["seed"]) == {"0", "1", "mean"}
    for mu in (0.1, 0.01):
        for seed, pc in truth.items():
            assert an.phi_c_lookup(tab, mu, seed) == pc  # exact: a scan point
            assert math.isnan(
                tab.loc[(tab["mu"] == mu) & (tab["seed"] == str(seed)), "phi_c_err"].iloc[0]
            )
        # mean of 0.84 and 0.8405, standard error std/sqrt(2) = 0.00025
        assert an.phi_c_lookup(tab, mu) == pytest.approx(0.84025, abs=1e-12)
        row = tab[(tab["mu"] == mu) & (tab["seed"] == "mean")]
        assert row["phi_c_err"].iloc[0] == pytest.approx(2.5e-4, rel=1e-9)
    with pytest.raises(JamshearError, match="no phi_c"):
        an.phi_c_lookup(tab, 0.5, 0)


def test_phi_c_csv_roundtrip_and_errors(tmp_path):
    ds, _ = make_dataset()
    tab = an.phi_c_table(ds)
    path = an.write_phi_c_csv(tab, tmp_path / "sub" / "phi_c.csv")
    back = an.read_phi_c_csv(path)
    pd.testing.assert_frame_equal(back.reset_index(drop=True), tab.reset_index(drop=True))
    assert [p.name for p in (tmp_path / "sub").iterdir()] == ["phi_c.csv"]  # no temp left
    with pytest.raises(JamshearError, match="not found"):
        an.read_phi_c_csv(tmp_path / "missing.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("mu,seed,phi\n0.01,0,0.84\n")
    with pytest.raises(JamshearError, match="lacks columns"):
        an.read_phi_c_csv(bad)
    bad.write_text("mu,seed,phi_c,phi_c_err\n0.01,0,abc,\n")
    with pytest.raises(JamshearError, match="not numeric"):
        an.read_phi_c_csv(bad)
    bad.write_bytes(b"")
    with pytest.raises(JamshearError):
        an.read_phi_c_csv(bad)
