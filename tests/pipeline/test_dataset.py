"""jamshear.pipeline.dataset: aggregation of run files into results/dataset.nc and loops.nc."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from jamshear.engine import io
from jamshear.errors import JamshearError
from jamshear.naming import select
from jamshear.pipeline import dataset
from jamshear.provenance import VOLATILE_ATTRS

DOCUMENTED_VARS = {
    "G_storage",
    "G_loss",
    "G_storage_noise",
    "G_loss_noise",
    "G_storage_period",
    "G_loss_period",
    "pressure",
    "Z",
    "n_slide_gain",
}
DOCUMENTED_COORDS = {"mu", "phi", "gamma0", "omega", "seed", "phi_offset", "N", "period"}


def run_attrs(**kw):
    a = {
        "phi": 0.87,
        "mu": 0.01,
        "gamma0": 1e-6,
        "omega": 1e-3,
        "seed": 1,
        "n": 64,
        "periods": 2,
        "measure_period": 2,
        "samples_per_period": 16,
        "dt": 0.05,
        "T_start": math.nan,
        "T_at_start": math.nan,
        "relax_steps_before_shear": 0,
        "k_n": 1.0,
        "k_t": 1.0,
        "eta_n": 1.0,
        "eta_t": 1.0,
        "history": "paper",
        "G_storage": 0.25,
        "G_loss": 0.01,
        "G_storage_noise": 1e-4,
        "G_loss_noise": 2e-4,
        "pressure": 1e-3,
        "Z": 3.6,
        "n_slide_gain": 0,
        "source": "compress.h5",
    }
    a.update(kw)
    return a


def write_fake_run(path: Path, **kw) -> Path:
    """A schema-valid run file with sigma = G gamma and per-period moduli G + 0.01 p."""
    a = run_attrs(**kw)
    periods, spp = a["periods"], a["samples_per_period"]
    period = 2 * math.pi / a["omega"]
    t = np.arange(periods * spp) * period / spp
    gamma = a["gamma0"] * (1 - np.cos(a["omega"] * t))
    ts = {c: np.zeros(periods * spp) for c in io.RUN_TIMESERIES_COLUMNS}
    ts.update(time=t, gamma=gamma, sigma=a["G_storage"] * gamma + 1e-9 * (t >= period))
    p = np.arange(1, periods + 1)
    mod = {
        "period": p,
        "G_storage": a["G_storage"] + 0.01 * p,
        "G_loss": np.full(periods, a["G_loss"]),
        "G_storage_noise": np.full(periods, 1e-4),
        "G_loss_noise": np.full(periods, 1e-4),
    }
    io.write_run(path, attrs=a, timeseries=ts, moduli=mod, final_state=None)
    return path


@pytest.fixture
def runs(tmp_path):
    d = tmp_path / "runs"
    d.mkdir()
    specs = [
        ("a.h5", {}),
        ("b.h5", {"mu": 0.0, "G_storage": 0.06}),
        ("c.h5", {"phi": 0.845, "G_storage": 0.1}),
        ("d.h5", {"gamma0": 1e-4, "G_storage": 0.2}),
        ("e.h5", {"seed": 2, "periods": 3, "measure_period": 3}),
        ("f.h5", {"omega": 1e-2, "Z": math.nan}),
    ]
    return [write_fake_run(d / name, **kw) for name, kw in specs]


@pytest.fixture
def phi_c_csv(tmp_path):
    p = tmp_path / "phi_c.csv"
    p.write_text("mu,seed,phi_c,phi_c_err\n0.01,1,0.842,\n0.01,2,,\n0.01,mean,0.842,\n0,1,0.843,\n")
    return p


def test_aggregate_builds_the_documented_dataset(tmp_path, runs, phi_c_csv):
    out = tmp_path / "results" / "dataset.nc"
    got = dataset.aggregate(
        runs, out, config_text="title: a test\nseeds: [1]\n", phi_c_csv=phi_c_csv
    )
    assert got == out and out.is_file()
    assert [p.name for p in out.parent.iterdir()] == ["dataset.nc"]  # no temporary left
    with xr.open_dataset(out, engine="h5netcdf") as raw:
        assert DOCUMENTED_VARS <= set(raw.data_vars)
        assert DOCUMENTED_COORDS <= set(raw.coords)
        for name in list(raw.data_vars) + list(raw.coords):
            assert raw[name].attrs.get("units"), name
            assert raw[name].attrs.get("long_name"), name
        assert raw.attrs["config"].startswith("title: a test")
        assert raw.attrs["title"] == "a test"
        for key in ("jamshear_version", "git_commit", "created_utc"):
            assert key in raw.attrs
        assert raw["seed"].dtype.kind == "i" and raw["N"].dtype.kind == "i"
        assert raw.sizes == {"run": 6, "period": 3}
        # sorted by (mu, phi, gamma0, omega, seed)
        keys = list(zip(*(raw[c].values.tolist() for c in dataset.INDEX), strict=True))
        assert keys == sorted(keys)
        assert keys[0] == (0.0, 0.87, 1e-6, 1e-3, 1)


def test_aggregate_is_deterministic_in_run_order(tmp_path, runs):
    dataset.aggregate(runs, tmp_path / "x.nc")
    dataset.aggregate(list(reversed(runs)), tmp_path / "y.nc")
    x = dataset.open_dataset(tmp_path / "x.nc")
    y = dataset.open_dataset(tmp_path / "y.nc")
    # provenance time stamps differ when the two writes straddle a second
    for d in (x, y):
        for key in VOLATILE_ATTRS:
            d.attrs.pop(key, None)
    xr.testing.assert_identical(x.drop_vars("run_file"), y.drop_vars("run_file"))


def test_values_periods_and_phi_offset(tmp_path, runs, phi_c_csv):
    dataset.aggregate(runs, tmp_path / "d.nc", phi_c_csv=phi_c_csv)
    ds = dataset.open_dataset(tmp_path / "d.nc")
    r = ds.sel(mu=0.01, phi=0.845)
    assert float(r.G_storage.squeeze()) == pytest.approx(0.1)
    assert float(r.phi_offset.squeeze()) == pytest.approx(0.003, abs=1e-12)
    # per-period moduli, NaN past a run's periods
    e = select(ds, seed=2)
    assert e.G_storage_period.values.tolist() == [[0.26, 0.27, 0.28]]
    a = select(ds, mu=0.01, phi=0.87, gamma0=1e-6, omega=1e-3, seed=1)
    per = a.G_storage_period.values[0]
    assert per[:2].tolist() == [0.26, 0.27] and math.isnan(per[2])
    # phi_offset: seed 2 has an empty phi_c -> NaN; mu = 0 seed 1 -> 0.87 - 0.843
    assert math.isnan(float(e.phi_offset.squeeze()))
    b = select(ds, mu=0.0)
    assert float(b.phi_offset.squeeze()) == pytest.approx(0.027, abs=1e-12)
    assert math.isnan(float(select(ds, omega=1e-2).Z.squeeze()))


def test_without_phi_c_every_offset_is_nan(tmp_path, runs):
    dataset.aggregate(runs, tmp_path / "d.nc")
    ds = dataset.open_dataset(tmp_path / "d.nc")
    assert np.isnan(ds.phi_offset.values).all()


def test_select_has_float_tolerance(tmp_path, runs):
    dataset.aggregate(runs, tmp_path / "d.nc")
    ds = dataset.open_dataset(tmp_path / "d.nc")
    assert select(ds, phi=0.87 * (1 + 1e-12)).sizes["run"] == 5
    assert select(ds, phi=0.1 + 0.745).sizes["run"] == 1  # 0.8450000000000001
    assert select(ds, gamma0=[1e-6, 1e-4]).sizes["run"] == 6
    assert select(ds, mu=0).sizes["run"] == 1
    assert select(ds, mu=0.02).sizes["run"] == 0
    with pytest.raises(JamshearError, match="no coordinate"):
        select(ds, temperature=1.0)
    # works on the plain file too (no MultiIndex)
    with xr.open_dataset(tmp_path / "d.nc", engine="h5netcdf") as raw:
        assert select(raw, seed=2).sizes["run"] == 1


def test_loops_of_the_measured_period(tmp_path, runs):
    keys = [
        {"mu": 0.01, "phi": 0.87, "gamma0": 1e-6, "omega": 1e-3, "seed": 1},
        {"seed": 2, "mu": 0.01, "phi": 0.87, "gamma0": 1e-6, "omega": 1e-3},
    ]
    dataset.aggregate(runs, tmp_path / "d.nc", loops_out=tmp_path / "loops.nc", loop_keys=keys)
    lp = dataset.open_loops(tmp_path / "loops.nc")
    assert lp.sizes == {"loop": 2, "sample": 16}
    for name in ("gamma", "sigma"):
        assert lp[name].dims == ("loop", "sample")
        assert lp[name].attrs["units"] and lp[name].attrs["long_name"]
    one = lp.sel(seed=1)
    g = one.gamma.values.ravel()
    assert g[0] == pytest.approx(0.0, abs=1e-18)  # the period starts at gamma = 0
    assert g.max() == pytest.approx(2e-6, rel=1e-6)
    # the measured (second) period: sigma carries the +1e-9 of t >= T
    s = one.sigma.values.ravel()
    assert s == pytest.approx(0.25 * g + 1e-9)
    assert int(one.n_samples.squeeze()) == 16
    assert float(one.time.values.ravel()[0]) == 0.0


def test_loop_keys_from_a_csv_file_and_all_runs(tmp_path, runs):
    f = tmp_path / "keys.csv"
    f.write_text("seed,mu,phi,gamma0,omega\n1,0,0.87,1e-06,0.001\n")
    dataset.aggregate(runs, tmp_path / "d.nc", loops_out=tmp_path / "l.nc", loop_keys=f)
    assert dataset.open_loops(tmp_path / "l.nc").sizes["loop"] == 1
    dataset.aggregate(runs, tmp_path / "d.nc", loops_out=tmp_path / "all.nc")
    assert dataset.open_loops(tmp_path / "all.nc").sizes["loop"] == len(runs)


def test_errors(tmp_path, runs):
    with pytest.raises(JamshearError, match="not among the aggregated runs"):
        dataset.aggregate(
            runs,
            tmp_path / "d.nc",
            loops_out=tmp_path / "l.nc",
            loop_keys=[(1, 0.5, 0.87, 1e-6, 1e-3)],
        )
    dup = write_fake_run(tmp_path / "dup.h5")
    with pytest.raises(JamshearError, match="two run files for the same run"):
        dataset.aggregate([*runs, dup], tmp_path / "d2.nc")
    assert not (tmp_path / "d2.nc").exists()
    with pytest.raises(JamshearError, match="not found"):
        dataset.open_dataset(tmp_path / "missing.nc")
    with pytest.raises(JamshearError):
        dataset.aggregate([tmp_path / "nope.h5"], tmp_path / "d3.nc")


def test_empty_dataset(tmp_path):
    dataset.aggregate([], tmp_path / "e.nc", loops_out=tmp_path / "el.nc", loop_keys=[])
    ds = dataset.open_dataset(tmp_path / "e.nc")
    assert ds.sizes["run"] == 0
    assert DOCUMENTED_VARS <= set(ds.data_vars)
    assert select(ds, mu=0.1).sizes["run"] == 0
