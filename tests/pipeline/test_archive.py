"""The archive of finished studies (jamshear.pipeline.archive, ``jamshear archive``):
what it keeps, that a live run wins over it, that a study whose config has changed
since it was archived is not read from it, and that bad input writes nothing. The
round trip through a real systematics table is in test_pipeline_e2e (smoke variants)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import xarray as xr
import yaml

from jamshear.errors import JamshearError
from jamshear.pipeline import archive
from jamshear.pipeline.config import load_config
from jamshear.pipeline.paths import paths
from jamshear.report import beyond

REPO = Path(__file__).resolve().parents[2]
HERTZ = REPO / "config" / "beyond" / "hertz.yaml"


def _finished(root: Path, cfg: dict, b2: float = 1.06) -> None:
    """The outputs archive_study keeps, as a finished run leaves them (a dataset with
    its commit, a phi_c table, an exponents.json, the resolved config)."""
    p = paths(cfg)
    for key in ("dataset", "phi_c", "exponents", "config"):
        (root / p[key]).parent.mkdir(parents=True, exist_ok=True)
    xr.Dataset(attrs={"git_commit": "0123456789abcdef"}).to_netcdf(
        root / p["dataset"], engine="h5netcdf"
    )
    (root / p["phi_c"]).write_text("mu,seed,phi_c,phi_c_err\n0.01,1,0.84,5e-05\n", encoding="utf-8")
    block = {"value": b2, "stderr": 0.01, "interval": {"low": b2 - 0.02, "high": b2 + 0.02,
                                                       "n_samples": 2}}  # fmt: skip
    exps = {"scaling": {"b1": block, "b2": block, "c": block},
            "scaling_model_free": {"b1": block, "b2": block, "c": block}}  # fmt: skip
    (root / p["exponents"]).write_text(json.dumps(exps), encoding="utf-8")
    (root / p["config"]).write_text(yaml.safe_dump(dict(cfg)), encoding="utf-8")


def test_archive_keeps_a_finished_study_with_its_commit_and_cost(tmp_path):
    cfg = load_config(HERTZ)
    root, arch = tmp_path / "run", tmp_path / "arch"
    _finished(root, cfg)
    written = archive.archive_study(cfg, root, arch)
    p = paths(cfg)
    for key in ("dataset", "phi_c", "exponents", "config"):
        assert (arch / p[key]).read_bytes() == (root / p[key]).read_bytes()
    rec = json.loads((arch / "results/beyond/hertz/measured.json").read_text())
    assert rec["study"] == "hertz" and rec["source_commit"] == "0123456789abcdef"
    assert rec["measured"] is None  # no benchmarks under this root
    assert len(written) == 5 and not list(arch.rglob("*.tmp"))
    # read from a checkout without results: the archived copies, the record current
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    info = archive.archived_info(cfg, fresh, arch)
    assert info["stale"] == [] and info["source_commit"] == "0123456789abcdef"
    assert archive.study_file(cfg, "exponents", fresh, arch) == arch / p["exponents"]
    # a live run wins, and the archive is not consulted for it
    assert archive.study_file(cfg, "exponents", root, arch) == root / p["exponents"]
    assert archive.archived_info(cfg, root, arch) is None
    # no archive: the (missing) live path
    assert archive.study_file(cfg, "exponents", fresh, None) == fresh / p["exponents"]


def test_a_study_whose_config_changed_is_not_read_from_the_archive(tmp_path):
    """Another phi_c window than the archived run's: the record says which keys
    changed and the readers get the missing live path; the cost block alone changes
    no result and leaves the record current."""
    cfg = load_config(HERTZ)
    root, arch, fresh = tmp_path / "run", tmp_path / "arch", tmp_path / "fresh"
    _finished(root, cfg)
    archive.archive_study(cfg, root, arch)
    fresh.mkdir()
    costly = {**cfg, "cost": {**cfg["cost"], "ns_per_particle_step": 99.0}}
    assert archive.archived_info(costly, fresh, arch)["stale"] == []
    moved = {**cfg, "phi_c": {**cfg["phi_c"], "gamma0": 2.0e-7}}
    assert archive.archived_info(moved, fresh, arch)["stale"] == ["phi_c.gamma0"]
    assert archive.study_file(moved, "exponents", fresh, arch) == fresh / paths(cfg)["exponents"]


def test_an_archived_study_takes_every_file_from_the_archive(tmp_path):
    """A study read from the archive gets its phi_c table from the archive too, even
    where a live file of the same path exists under the root (a ``phi_c: base``
    variant's base phi_c beside a default run): per study, never a mix."""
    cfg = load_config(REPO / "config" / "systematics" / "omega5e-4.yaml")
    assert cfg["systematics"]["phi_c"] == "base"
    root, arch, live = tmp_path / "run", tmp_path / "arch", tmp_path / "live"
    _finished(root, cfg)
    archive.archive_study(cfg, root, arch)
    p = paths(cfg)
    (live / p["phi_c"]).parent.mkdir(parents=True)
    (live / p["phi_c"]).write_text("mu,seed,phi_c,phi_c_err\n0.01,1,0.8,1e-4\n")  # another
    assert p["phi_c"] == "results/analysis/phi_c.csv"  # the base's path
    assert archive.study_file(cfg, "phi_c", live, arch) == arch / p["phi_c"]
    assert archive.study_file(cfg, "dataset", live, arch) == arch / p["dataset"]


def test_a_live_run_of_another_config_is_not_this_studys(tmp_path):
    """A dataset under the study's folder made by another config (its resolved config
    beside it differs): not this study's run; the archived copy is read instead."""
    cfg = load_config(HERTZ)
    root, arch, other = tmp_path / "run", tmp_path / "arch", tmp_path / "other"
    _finished(root, cfg)
    archive.archive_study(cfg, root, arch)
    assert archive.ran_here(cfg, root)
    _finished(other, {**cfg, "seeds": [7, 8]})
    assert not archive.ran_here(cfg, other)
    assert archive.study_file(cfg, "exponents", other, arch) == arch / paths(cfg)["exponents"]


def test_beyond_page_reads_an_archived_arm_and_names_its_commit(tmp_path):
    cfg = load_config(HERTZ)
    root, arch, fresh = tmp_path / "run", tmp_path / "arch", tmp_path / "fresh"
    _finished(root, cfg, b2=1.06)
    archive.archive_study(cfg, root, arch)
    fresh.mkdir()
    studies = beyond.study_configs(REPO)
    s = beyond.build_summary(studies, fresh, archive=arch)
    arm = s["laws"]["hertz"]
    assert arm["status"] == "done"
    assert arm["exponents"]["scaling"]["b2"]["value"] == pytest.approx(1.06)
    assert s["laws"]["hertz-mindlin"]["status"] == "not yet run"
    text = beyond.render_markdown(s)
    assert "Read from the archive of finished studies" in text and "hertz (run at 0123456)" in text
    # nothing read without the archive
    assert beyond.build_summary(studies, fresh)["laws"]["hertz"]["status"] == "not yet run"


def test_archive_of_an_unfinished_study_is_one_error_and_writes_nothing(tmp_path):
    cfg = load_config(HERTZ)
    arch = tmp_path / "arch"
    with pytest.raises(JamshearError, match="dataset.nc: missing"):
        archive.archive_study(cfg, tmp_path, arch)
    assert not arch.exists()
    r = subprocess.run(
        [sys.executable, "-m", "jamshear.cli", "archive", str(HERTZ), "--root", str(tmp_path),
         "--archive", str(arch)],
        cwd=REPO, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "missing" in r.stderr and not arch.exists()
    r = subprocess.run(
        [sys.executable, "-m", "jamshear.cli", "archive", "config/config.yaml", "--root",
         str(tmp_path), "--archive", str(arch)],
        cwd=REPO, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2 and "not a study config" in r.stderr and not arch.exists()


@pytest.mark.parametrize("cmd", ["systematics", "beyond", "studies table"])
@pytest.mark.parametrize("which", ["--out", "--json"])
def test_study_commands_with_an_unwritable_output_are_one_line(tmp_path, cmd, which):
    """An output folder that cannot be made: one error line naming the option, exit 2,
    and nothing written (checked before the summary is built)."""
    out = {"--out": str(tmp_path / "page.md"), "--json": str(tmp_path / "s.json")}
    out[which] = "/proc/nope/x"
    r = subprocess.run(
        [sys.executable, "-m", "jamshear.cli", *cmd.split(), "--root", str(tmp_path),
         "--out", out["--out"], "--json", out["--json"]],
        cwd=REPO, capture_output=True, text=True,
    )  # fmt: skip
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and f"{which} /proc/nope/x: cannot make its folder" in lines[0], lines
    assert sorted(p.name for p in tmp_path.iterdir()) == []
