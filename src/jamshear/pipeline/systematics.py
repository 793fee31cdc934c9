"""The systematics variants of issue 17 as pipeline runs: configs, costs, timing, driver.

Each simulation variant is one config in ``config/systematics/`` (a ``systematics``
block: its base config with one axis changed, docs/systematics.md); ``baseline.yaml`` is
the reference every other is compared with. A variant is an ordinary pipeline run::

    snakemake --cores 2 --configfile config/systematics/omega5e-4.yaml

whose dataset, analysis, figures and report go to ``results/systematics/<name>/`` while
its simulation files stay in the shared ``results/sim`` tree (Snakemake reuses every
prepare, compress, phi_c and shear output whose path the axis leaves alone).

* :func:`variant_configs` -- the shipped (or given) variant configs, loaded;
* :func:`cost_rows` / :func:`format_costs` -- each variant's cost-model estimate beyond
  its base's finished run, against its budget (``systematics.budget_h``);
* :func:`measured` -- the measured cost of a finished variant: the Snakemake benchmark
  wall times of the jobs it added, and the driver's wall clock where it ran it;
* :func:`build_summary` -- the summary (schema :data:`SUMMARY_SCHEMA`) the table and
  the report read. The driver that runs the variants is ``jamshear studies``
  (:mod:`jamshear.cli.studies`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from jamshear.errors import JamshearError
from jamshear.pipeline.archive import load_sample
from jamshear.pipeline.benchmarks import read_benchmark
from jamshear.pipeline.config import base_config, shares_sim_tree
from jamshear.pipeline.paths import SYSTEMATICS, output_root, paths, side_path
from jamshear.pipeline.repo import rel_path
from jamshear.pipeline.studies import group_configs

__all__ = [
    "AXIS_ORDER",
    "SUMMARY_SCHEMA",
    "SYSTEMATICS",
    "WALL_TIME_FILE",
    "budget_check",
    "build_summary",
    "cost_rows",
    "format_costs",
    "measured",
    "variant_configs",
]

#: schema and version of the summary :func:`build_summary` makes (results/systematics/
#: summary.json, results/studies/systematics.json; read by jamshear.report.systematics)
SUMMARY_SCHEMA = ("jamshear.systematics", 1)

#: the driver's wall clock of one variant, beside its outputs
WALL_TIME_FILE = "wall_time.json"
#: the order of the axes in the table (others after them, by name)
AXIS_ORDER = ("baseline", "N", "omega", "periods", "offsets", "history", "start")


def _order(cfg: Mapping[str, Any]) -> tuple[int, str]:
    sy = cfg["systematics"]
    ax = sy["axis"]
    return (AXIS_ORDER.index(ax) if ax in AXIS_ORDER else len(AXIS_ORDER), sy["name"])


def variant_configs(
    configs: Sequence[str | Path] | None = None,
) -> list[tuple[Path, dict[str, Any]]]:
    """(path, loaded config) of every variant: ``configs`` or ``config/systematics/*.yaml``
    (:func:`jamshear.pipeline.studies.group_configs`: each of group systematics), the
    baseline first, then by axis (:data:`AXIS_ORDER`) and name. Raises
    :class:`JamshearError` for a config that is not a systematics variant, two variants
    of one name, or not exactly one baseline (axis ``baseline``)."""
    out = group_configs("systematics", configs)
    base = [f for f, c in out if c["systematics"]["axis"] == "baseline"]
    if len(base) != 1:
        raise JamshearError(
            f"need exactly one baseline variant (systematics.axis: baseline), found {len(base)}"
        )
    return sorted(out, key=lambda fc: _order(fc[1]))


def cost_rows(
    variants: Sequence[tuple[Path, Mapping[str, Any]]],
    ns: float | None = None,
    cores: int = 2,
) -> list[dict[str, Any]]:
    """Per variant: its cost-model estimate beyond its base's finished run
    (:func:`jamshear.pipeline.cost.beyond_base`) as wall hours on ``cores`` with perfect
    packing, its budget and whether it fits."""
    from jamshear.pipeline.cost import beyond_base

    rows = []
    for path, cfg in variants:
        sy = cfg["systematics"]
        b = beyond_base(cfg, ns)
        wall = b["core_h"] / cores
        rows.append(
            {
                "name": sy["name"],
                "axis": sy["axis"],
                "label": sy["label"],
                "config": rel_path(path),
                "runs": b["runs"],
                "core_h": b["core_h"],
                "wall_h": wall,
                "base_phi_c_core_h": b["base_phi_c_core_h"],
                "budget_h": float(sy["budget_h"]),
                "within": wall <= float(sy["budget_h"]),
            }
        )
    return rows


def format_costs(rows: Sequence[Mapping[str, Any]], cores: int = 2) -> str:
    """The table of :func:`cost_rows`."""
    lines = [
        f"{'variant':<14}{'axis':<10}{'new runs':>9}{'core-h':>9}"
        f"{f'h on {cores}':>9}{'budget h':>10}  fits",
    ]
    for r in rows:
        lines.append(
            f"{r['name']:<14}{r['axis']:<10}{r['runs']:>9}{r['core_h']:>9.2f}"
            f"{r['wall_h']:>9.2f}{r['budget_h']:>10.1f}  {'yes' if r['within'] else 'NO'}"
        )
    lines.append(
        "beyond the base config's finished run (its outputs reused), perfect packing, relative "
        "runs unresolved (an upper bound); a variant with phi_c: base run first also runs the "
        "base's phi_c"
    )
    return "\n".join(lines)


def _own_outputs(cfg: Mapping[str, Any], root: Path) -> list[str]:
    """The outputs of the jobs a finished variant added to its base's run: its new run
    files (relative runs resolved with the phi_c table it used), initial states,
    compressions and bisections of its own, and its aggregate ... report."""
    from jamshear.pipeline.cost import added_states
    from jamshear.pipeline.sweep import phi_c_mus, phi_c_seeds, run_path

    base = base_config(cfg)
    assert base is not None
    p = paths(cfg)
    mine = {run_path(cfg, k) for k in _runs(cfg, root / p["phi_c"])}
    same = shares_sim_tree(cfg, base)
    if same:
        bp = root / paths(base)["phi_c"]
        mine -= {run_path(base, k) for k in _runs(base, bp)}
    out = sorted(mine)
    new_seeds, new_comps = added_states(cfg, base)
    out += [p["compress"].format(seed=seed, mu=_canon(mu)) for seed, mu in new_comps]
    out += [p["initial"].format(seed=s) for s in new_seeds]
    if cfg["systematics"]["phi_c"] == "own":
        out += [
            f"{p['bisect'].format(seed=s, mu=_canon(mu))}.h5"
            for mu in phi_c_mus(cfg)
            for s in phi_c_seeds(cfg)
        ]
        out += [p["dataset_scan"], p["phi_c"]]
    out += [p["dataset"], p["exponents"], p["report"], p["config"]]
    return out


def _runs(cfg: Mapping[str, Any], phi_c_csv: Path) -> list[Any]:
    """Every run of a config, the relative ones resolved with ``phi_c_csv`` where it
    exists (a missing phi_c skips its runs, silently: this only finds benchmarks)."""
    from jamshear.pipeline.sweep import fixed_runs, resolve_relative

    keys = list(fixed_runs(cfg))
    if phi_c_csv.is_file():
        keys += resolve_relative(cfg, phi_c_csv, on_missing="skip", warn=lambda _msg: None)
    return keys


def _canon(x: float) -> str:
    from jamshear.naming import canon

    return canon(x)


def measured(
    cfg: Mapping[str, Any],
    root: str | Path = ".",
    archive: str | Path | None = None,
    cores: int = 2,
) -> dict[str, Any] | None:
    """The measured cost of a finished variant, None where none of its jobs has a
    benchmark: ``{"core_h"`` (sum of the benchmark wall times of the jobs it added),
    ``"wall_h_packed"`` (that / ``cores``, perfect packing), ``"jobs"``, ``"wall_h"``
    (the driver's wall clock, or None)}. A variant read from ``archive``
    (:mod:`jamshear.pipeline.archive`) has the cost measured when it ran."""
    from jamshear.pipeline.archive import archived_info

    info = archived_info(cfg, root, archive)
    if info is not None and not info["stale"]:
        return info.get("measured")
    root = Path(root)
    total, n = 0.0, 0
    for out in _own_outputs(cfg, root):
        cost = read_benchmark(root / side_path("benchmarks", out))
        if cost is not None:
            total += cost.wall_s
            n += 1
    wall = None
    wt = root / output_root(cfg) / WALL_TIME_FILE
    if wt.is_file():
        try:
            wall = float(json.loads(wt.read_text(encoding="utf-8"))["wall_s"]) / 3600.0
        except (ValueError, KeyError, TypeError):
            wall = None
    if not n and wall is None:
        return None
    core_h = total / 3600.0
    return {"core_h": core_h, "wall_h_packed": core_h / cores, "jobs": n, "wall_h": wall}


def _settings(
    cfg: Mapping[str, Any], extra: Mapping[str, Any] | None = None, own_compare: bool = True
) -> dict[str, Any]:
    """The analysis settings of ``cfg``, restricted to its ``systematics.compare`` subset
    (unless ``own_compare`` is False), then updated with ``extra``."""
    from jamshear.analysis import analysis_settings

    st = analysis_settings(cfg)
    if own_compare:
        st.update(cfg["systematics"].get("compare") or {})
    st.update(extra or {})
    return st


def _paired(cfg: Mapping[str, Any], base: Mapping[str, Any]) -> bool:
    """``systematics.paired``, else whether the samples are the same (same N)."""
    p = cfg["systematics"].get("paired")
    return bool(p) if p is not None else cfg["system"]["N"] == base["system"]["N"]


def build_summary(
    variants: Sequence[tuple[Path, Mapping[str, Any]]],
    root: str | Path = ".",
    ns: float | None = None,
    cores: int = 2,
    archive: str | Path | None = None,
) -> dict[str, Any]:
    """The systematics summary (schema ``jamshear.systematics``): per variant its
    config, cost estimate, measured cost, status and -- once it and the baseline have
    run -- its exponents, the baseline's on the same subset and the shifts with their
    verdicts (:func:`jamshear.analysis.systematics.shift`); the analysis-only axes on the
    baseline; the additive extrapolation to the paper's conditions. A study that has not
    run under ``root`` is read from ``archive`` where it is kept there (its entry's
    ``archived``: the commit its dataset was made with)."""
    from jamshear.analysis.systematics import (
        ANALYSIS_AXES,
        ESTIMATES,
        PAPER,
        QUANTITIES,
        intervals,
        nest,
        shift,
    )
    from jamshear.analysis.uncertainty import LEVEL
    from jamshear.pipeline.archive import archived_info
    from jamshear.provenance import provenance

    rows = cost_rows(variants, ns, cores)
    base_path, base_cfg = next(
        (p, c) for p, c in variants if c["systematics"]["axis"] == "baseline"
    )
    B = load_sample(base_cfg, root, archive)
    st_base = _settings(base_cfg)
    out: dict[str, Any] = {
        "schema": SUMMARY_SCHEMA[0],
        "schema_version": SUMMARY_SCHEMA[1],
        **provenance(),
        "level": LEVEL,
        "paper": dict(PAPER),
        "ns_per_particle_step": ns if ns is not None else base_cfg["cost"]["ns_per_particle_step"],
        "cores": cores,  # the estimates' and the packed measured hours' core count
        "baseline": {"name": base_cfg["systematics"]["name"], "config": rel_path(base_path)},
        "variants": [],
        "analysis_axes": [],
    }
    if B is not None:
        ex = intervals(B, st_base)
        out["baseline"]["exponents"] = nest(ex)
        out["baseline"]["seeds"] = B.seeds
    for (path, cfg), row in zip(variants, rows, strict=True):
        sy = cfg["systematics"]
        ent: dict[str, Any] = {
            "name": sy["name"],
            "axis": sy["axis"],
            "label": sy["label"],
            "kind": "simulation",
            "config": rel_path(path),
            "description": " ".join(str(sy.get("description", "")).split()),
            "paper": sy["paper"] if sy["paper"] is None else bool(sy["paper"]),
            "paired": _paired(cfg, base_cfg),
            "compare": dict(sy.get("compare") or {}),
            "cost": row,
            "measured": measured(cfg, root, archive, cores),
        }
        info = archived_info(cfg, root, archive)
        if info is not None:
            ent["archived"] = {"source_commit": info.get("source_commit"), "stale": info["stale"]}
        if sy["axis"] == "baseline":
            ent["status"] = "done" if B is not None else "not yet run"
            out["variants"].append(ent)
            continue
        V = load_sample(cfg, root, archive)
        if V is None or B is None:
            ent["status"] = "not yet run" if V is None else "baseline not yet run"
        else:
            res = shift(V, B, _settings(cfg), _settings(base_cfg, sy.get("compare")), ent["paired"])
            ent.update(res, status="done")
            if sy.get("compare"):
                # the shift is on the common subset; the variant's whole set (e.g. the
                # paper's N with the paper's offsets) is a result of its own
                ent["exponents_full"] = nest(intervals(V, _settings(cfg, own_compare=False)))
        out["variants"].append(ent)
    for ax in ANALYSIS_AXES:
        ent = {
            "name": ax.name,
            "axis": ax.axis,
            "label": ax.label,
            "kind": "analysis",
            "description": ax.description,
            "paper": ax.paper,
            "paired": True,
            "settings": dict(ax.settings),
        }
        if B is not None:
            ent.update(shift(B, B, {**st_base, **ax.settings}, st_base, True), status="done")
        else:
            ent["status"] = "baseline not yet run"
        out["analysis_axes"].append(ent)
    out["extrapolation"] = _extrapolate(out, ESTIMATES, QUANTITIES)
    return out


def _extrapolate(
    summary: Mapping[str, Any], estimates: Sequence[str], quantities: Sequence[str]
) -> dict[str, Any]:
    """The baseline plus the shift of each axis at the paper's setting (``paper: true``;
    the first such variant of an axis), intervals combined in quadrature on each side."""
    base = (summary.get("baseline") or {}).get("exponents")
    chosen: dict[str, Mapping[str, Any]] = {}
    waiting: dict[str, str] = {}
    for e in [*summary["variants"], *summary["analysis_axes"]]:
        if not e.get("paper") or e["axis"] in chosen:
            continue
        if e.get("shift"):
            chosen[e["axis"]] = e
        else:
            waiting.setdefault(e["axis"], str(e.get("label") or e["name"]))
    out: dict[str, Any] = {
        "axes": [str(e.get("label") or e["name"]) for e in chosen.values()],
        "missing": [lab for ax, lab in waiting.items() if ax not in chosen],
    }
    if not base or not chosen:
        return out
    for est in estimates:
        out[est] = {}
        for q in quantities:
            b = base[est][q]
            if b.get("value") is None or b.get("low") is None:
                out[est][q] = {"value": None, "low": None, "high": None}
                continue
            v, lo2, hi2 = (
                float(b["value"]),
                (b["value"] - b["low"]) ** 2,
                (b["high"] - b["value"]) ** 2,
            )
            ok = True
            for e in chosen.values():
                s = e["shift"][est][q]
                if s.get("value") is None or s.get("low") is None:
                    ok = False
                    break
                v += s["value"]
                lo2 += (s["value"] - s["low"]) ** 2
                hi2 += (s["high"] - s["value"]) ** 2
            out[est][q] = (
                {"value": v, "low": v - math.sqrt(lo2), "high": v + math.sqrt(hi2)}
                if ok
                else {"value": None, "low": None, "high": None}
            )
    return out


def budget_check(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """The variants whose estimate exceeds their budget (empty: all fit)."""
    return [
        f"{r['name']}: {r['wall_h']:.2f} h > {r['budget_h']:.1f} h"
        for r in rows
        if not (math.isfinite(r["wall_h"]) and r["within"])
    ]
