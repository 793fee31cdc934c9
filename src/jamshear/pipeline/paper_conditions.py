"""Issue 31's study at the paper's own conditions, in pieces (docs/paper_conditions.md).

The study (N = 4000, omega = 1e-4 on every block of the Eq. 17 set, the paper's Fig. 5
offsets, at least 3 samples, mu = 0.01 and 0.1) costs ~28 core-hours: longer than a
laptop stays on. It is split into pieces, one per sample and mu
(``config/paper-conditions/s<seed>-mu<mu>.yaml``, each its own prepare, compression,
phi_c and runs, 4.5-5 core-hours), each run as an ordinary pipeline target::

    snakemake --cores 2 results/paper-conditions/s1-mu0.01/dataset.nc \\
        --configfile config/paper-conditions/s1-mu0.01.yaml

A finished piece is archived (``jamshear archive CONFIG``: its dataset, phi_c table and
resolved config in docs/archive/), so that a lost working directory costs at most the
piece that was running. :func:`pieces` says where each piece is read from (live under
the results root, else the archive, per piece and with the archive's staleness check),
:func:`combined_sample` joins the finished ones into one sample of several seeds and
both mu, which :mod:`jamshear.report.paper_conditions` analyses.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jamshear.errors import JamshearError
from jamshear.naming import canon
from jamshear.pipeline.archive import archived_info, load_sample, ran_here
from jamshear.pipeline.studies import group_configs

__all__ = ["GROUP", "Piece", "combined_sample", "pieces", "scaling_settings"]

#: the study group of the pieces
GROUP = "paper-conditions"
#: where a piece is read from
LIVE, ARCHIVED, STALE, MISSING = "live", "archived", "stale archive", "not run"


@dataclass
class Piece:
    """One piece: its config, its sample and mu, and where its outputs are read from
    (``source``: live, archived, stale archive, not run; ``detail``: the archived
    dataset's commit, or the config keys that changed since it was archived)."""

    path: Path
    cfg: dict[str, Any]
    seed: int
    mu: float
    source: str
    detail: str = ""

    @property
    def name(self) -> str:
        return str(self.cfg["systematics"]["name"])

    @property
    def finished(self) -> bool:
        return self.source in (LIVE, ARCHIVED)


def _sample_and_mu(path: Path, cfg: Mapping[str, Any]) -> tuple[int, float]:
    seeds = [int(s) for s in cfg["seeds"]]
    mus = [float(m) for m in (cfg.get("select") or {}).get("mu") or []]
    if len(seeds) != 1 or len(mus) != 1:
        raise JamshearError(
            f"{path}: a paper-conditions piece has one sample and one mu "
            f"(seeds: {seeds}, select.mu: {mus})"
        )
    return seeds[0], mus[0]


def pieces(
    root: str | Path = ".",
    archive: str | Path | None = None,
    configs: Sequence[str | Path] | None = None,
) -> list[Piece]:
    """Every piece (``configs`` or config/paper-conditions/*.yaml), by sample and mu,
    with where it is read from: live where it ran under ``root``
    (:func:`jamshear.pipeline.archive.ran_here`), else archived where ``archive`` holds
    it with its current config, else a stale archive or not run. Raises
    :class:`JamshearError` for a config that is not a one-sample, one-mu piece, or two
    pieces of one (sample, mu)."""
    out = []
    for path, cfg in group_configs(GROUP, configs):
        seed, mu = _sample_and_mu(path, cfg)
        if ran_here(cfg, root):
            out.append(Piece(path, cfg, seed, mu, LIVE))
            continue
        info = archived_info(cfg, root, archive)
        if info is None:
            out.append(Piece(path, cfg, seed, mu, MISSING))
        elif info["stale"]:
            out.append(Piece(path, cfg, seed, mu, STALE, ", ".join(info["stale"])))
        else:
            commit = str(info.get("source_commit") or "unknown")[:12]
            out.append(Piece(path, cfg, seed, mu, ARCHIVED, f"commit {commit}"))
    keys = [(p.seed, canon(p.mu)) for p in out]
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise JamshearError(f"two paper-conditions pieces of sample {dup[0][0]}, mu {dup[0][1]}")
    return sorted(out, key=lambda p: (p.seed, p.mu))


def scaling_settings(all_pieces: Sequence[Piece]) -> dict[str, Any]:
    """The analysis settings of the combined study: those of the pieces (one config
    apart from its sample and mu), the Eq. 17 fits on every mu the pieces cover."""
    from jamshear.analysis import analysis_settings

    if not all_pieces:
        raise JamshearError("no paper-conditions pieces")
    st = analysis_settings(all_pieces[0].cfg)
    st["scaling_mu"] = sorted({p.mu for p in all_pieces})
    return st


def combined_sample(
    all_pieces: Sequence[Piece], root: str | Path = ".", archive: str | Path | None = None
) -> Any:
    """The finished pieces joined into one :class:`jamshear.analysis.systematics.Sample`
    (their runs frames and phi_c tables: each piece is its own sample and mu, so no row
    appears twice), None where no piece has finished."""
    import pandas as pd

    from jamshear.analysis.systematics import Sample

    parts = []
    for p in all_pieces:
        if not p.finished:
            continue
        s = load_sample(p.cfg, root, archive)
        if s is None:
            raise JamshearError(f"{p.name}: its dataset or phi_c table is missing ({p.source})")
        parts.append(s)
    if not parts:
        return None
    runs = pd.concat([s.runs for s in parts], ignore_index=True)
    pcs = [s.pc for s in parts if s.pc is not None]
    pc = pd.concat(pcs, ignore_index=True).drop_duplicates() if pcs else None
    n = {s.n for s in parts}
    return Sample(GROUP, runs, pc, n.pop() if len(n) == 1 else None)
