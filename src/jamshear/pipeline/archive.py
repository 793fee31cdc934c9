"""Finished study outputs kept in the repository (``docs/archive/``).

Why: ``results/`` is not committed, so a fresh checkout (a new machine, a new session)
has none, while docs/systematics.md compares every variant with the baseline and
docs/beyond.md every arm with its reference -- together more hours of runs on 2 cores
than one sitting holds. Archiving the small outputs of a finished study (its dataset,
the phi_c table it used, its exponents, its resolved config and its measured cost)
lets those pages be rebuilt from studies run at different times. The engine is
bit-identical across commits (``jamshear fingerprint`` against docs/), and every
archived dataset carries the commit that made it, which the pages print.

Layout: the archive mirrors the repository, so the copy of
``results/systematics/omega5e-4/dataset.nc`` is
``docs/archive/results/systematics/omega5e-4/dataset.nc``. A reader asks
:func:`resolve` for a path relative to its results root and gets the live file where it
exists, else the archived copy: a live run always wins.

* :func:`archive_study` -- copy one finished study's outputs into the archive
  (``jamshear archive CONFIG...``);
* :func:`study_file` / :func:`resolve` -- where a reader finds a study's file (all of
  a study's files from the archive, only while its config is the one archived with it
  and it has not run under the root) or any one file;
* :func:`archived_info` -- whether (from which commit, and whether stale) a study is
  read from the archive;
* :func:`load_sample` -- a finished study's Eq. 17 sample, live or archived.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from jamshear.errors import JamshearError
from jamshear.pipeline.paths import output_root, paths

__all__ = [
    "ARCHIVE",
    "MEASURED_FILE",
    "archive_study",
    "archived_files",
    "archived_info",
    "default_archive",
    "kept_files",
    "load_sample",
    "ran_here",
    "resolve",
    "stale_keys",
    "study_file",
]

#: the archive, relative to the repository root
ARCHIVE = Path("docs") / "archive"
#: a study's measured cost and the commit of its dataset, beside its archived outputs
MEASURED_FILE = "measured.json"


def default_archive() -> Path:
    """The archive of the repository jamshear runs from."""
    from jamshear.pipeline.repo import repo_root

    return repo_root() / ARCHIVE


def kept_files(archive: str | Path | None = None) -> list[Path]:
    """Every file the archive (default: the repository's) holds, sorted; none where it
    does not exist (the inputs of the workflow's rule study_summaries, and whether a
    fresh plain run has that rule: jamshear.pipeline.cost)."""
    a = Path(archive) if archive is not None else default_archive()
    return sorted(p for p in a.rglob("*") if p.is_file()) if a.is_dir() else []


def resolve(root: str | Path, rel: str | Path, archive: str | Path | None = None) -> Path:
    """``root/rel`` where that file exists, else ``archive/rel`` where that exists, else
    ``root/rel`` (a reader then reports it missing). ``archive`` None: no archive."""
    live = Path(root) / rel
    if live.is_file() or archive is None:
        return live
    kept = Path(archive) / rel
    return kept if kept.is_file() else live


def archived_files(cfg: Mapping[str, Any]) -> list[str]:
    """The outputs of a study that the archive keeps (paths relative to the repository
    root), as its kind registers them (:data:`jamshear.pipeline.studies.KINDS`): the
    dataset, phi_c table, resolved config and, where the study has them, its exponents.
    The runs, states and figures are left out: the pages are rebuilt from these, and
    they are what a rerun reproduces bit for bit."""
    from jamshear.pipeline.studies import group_of, study_kind

    p = paths(cfg)
    group = group_of(cfg)
    if group is None:
        raise JamshearError("only a study config (a systematics block) can be archived")
    return [p[k] for k in study_kind(group).archive_keys]


def _measured_path(cfg: Mapping[str, Any], archive: str | Path) -> Path:
    return Path(archive) / output_root(cfg) / MEASURED_FILE


def stale_keys(cfg: Mapping[str, Any], kept: Mapping[str, Any]) -> list[str]:
    """The config keys (``section.key``) in which a study's config now differs from the
    resolved config archived with it; ``cost`` (the cost model's constants) is left out:
    it changes no result."""
    import yaml

    now = yaml.safe_load(yaml.safe_dump(dict(cfg)))
    out = []
    for sec in sorted(set(now) | set(kept)):
        if sec == "cost":
            continue
        a, b = now.get(sec), kept.get(sec)
        if a == b:
            continue
        if isinstance(a, dict) and isinstance(b, dict):
            out += [f"{sec}.{k}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
        else:
            out.append(sec)
    return out


def ran_here(cfg: Mapping[str, Any], root: str | Path) -> bool:
    """Whether the study ``cfg`` ran under ``root``: its dataset is there and the
    resolved config beside it (where there is one) is this config, so that a run of
    another config that wrote to the same folder (a study renamed, a test's variant of
    the same name) is not read as this study's."""
    import yaml

    p = paths(cfg)
    if not (Path(root) / p["dataset"]).is_file():
        return False
    live = Path(root) / p["config"]
    if not live.is_file():
        return True
    try:
        kept = yaml.safe_load(live.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return False
    return isinstance(kept, dict) and not stale_keys(cfg, kept)


def archived_info(
    cfg: Mapping[str, Any], root: str | Path, archive: str | Path | None
) -> dict[str, Any] | None:
    """The archive's record of a study where its dataset would be read from the archive
    (none under ``root``), else None: its measured.json (the measured cost, the
    dataset's commit, when it was archived) and ``stale``, the keys in which the study's
    config differs from the one archived with it (:func:`stale_keys`; empty: current).
    Raises :class:`JamshearError` for an unreadable record or archived config."""
    import yaml

    if archive is None or ran_here(cfg, root):
        return None
    mp = _measured_path(cfg, archive)
    if not mp.is_file():
        return None
    cp = Path(archive) / paths(cfg)["config"]
    try:
        doc = json.loads(mp.read_text(encoding="utf-8"))
        kept = yaml.safe_load(cp.read_text(encoding="utf-8"))
    except (OSError, ValueError, yaml.YAMLError) as exc:
        raise JamshearError(f"{mp.parent}: unreadable archive record ({exc})") from None
    if not isinstance(doc, dict) or not isinstance(kept, dict):
        raise JamshearError(f"{mp.parent}: not an archive record (JSON and YAML mappings)")
    return {**doc, "stale": stale_keys(cfg, kept)}


def study_file(
    cfg: Mapping[str, Any], kind: str, root: str | Path, archive: str | Path | None
) -> Path:
    """Where a study's output ``kind`` (a key of :func:`jamshear.pipeline.paths.paths`:
    dataset, phi_c, exponents) is read: under ``root`` where the study ran there, else
    its archived copy where the archive holds the study with the config it has now,
    else the (missing) path under ``root``. Decided per study, not per file: a study
    read from the archive takes every file from it, so a ``phi_c: base`` variant's
    archived phi_c table is not swapped for a live one of the base under ``root`` (a
    default run beside it)."""
    rel = paths(cfg)[kind]
    info = archived_info(cfg, root, archive)
    if info is None or info["stale"]:
        return Path(root) / rel
    assert archive is not None  # archived_info returns None without one
    return Path(archive) / rel


def _dataset_commit(path: Path) -> str:
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return str(ds.attrs.get("git_commit", "unknown"))


def archive_study(
    cfg: Mapping[str, Any],
    root: str | Path,
    archive: str | Path | None = None,
    measured: Mapping[str, Any] | None = None,
) -> list[Path]:
    """Copy one finished study's outputs (:func:`archived_files`) from ``root`` into
    ``archive`` (default: the repository's), each atomically, and write its
    measured.json: ``measured`` (the study's measured cost on ``root``,
    :func:`jamshear.pipeline.systematics.measured`, which the caller computes: this
    module stays below the studies that read it) and the dataset's commit. Raises
    :class:`JamshearError` naming the first missing output before anything is written."""
    from jamshear.provenance import atomic_path, provenance

    root = Path(root)
    archive = Path(archive) if archive is not None else default_archive()
    files = archived_files(cfg)
    missing = [f for f in files if not (root / f).is_file()]
    if missing:
        raise JamshearError(
            f"{root / missing[0]}: missing; archive a study once it has finished "
            "(snakemake --configfile <its config>)"
        )
    written = []
    for f in files:
        dest = archive / f
        with atomic_path(dest) as tmp:
            shutil.copyfile(root / f, tmp)
        written.append(dest)
    doc = {
        "study": cfg["systematics"]["name"],
        "source_commit": _dataset_commit(root / paths(cfg)["dataset"]),
        "measured": dict(measured) if measured is not None else None,
        "archived": provenance(),
    }
    mp = _measured_path(cfg, archive)
    with atomic_path(mp) as tmp:
        Path(tmp).write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    written.append(mp)
    return written


def load_sample(
    cfg: Mapping[str, Any], root: str | Path = ".", archive: str | Path | None = None
) -> Any:
    """The :class:`jamshear.analysis.systematics.Sample` of a finished study (its
    dataset and the phi_c table it used, both from ``root`` where the study ran there,
    else both from ``archive``: :func:`jamshear.pipeline.archive.study_file`, with its
    staleness check), None where either file is missing."""
    import xarray as xr

    from jamshear.analysis import read_phi_c_csv
    from jamshear.analysis.systematics import sample_from_dataset

    ds_path = study_file(cfg, "dataset", root, archive)
    pc_path = study_file(cfg, "phi_c", root, archive)
    if not (ds_path.is_file() and pc_path.is_file()):
        return None
    with xr.open_dataset(ds_path, engine="h5netcdf") as ds:
        ds.load()
        return sample_from_dataset(cfg["systematics"]["name"], ds, read_phi_c_csv(pc_path), cfg)
