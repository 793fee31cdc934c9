"""Study kinds: the one registry of the groups of variant configs.

A study is a variant config (a ``systematics`` block: a base config with some keys
changed) whose dataset, analysis and report go to ``results/<group>/<name>/``. Each
group is one kind of study, registered here once (:data:`KINDS`) with where its configs
live (``config/<group>/``), what the archive keeps of a finished study, the page its
table renders to and the summary the default report reads. Every reader finds a
group's configs through :func:`group_configs`, which checks that each config belongs to
the group it was found for.

* systematics -- the protocol axes of issue 17 (docs/systematics.md);
* beyond -- the studies beyond the paper of issue 19: other contact laws, the omega
  sweep of App. A (docs/beyond.md);
* paper-conditions -- issue 31's study at the paper's N and omega, one piece per sample
  and mu (docs/paper_conditions.md): its pieces are combined, not tabled one by one.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jamshear.errors import JamshearError
from jamshear.pipeline.paths import GROUPS, STUDY_SUMMARIES

__all__ = [
    "KINDS",
    "StudyKind",
    "config_dir",
    "group_configs",
    "group_of",
    "study_kind",
]


@dataclass(frozen=True)
class StudyKind:
    """One kind of study: its group name (``systematics.group``), its page, the outputs
    (keys of :func:`jamshear.pipeline.paths.paths`) that docs/archive keeps of a
    finished study, and the summary file the default report reads (None: none)."""

    group: str
    page: str
    archive_keys: tuple[str, ...]
    summary: str | None
    what: str


#: every kind of study, by group
KINDS: dict[str, StudyKind] = {
    k.group: k
    for k in (
        StudyKind(
            "systematics",
            "docs/systematics.md",
            ("dataset", "phi_c", "exponents", "config"),
            STUDY_SUMMARIES["systematics"],
            "one protocol axis changed against the baseline",
        ),
        StudyKind(
            "beyond",
            "docs/beyond.md",
            ("dataset", "phi_c", "exponents", "config"),
            STUDY_SUMMARIES["beyond"],
            "beyond the paper: other contact laws, App. A's omega sweep",
        ),
        StudyKind(
            "paper-conditions",
            "docs/paper_conditions.md",
            # a piece is one sample and one mu: its own exponents are not defined (they
            # need two mu and several samples), so the pieces keep their data only
            ("dataset", "phi_c", "config"),
            STUDY_SUMMARIES["paper-conditions"],
            "the paper's N and omega, one piece per sample and mu",
        ),
    )
}
assert set(KINDS) == set(GROUPS), "every group has one kind and one output folder"


def group_of(cfg: Mapping[str, Any]) -> str | None:
    """The group of a variant config (``systematics.group``, default systematics), None
    for a plain config."""
    sy = cfg.get("systematics")
    if not sy:
        return None
    return str(sy.get("group") or "systematics")


def study_kind(group: str) -> StudyKind:
    """The registered kind of ``group``, or one clear error naming the groups."""
    try:
        return KINDS[group]
    except KeyError:
        raise JamshearError(
            f"study group {group!r} is not registered: choose one of {', '.join(KINDS)}"
        ) from None


def config_dir(group: str, root: str | Path | None = None) -> Path:
    """Where a group's configs live: ``config/<group>/`` under the repository root (or
    ``root``)."""
    from jamshear.pipeline.repo import repo_root

    study_kind(group)
    return Path(root if root is not None else repo_root()) / "config" / group


def group_configs(
    group: str,
    configs: Sequence[str | Path] | None = None,
    root: str | Path | None = None,
    required: bool = True,
) -> list[tuple[Path, dict[str, Any]]]:
    """(path, loaded config) of a group's studies: ``configs`` where given, else every
    ``config/<group>/*.yaml``, in file-name order. Raises :class:`JamshearError` (one
    line, naming the file) for a config that is not a variant, one of another group,
    two studies of one name, or (``required``) an empty group."""
    from jamshear.pipeline.config import load_config

    files = (
        [Path(c) for c in configs] if configs else sorted(config_dir(group, root).glob("*.yaml"))
    )
    if not files and not required:
        return []
    if not files:
        raise JamshearError(f"no {group} study configs in {config_dir(group, root)}")
    out = []
    for f in files:
        cfg = load_config(f)
        got = group_of(cfg)
        if got is None:
            raise JamshearError(f"{f}: not a study config (no systematics block)")
        if got != group:
            raise JamshearError(f"{f}: a study of group {got!r}, not {group!r} (systematics.group)")
        out.append((f, cfg))
    names = [c["systematics"]["name"] for _, c in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise JamshearError(f"two {group} study configs named {dup[0]}")
    return out
