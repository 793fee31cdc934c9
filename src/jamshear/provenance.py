"""Provenance attributes and atomic file writes shared by every writer."""

from __future__ import annotations

import contextlib
import datetime as _dt
import os
import subprocess
import tempfile
from collections.abc import Iterator
from pathlib import Path

from jamshear import __version__


def git_commit() -> str:
    """The git commit of the source tree jamshear runs from, or 'unknown'."""
    env = os.environ.get("JAMSHEAR_GIT_COMMIT")
    if env:
        return env
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    commit = out.stdout.strip()
    return commit if out.returncode == 0 and commit else "unknown"


_COMMIT: str | None = None


def provenance() -> dict[str, str]:
    """Attributes every output file carries: package version, git commit, creation time."""
    global _COMMIT
    if _COMMIT is None:
        _COMMIT = git_commit()
    return {
        "jamshear_version": __version__,
        "git_commit": _COMMIT,
        "created_utc": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }


#: attributes that legitimately differ between two otherwise identical runs
VOLATILE_ATTRS = frozenset(
    {"created_utc", "git_commit", "jamshear_version", "wall_time_s", "startup_s"}
)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` on success.

    On any exception the temporary file is removed, so a failed writer leaves
    neither a partial output nor a stray temporary file.
    """
    dest = Path(path)
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp_path: Path | None = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=".tmp", dir=dest.parent)
        os.close(fd)
        tmp_path = Path(tmp)
        # mkstemp creates 0600; give the output the permissions a plain open() would
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp_path, 0o666 & ~umask)
        yield tmp_path
        os.replace(tmp_path, dest)
    except BaseException:
        if tmp_path is not None:
            with contextlib.suppress(FileNotFoundError):
                tmp_path.unlink()
        raise
