"""A clean tree: no tracked build or install artefact, and no large file.

A file outside docs/archive larger than :data:`MAX_FILE` (the gallery's figures are
~160 kB) is an artefact that slipped in (a 13 MB wheel once sat at the root); an
archived study is a few small tables, each dataset within :data:`MAX_ARCHIVE_FILE` (the
largest, the omega sweep, is 1.4 MB) and the archive as a whole within
:data:`MAX_ARCHIVE` (3.7 MB now): the archive keeps what the pages are rebuilt from,
never states or runs.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
MAX_FILE = 512 * 1024
MAX_ARCHIVE_FILE = 2 * 1024 * 1024
MAX_ARCHIVE = 8 * 1024 * 1024
ARTEFACTS = (".whl", ".tar.gz", ".egg", ".so", ".pyc", ".h5.lock")


def tracked() -> list[Path]:
    try:
        out = subprocess.run(
            ["git", "-C", str(REPO), "ls-files", "-z"], capture_output=True, check=True
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [REPO / p for p in out.decode().split("\0") if p and (REPO / p).is_file()]


def test_no_build_or_install_artefact_is_tracked() -> None:
    bad = [p.relative_to(REPO) for p in tracked() if p.name.endswith(ARTEFACTS)]
    assert not bad, bad


def test_no_tracked_file_outside_the_archive_is_large() -> None:
    big = [
        (str(p.relative_to(REPO)), p.stat().st_size)
        for p in tracked()
        if not p.relative_to(REPO).as_posix().startswith("docs/archive/")
        and p.stat().st_size > MAX_FILE
    ]
    assert not big, big


def test_the_archive_keeps_small_tables_only() -> None:
    files = [p for p in tracked() if p.relative_to(REPO).as_posix().startswith("docs/archive/")]
    big = [(str(p.relative_to(REPO)), p.stat().st_size) for p in files
           if p.stat().st_size > MAX_ARCHIVE_FILE]  # fmt: skip
    assert not big, big
    assert sum(p.stat().st_size for p in files) <= MAX_ARCHIVE
    states = [p for p in files if p.suffix == ".h5"]  # runs and states are never archived
    assert not states, states
