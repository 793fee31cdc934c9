"""The paper-conditions tails remade to steady state, piece by piece (docs/steady_tails.md).

Every run of a paper-conditions piece with x = gamma0 / gamma_c(curve) >= 3
(:data:`jamshear.analysis.steady.X_MIN`) is remade with
:data:`~jamshear.analysis.steady.CAP_PERIODS` periods: the same compression state (the
piece's own prepare and compression, rebuilt bit for bit from its config), the same
shear arguments, the protocol tag ``_p6m2``, so the existing ``shear`` rule makes it::

    snakemake --cores 2 $(jamshear steady targets config/paper-conditions/s1-mu0.1.yaml) \\
        --configfile config/paper-conditions/s1-mu0.1.yaml
    jamshear steady archive config/paper-conditions/s1-mu0.1.yaml

:func:`tail_runs` lists the runs (from the piece's archived dataset, with its 2-period
G); :func:`archive_piece` reads the remade runs' per-period moduli, checks that period 2
equals the archived G bit for bit (the engine is deterministic: a remade run that
differs is another run, and the study refuses it), and writes one JSON per piece to
docs/archive/results/paper-conditions/steady/ (the per-period moduli of every run, the
measured cost, the commit); :func:`load_rows` reads those back.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from jamshear.errors import JamshearError
from jamshear.naming import canon
from jamshear.pipeline.paths import PAPER_CONDITIONS, RunKey, paths, side_path

__all__ = [
    "STEADY_DIR",
    "STEADY_SCHEMA",
    "archive_piece",
    "load_rows",
    "tail_runs",
    "targets",
]

#: where the archive keeps the steady tails, one JSON per piece (relative to the archive)
STEADY_DIR = f"{PAPER_CONDITIONS}/steady"
#: schema and version of a piece's steady-tails JSON
STEADY_SCHEMA = ("jamshear.steady_tails", 1)


def _tag() -> str:
    from jamshear.analysis.steady import CAP_PERIODS
    from jamshear.pipeline.periods import Protocol, tag_of

    return tag_of(Protocol(CAP_PERIODS, 2))


def tail_runs(
    piece: Any, all_pieces: Sequence[Any], root: str | Path, archive: str | Path | None
) -> list[dict[str, Any]]:
    """The runs of ``piece`` (a :class:`jamshear.pipeline.paper_conditions.Piece`) with
    x >= X_MIN in the study's model-free collapse (x from its gamma_c per curve: the
    combined study's settings over ``all_pieces``), largest x first: ``seed, mu, phi,
    gamma0, omega, dphi, x, G_2`` (the archived 2-period G). Raises
    :class:`JamshearError` where the piece has not finished."""
    from jamshear.analysis.steady import X_MIN
    from jamshear.analysis.tails import collapse_rows
    from jamshear.pipeline.paper_conditions import combined_sample, scaling_settings

    if not piece.finished:
        raise JamshearError(f"{piece.name}: the piece has not finished ({piece.source})")
    sample = combined_sample([p for p in all_pieces if p.finished], root, archive)
    st = scaling_settings(all_pieces)
    runs = sample.runs
    out = []
    for r in collapse_rows(sample, st):
        if r["seed"] != piece.seed or canon(r["mu"]) != canon(piece.mu) or r["x"] < X_MIN:
            continue
        m = runs[
            (runs["seed"] == r["seed"])
            & (runs["mu"] == r["mu"])
            & (abs(runs["dphi"] - r["dphi"]) < 1e-12)
            & (runs["gamma0"] == r["gamma0"])
        ]
        if len(m) != 1:
            raise JamshearError(
                f"{piece.name}: {len(m)} runs at dphi {r['dphi']}, gamma0 {r['gamma0']}"
            )
        q = m.iloc[0]
        out.append({
            "seed": int(q["seed"]), "mu": float(q["mu"]), "phi": float(q["phi"]),
            "gamma0": float(q["gamma0"]), "omega": float(q["omega"]), "dphi": float(r["dphi"]),
            "x": float(r["x"]), "G_2": float(q["G_storage"]),
        })  # fmt: skip
    return sorted(out, key=lambda r: -r["x"])


def _key(r: Mapping[str, Any]) -> RunKey:
    return RunKey(
        int(r["seed"]), float(r["mu"]), float(r["phi"]), float(r["gamma0"]), float(r["omega"])
    )


def _path(cfg: Mapping[str, Any], r: Mapping[str, Any], kind: str) -> str:
    k = _key(r)
    return paths(cfg)[kind].format(
        seed=k.seed, mu=canon(k.mu), phi=canon(k.phi), gamma0=canon(k.gamma0),
        omega=canon(k.omega), proto=_tag(),
    )  # fmt: skip


def targets(cfg: Mapping[str, Any], rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """The moduli files of the remade runs (Snakemake targets of the ``shear`` rule)."""
    return [_path(cfg, r, "moduli") for r in rows]


def _core_s(cfg: Mapping[str, Any], r: Mapping[str, Any], root: Path) -> float | None:
    """The shear job's measured CPU seconds (its Snakemake benchmark, with the warm
    worker's child where it ran there: :func:`jamshear.pipeline.benchmarks.read_benchmark`;
    CPU, not wall, so that a paused or contended job is not overcounted), None without one."""
    from jamshear.pipeline.benchmarks import read_benchmark

    cost = read_benchmark(root / side_path("benchmarks", _path(cfg, r, "run")))
    return cost.cpu_s if cost is not None else None


def archive_piece(
    piece: Any, rows: Sequence[Mapping[str, Any]], root: str | Path, archive: str | Path,
    partial: bool = False,
) -> Path:  # fmt: skip
    """Check and archive the remade runs of ``piece``: one JSON with, per run, its key,
    x, the archived 2-period G, the rule's verdict
    (:func:`jamshear.analysis.steady.classify`) and every period's moduli. Raises
    :class:`JamshearError` (and writes nothing) where a run is missing (unless
    ``partial``: then the runs made so far, ``complete`` false and ``planned`` the
    piece's count, for a piece that a session could not finish), lacks periods, or its
    period 2 differs from the archive's G."""
    from jamshear.analysis.steady import CAP_PERIODS, classify
    from jamshear.provenance import atomic_path, provenance

    root = Path(root)
    runs: list[dict[str, Any]] = []
    core_s = 0.0
    for r in rows:
        mp = root / _path(piece.cfg, r, "moduli")
        if partial and not mp.is_file():
            continue
        try:
            doc = json.loads(mp.read_text(encoding="utf-8"))
            periods = [
                {k: float(v) if k != "period" else int(v) for k, v in p.items()}
                for p in doc["periods"]
            ]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise JamshearError(f"{mp}: missing or unreadable ({exc.__class__.__name__})") from None
        if len(periods) != CAP_PERIODS:
            raise JamshearError(f"{mp}: {len(periods)} periods, the study needs {CAP_PERIODS}")
        g2 = next(p["G_storage"] for p in periods if p["period"] == 2)
        if g2 != r["G_2"]:
            raise JamshearError(
                f"{mp}: period 2 G = {g2!r} differs from the archived {r['G_2']!r}: "
                "not the same run (another compression state, engine or argument)"
            )
        s = _core_s(piece.cfg, r, root)
        core_s += s or 0.0
        runs.append({**dict(r), "core_s": s, "rule": classify(periods),
                     "rule_G_loss": classify(periods, "G_loss"), "periods": periods})  # fmt: skip
    doc = {
        "schema": STEADY_SCHEMA[0],
        "schema_version": STEADY_SCHEMA[1],
        "piece": piece.name,
        "seed": piece.seed,
        "mu": piece.mu,
        "cap_periods": CAP_PERIODS,
        "planned": len(rows),
        "complete": len(runs) == len(rows),
        "period2_matches_archive": True,
        "core_h": round(core_s / 3600.0, 4),  # CPU hours of the shear jobs
        "runs": runs,
        **provenance(),
    }
    out = Path(archive) / STEADY_DIR / f"{piece.name}.json"
    with atomic_path(out) as tmp:
        tmp.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    return out


def load_rows(archive: str | Path) -> dict[str, dict[str, Any]]:
    """Every archived piece's steady-tails document, by piece name. Raises
    :class:`JamshearError` on a file that is not one."""
    out = {}
    d = Path(archive) / STEADY_DIR
    for f in sorted(d.glob("*.json")) if d.is_dir() else []:
        try:
            doc = json.loads(f.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise JamshearError(f"{f}: unreadable steady-tails file ({exc})") from None
        if not isinstance(doc, dict) or doc.get("schema") != STEADY_SCHEMA[0]:
            raise JamshearError(f"{f}: not a steady-tails file (schema {STEADY_SCHEMA[0]})")
        out[str(doc["piece"])] = doc
    return out
