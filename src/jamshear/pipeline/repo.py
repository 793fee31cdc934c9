"""Where the repository jamshear runs from keeps its files: the config schema, the
repository root (config/, docs/, workflow/ beside src/) and paths as docs write them.

The lowest module of the pipeline layer that knows the checkout: the config loader
reads the schema from here, the studies find their configs and archive from the root.
"""

from __future__ import annotations

import os
from pathlib import Path

from jamshear.errors import JamshearError

__all__ = ["SCHEMA_REL", "rel_path", "repo_root", "schema_path"]

#: the config schema, relative to the repository root
SCHEMA_REL = Path("workflow") / "schemas" / "config.schema.yaml"


def schema_path() -> Path:
    """Where the config schema lives: $JAMSHEAR_SCHEMA, else the source tree."""
    env = os.environ.get("JAMSHEAR_SCHEMA")
    if env:
        return Path(env)
    here = Path(__file__).resolve()
    for parent in here.parents:
        cand = parent / SCHEMA_REL
        if cand.is_file():
            return cand
    raise JamshearError(
        f"config schema {SCHEMA_REL} not found above {here.parent}; set JAMSHEAR_SCHEMA"
    )


def repo_root() -> Path:
    """The repository root (the folder above workflow/, where the schema is)."""
    return schema_path().resolve().parents[2]


def rel_path(path: str | os.PathLike[str]) -> str:
    """``path`` relative to the repository root where it lies inside it (as written in
    docs and tables), else as given."""
    try:
        return str(Path(path).resolve().relative_to(repo_root()))
    except ValueError:
        return str(path)
