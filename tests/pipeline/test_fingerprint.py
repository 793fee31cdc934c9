"""jamshear fingerprint: sha256 of a results folder, and what a comparison reports."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from jamshear.cli import main
from jamshear.errors import JamshearError
from jamshear.pipeline import fingerprint as fp


def _results(root: Path, g: np.ndarray, b1: float = 1.0123456789) -> Path:
    """A minimal results/ folder: dataset.nc, analysis/phi_c.csv, analysis/exponents.json."""
    (root / "analysis").mkdir(parents=True, exist_ok=True)
    n = g.size
    ds = xr.Dataset(
        {"G_storage": ("run", g), "Z": ("run", np.linspace(3.0, 4.0, n))},
        coords={"mu": ("run", np.full(n, 0.01)), "seed": ("run", np.arange(n))},
        attrs={"git_commit": "abc", "created_utc": "2026-01-01T00:00:00Z"},
    )
    ds.to_netcdf(root / "dataset.nc", engine="h5netcdf")
    (root / "analysis" / "phi_c.csv").write_text("mu,seed,phi_c,phi_c_err\n0.01,1,0.842,\n")
    doc = {
        "schema": "jamshear.exponents",
        "git_commit": "abc",
        "created_utc": "now",
        "scaling": {"b1": {"value": b1, "stderr": 0.01}, "n_points": 12},
        "Q_peak": [0.5, None, 0.25],
    }
    (root / "analysis" / "exponents.json").write_text(json.dumps(doc))
    return root


def test_identical_results_match_and_provenance_is_ignored(tmp_path: Path) -> None:
    g = np.array([0.5, 0.25, 1e-3])
    a = fp.fingerprint(_results(tmp_path / "a", g))
    b_root = _results(tmp_path / "b", g)
    with xr.open_dataset(b_root / "dataset.nc", engine="h5netcdf") as ds:
        ds2 = ds.load()
    ds2.attrs["git_commit"] = "another"
    ds2.to_netcdf(b_root / "dataset.nc", engine="h5netcdf")
    b = fp.fingerprint(b_root)
    assert fp.compare(a, b) == []
    assert set(a["dataset"]) == {"G_storage", "Z", "mu", "seed"}
    assert a["exponents"] == {
        "/Q_peak[0]": "0.5",
        "/Q_peak[2]": "0.25",
        "/scaling/b1/stderr": "0.01",
        "/scaling/b1/value": "1.0123456789",
        "/scaling/n_points": 12,
    }


def test_one_ulp_in_an_array_is_a_difference(tmp_path: Path) -> None:
    g = np.array([0.5, 0.25, 1e-3])
    a = fp.fingerprint(_results(tmp_path / "a", g))
    g2 = g.copy()
    g2[1] = np.nextafter(g2[1], 1.0)
    b = fp.fingerprint(_results(tmp_path / "b", g2))
    assert fp.compare(a, b) == ["dataset.nc: G_storage differs (values)"]


def test_exponents_compare_within_rtol(tmp_path: Path) -> None:
    g = np.array([0.5, 0.25])
    a = fp.fingerprint(_results(tmp_path / "a", g, b1=1.0))
    near = fp.fingerprint(_results(tmp_path / "b", g, b1=1.0 + 1e-9))
    far = fp.fingerprint(_results(tmp_path / "c", g, b1=1.0 + 1e-4))
    assert fp.compare(a, near) == []
    assert fp.compare(a, near, rtol=0.0) == [
        "exponents.json/scaling/b1/value: 1.0 here, 1.000000001 in the reference"
    ]
    assert fp.compare(a, far) == [
        "exponents.json/scaling/b1/value: 1.0 here, 1.0001 in the reference"
    ]


def test_cli_writes_then_matches_then_reports_differences(tmp_path: Path, capsys) -> None:
    root = _results(tmp_path / "r", np.array([0.5, 0.25]))
    ref = tmp_path / "ref.json"
    assert main(["fingerprint", str(root), "--out", str(ref)]) == 0
    assert fp.read(ref)["schema"] == fp.SCHEMA
    assert main(["fingerprint", str(root), "--against", str(ref)]) == 0
    assert capsys.readouterr().out.startswith("match: ")
    (root / "analysis" / "phi_c.csv").write_text("mu,seed,phi_c,phi_c_err\n0.01,1,0.843,\n")
    assert main(["fingerprint", str(root), "--against", str(ref)]) == 2
    cap = capsys.readouterr()
    assert "differs: analysis/phi_c.csv differs" in cap.out
    assert "1 difference(s)" in cap.err


def test_bad_input_is_one_clear_error(tmp_path: Path, capsys) -> None:
    root = _results(tmp_path / "r", np.array([0.5]))
    (root / "analysis" / "exponents.json").unlink()
    with pytest.raises(JamshearError, match=r"exponents.json is missing"):
        fp.fingerprint(root)
    bad = tmp_path / "bad.json"
    bad.write_text('{"schema": "something.else"}')
    with pytest.raises(JamshearError, match="is not a jamshear.fingerprint file"):
        fp.read(bad)
    root2 = _results(tmp_path / "r2", np.array([0.5]))
    assert main(["fingerprint", str(root2), "--against", str(bad)]) == 2
    assert "is not a jamshear.fingerprint file" in capsys.readouterr().err
    assert main(["fingerprint", str(root2), "--against", str(bad), "--rtol", "-1"]) == 2
