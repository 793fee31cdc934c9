"""Run expansion of a validated pipeline configuration: run keys, grids and file paths.

What the Snakefile (``workflow/rules/common.smk``), the CLI and the tests share; it
imports nothing from Snakemake. The config is read and checked by
:func:`jamshear.pipeline.config.load_config`; the cost of the runs is
:mod:`jamshear.pipeline.cost`.

* :class:`RunKey` (absolute: seed, mu, phi, gamma0, omega) and :class:`RelativeKey`
  (seed, mu, phi_offset, gamma0, omega) -- one shear run each.
* :func:`compression_spec`, :func:`saved_phis`, :func:`scan_phis` -- the phi grids the
  config declares (saved compression states, phi_c scan windows); :func:`fine_window`,
  :func:`fine_step` -- the fine compression and fine scan step (App. D's 1e-4).
* :func:`scan_runs`, :func:`absolute_runs`, :func:`relative_runs`,
  :func:`resolve_relative` (given phi_c.csv), :func:`fixed_runs`, :func:`all_runs`,
  :func:`loop_runs`, :func:`compressions`, :func:`prepare_seeds`.
* :func:`paths` / :func:`run_path` -- the file layout under ``results/`` (defined in
  :mod:`jamshear.pipeline.paths`, importable from here).

All floats of run keys are canonical (:func:`jamshear.naming.canon_float`) so that keys
from different figures deduplicate exactly and map one-to-one onto file names.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Iterable, Iterator, Mapping
from typing import Any, NamedTuple, NoReturn

from jamshear.errors import JamshearError
from jamshear.naming import REL_TOL, canon, close
from jamshear.naming import canon_float as cf
from jamshear.pipeline.paths import (  # the file layout, re-exported for the rules
    BEYOND_SUMMARY,
    RESULTS,
    SYSTEMATICS_SUMMARY,
    RunKey,
    compress_path,
    initial_path,
    paths,
    phi_c_shared,
    run_path,
    system_tag,
)

__all__ = [
    "BEYOND_SUMMARY",
    "FIGURES",
    "RESULTS",
    "SYSTEMATICS_SUMMARY",
    "RelativeKey",
    "compress_path",
    "initial_path",
    "system_tag",
    "RunKey",
    "absolute_runs",
    "all_runs",
    "bad_config",
    "compression_spec",
    "compressions",
    "figure_blocks",
    "fine_step",
    "fine_window",
    "fixed_runs",
    "grid",
    "in_x_window",
    "is_saved",
    "loop_runs",
    "snap_tolerance",
    "paths",
    "phi_c_mus",
    "phi_c_seeds",
    "phi_c_shared",
    "phi_c_table",
    "prepare_seeds",
    "relative_runs",
    "resolve_relative",
    "run_path",
    "saved_desc",
    "saved_phis",
    "scan_phis",
    "scan_runs",
    "selected_figures",
    "snap_phi",
    "window_where",
]

#: the figure keys of the configuration, one Snakemake rule / target each: the paper's
#: Figs. 1-17 and Fig. 18 beyond it (App. A's open question, |G*| against omega)
FIGURES: tuple[str, ...] = tuple(f"fig{k:02d}" for k in range(1, 19))


class RelativeKey(NamedTuple):
    """One shear run at phi = phi_c(mu, seed) + phi_offset (resolved after phi_c)."""

    seed: int
    mu: float
    phi_offset: float
    gamma0: float
    omega: float


def bad_config(where: str, problem: str) -> NoReturn:
    """Raise the one-line config error ``config error: <key path>: <problem>``."""
    raise JamshearError(f"config error: {where}: {problem}")


def grid(start: float, stop: float, step: float, where: str) -> list[float]:
    """The canonical phis start, start + step, ..., stop; a config error at ``where``
    if stop < start or (stop - start) / step is not an integer."""
    if stop < start - REL_TOL * abs(start):
        bad_config(where, f"stop {stop} < start {start}")
    n = (stop - start) / step
    k = round(n)
    if abs(n - k) > 1e-6:
        bad_config(where, f"(stop - start) / step = {n:.6g} is not an integer")
    return [cf(start + i * step) for i in range(k + 1)]


# ----------------------------------------------------------------------------- grids


def _override(entries: Iterable[Mapping[str, Any]], mu: float) -> Mapping[str, Any] | None:
    for ent in entries:
        if any(close(cf(mu), cf(m)) for m in ent["mu"]):
            return ent
    return None


def compression_spec(cfg: Mapping[str, Any], mu: float) -> dict[str, Any]:
    """The saved set of the (seed, mu) compression.

    Returns ``{"save_range": (start, stop, step) or None, "save_phi": [...],
    "phi_stop": largest saved phi}``; per-mu ``compression.overrides`` replace the
    default set. The set depends only on the config's compression block and mu, never
    on the runs, so sweep changes inside it do not touch compressions.
    """
    comp = cfg["compression"]
    ent: Mapping[str, Any] = _override(comp["overrides"], mu) or comp
    rng = ent.get("save_range")
    save_range = (cf(rng["start"]), cf(rng["stop"]), cf(rng["step"])) if rng else None
    save_phi = sorted(cf(p) for p in ent.get("save_phi", []))
    phis = saved_phis(cfg, mu)
    return {
        "save_range": save_range,
        "save_phi": save_phi,
        "phi_stop": max(phis),
        "fine": fine_window(cfg, mu),
    }


def fine_window(cfg: Mapping[str, Any], mu: float) -> tuple[float, float, float] | None:
    """(start, stop, step) of the fine compression of ``mu`` (``compression.fine``), or None.

    The window is the mu's phi_c scan window; only mu that need phi_c (before
    ``select``, so that selecting does not change a compression) get one.
    """
    fine = cfg["compression"].get("fine")
    if not fine or not any(close(cf(mu), m) for m in _phi_c_mus_unselected(cfg)):
        return None
    w = _window(cfg, mu)
    return (cf(w["start"]), cf(w["stop"]), cf(fine["dphi"]))


def fine_step(cfg: Mapping[str, Any]) -> float:
    """The step of the fine phi_c scan: ``compression.fine.dphi``, else ``compression.dphi``."""
    fine = cfg["compression"].get("fine")
    return cf(fine["dphi"] if fine else cfg["compression"]["dphi"])


def _phi_c_mus_unselected(cfg: Mapping[str, Any]) -> list[float]:
    return phi_c_mus({**cfg, "select": {}})


def saved_phis(cfg: Mapping[str, Any], mu: float) -> list[float]:
    """Sorted canonical phis saved by the (seed, mu) compression."""
    comp = cfg["compression"]
    ent: Mapping[str, Any] = _override(comp["overrides"], mu) or comp
    out = set(cf(p) for p in ent.get("save_phi", []))
    rng = ent.get("save_range")
    if rng:
        out.update(grid(rng["start"], rng["stop"], rng["step"], "compression.save_range"))
    fw = fine_window(cfg, mu)
    if fw:
        out.update(grid(fw[0], fw[1], fw[2], "compression.fine (over the phi_c scan window)"))
    if not out:
        bad_config("compression", f"no saved states for mu={canon(mu)}")
    return sorted(out)


def saved_desc(cfg: Mapping[str, Any], mu: float) -> str:
    spec = compression_spec(cfg, mu)
    parts = []
    if spec["save_range"]:
        parts.append("save_range " + ":".join(canon(x) for x in spec["save_range"]))
    if spec["save_phi"]:
        parts.append("save_phi [" + ", ".join(canon(x) for x in spec["save_phi"]) + "]")
    if spec["fine"]:
        parts.append("fine " + ":".join(canon(x) for x in spec["fine"]))
    return "; ".join(parts)


def is_saved(saved: list[float], phi: float) -> bool:
    return any(abs(p - phi) <= 1e-9 for p in saved)


def _window(cfg: Mapping[str, Any], mu: float) -> Mapping[str, Any]:
    pc = cfg["phi_c"]
    return _override(pc["windows"], mu) or pc["scan"]


def window_where(cfg: Mapping[str, Any], mu: float) -> str:
    pc = cfg["phi_c"]
    for i, w in enumerate(pc["windows"]):
        if _override([w], mu) is not None:
            return f"phi_c.windows[{i}]"
    return "phi_c.scan"


def scan_phis(cfg: Mapping[str, Any], mu: float) -> list[float]:
    """The phi grid of the phi_c scan at ``mu`` (``phi_c.windows`` or ``phi_c.scan``)."""
    w = _window(cfg, mu)
    return grid(w["start"], w["stop"], w["step"], window_where(cfg, mu))


# ----------------------------------------------------------------------------- sweep


def selected_figures(cfg: Mapping[str, Any]) -> list[str]:
    """The figures the pipeline builds (``select.figures`` or all of :data:`FIGURES`)."""
    sel = cfg.get("select", {}).get("figures")
    return [f for f in FIGURES if not sel or f in sel]


def _mu_selected(cfg: Mapping[str, Any], mu: float) -> bool:
    sel = cfg.get("select", {}).get("mu")
    return not sel or any(cf(mu) == cf(m) for m in sel)


def _seed_selected(cfg: Mapping[str, Any], seed: int) -> bool:
    sel = cfg.get("select", {}).get("seeds")
    return not sel or seed in sel


def figure_blocks(cfg: Mapping[str, Any]) -> Iterator[tuple[str, int, Mapping[str, Any]]]:
    """(figure, index, run block) of every selected figure."""
    for f in selected_figures(cfg):
        for i, block in enumerate(cfg["figures"][f]["runs"]):
            yield f, i, block


def phi_c_seeds(cfg: Mapping[str, Any]) -> list[int]:
    """Seeds of the phi_c scan (``phi_c.seeds`` or all ``seeds``), after ``select``."""
    seeds = cfg["phi_c"]["seeds"] or cfg["seeds"]
    return [s for s in seeds if _seed_selected(cfg, s)]


def phi_c_mus(cfg: Mapping[str, Any]) -> list[float]:
    """Every mu that needs phi_c: phi_c.mu, the figures' phi_c_mu, phi_offset blocks."""
    out = set(cf(m) for m in cfg["phi_c"]["mu"])
    for f in selected_figures(cfg):
        out.update(cf(m) for m in cfg["figures"][f].get("phi_c_mu", []))
    for _, _, block in figure_blocks(cfg):
        if "phi_offset" in block:
            out.update(cf(m) for m in block["mu"])
    return sorted(m for m in out if _mu_selected(cfg, m))


def _omegas(cfg: Mapping[str, Any], block: Mapping[str, Any]) -> list[float]:
    return [cf(w) for w in block.get("omega", [cfg["shear"]["omega"]])]


def _block_seeds(cfg: Mapping[str, Any], block: Mapping[str, Any]) -> list[int]:
    return [s for s in block.get("seeds", cfg["figure_seeds"]) if _seed_selected(cfg, s)]


def _dedup_sorted(keys: Iterable[RunKey]) -> list[RunKey]:
    return sorted(set(keys), key=RunKey.sort_key)


def scan_omega(cfg: Mapping[str, Any]) -> float:
    w = cfg["phi_c"]["omega"]
    return cf(w if w is not None else cfg["shear"]["omega"])


def scan_runs(cfg: Mapping[str, Any]) -> list[RunKey]:
    """The phi_c scan: gamma0 = phi_c.gamma0 at every scan phi, seed and phi_c mu.

    None for a systematics variant with ``systematics.phi_c: base``: its phi_c is its
    base config's (the base's scan, reused), not a scan of its own.
    """
    if phi_c_shared(cfg):
        return []
    g0 = cf(cfg["phi_c"]["gamma0"])
    w = scan_omega(cfg)
    keys = [
        RunKey(s, mu, phi, g0, w)
        for mu in phi_c_mus(cfg)
        for s in phi_c_seeds(cfg)
        for phi in scan_phis(cfg, mu)
    ]
    return _dedup_sorted(keys)


def absolute_runs(cfg: Mapping[str, Any], figure: str | None = None) -> list[RunKey]:
    """Runs of the figures' blocks with absolute phi (all selected figures or one)."""
    keys = []
    for f, _, block in figure_blocks(cfg):
        if "phi" not in block or (figure is not None and f != figure):
            continue
        for mu in block["mu"]:
            if not _mu_selected(cfg, mu):
                continue
            for s in _block_seeds(cfg, block):
                for phi in block["phi"]:
                    for g0 in block["gamma0"]:
                        if not in_x_window(block, mu, None, g0):
                            continue
                        for w in _omegas(cfg, block):
                            keys.append(RunKey(s, cf(mu), cf(phi), cf(g0), w))
    return _dedup_sorted(keys)


def relative_runs(cfg: Mapping[str, Any], figure: str | None = None) -> list[RelativeKey]:
    """Runs of the blocks with phi_offset, unresolved (distinct keys, sorted)."""
    keys = set()
    for f, _, block in figure_blocks(cfg):
        if "phi_offset" not in block or (figure is not None and f != figure):
            continue
        for mu in block["mu"]:
            if not _mu_selected(cfg, mu):
                continue
            for s in _block_seeds(cfg, block):
                for off in block["phi_offset"]:
                    for g0 in block["gamma0"]:
                        if not in_x_window(block, mu, off, g0):
                            continue
                        for w in _omegas(cfg, block):
                            keys.add(RelativeKey(s, cf(mu), cf(off), cf(g0), w))
    return sorted(keys, key=lambda k: (k.mu, k.phi_offset, k.gamma0, k.omega, k.seed))


def in_x_window(block: Mapping[str, Any], mu: float, offset: float | None, gamma0: float) -> bool:
    """Whether a run lies in the block's ``x_window`` (true without one): x = gamma0 /
    (mu^b1 offset^b2) in [min, max] (relative slack 1e-9); a block with absolute phi
    (``offset`` None) has b2 = 0, x = gamma0 / mu^b1 (a window that follows gamma_c ~ mu)."""
    win = block.get("x_window")
    if not win:
        return True
    if mu <= 0:
        return False
    scale = mu ** win.get("b1", 1.0)
    if offset is not None:
        scale *= offset ** win.get("b2", 1.0)
    x = gamma0 / scale
    return win["min"] * (1 - 1e-9) <= x <= win["max"] * (1 + 1e-9)


def loop_runs(cfg: Mapping[str, Any]) -> list[RunKey]:
    """Runs whose stress-strain loop goes into results/loops.nc (figures with loops: true).

    Only absolute blocks contribute (Figs. 2 and 15 are at phi = 0.87).
    """
    keys = []
    for f in selected_figures(cfg):
        if cfg["figures"][f].get("loops"):
            keys.extend(absolute_runs(cfg, figure=f))
    return _dedup_sorted(keys)


def fixed_runs(cfg: Mapping[str, Any]) -> list[RunKey]:
    """Runs known before the phi_c checkpoint: the scan and the absolute runs."""
    return _dedup_sorted(scan_runs(cfg) + absolute_runs(cfg))


def phi_c_table(source: Any) -> dict[tuple[float, int], float]:
    """phi_c per (mu, seed) from phi_c.csv (a path, read with
    :func:`jamshear.analysis.read_phi_c_csv`, or its DataFrame); the per-mu "mean" rows
    are left out and a NaN / empty phi_c stays NaN."""
    if isinstance(source, (str, os.PathLike)):
        from jamshear.analysis import read_phi_c_csv

        source = read_phi_c_csv(source)
    rows = zip(source["mu"], source["seed"], source["phi_c"], strict=True)
    return {(cf(mu), int(s)): float(pc) for mu, s, pc in rows if str(s).strip().isdigit()}


def snap_phi(cfg: Mapping[str, Any], mu: float, phi_c: float, offset: float) -> float:
    """phi_c + offset snapped to a saved compression state of ``mu``.

    The nearest saved phi; if that is not above phi_c (offset below half the grid
    step) the first saved phi above phi_c. Raises :class:`JamshearError` if no saved
    phi lies above phi_c.
    """
    saved = saved_phis(cfg, mu)
    target = phi_c + offset
    best = min(saved, key=lambda p: (abs(p - target), p))
    if best <= phi_c + 1e-12:
        above = [p for p in saved if p > phi_c + 1e-12]
        if not above:
            raise JamshearError(
                f"phi_c + {canon(offset)} = {canon(target)}: no saved compression state above "
                f"phi_c = {canon(phi_c)} for mu={canon(mu)} ({saved_desc(cfg, mu)})"
            )
        best = above[0]
    if target > max(saved) + 0.5 * _grid_step(saved):
        raise JamshearError(
            f"phi_c + {canon(offset)} = {canon(target)} lies beyond the last saved state "
            f"{canon(max(saved))} for mu={canon(mu)} ({saved_desc(cfg, mu)})"
        )
    return best


def snap_tolerance(cfg: Mapping[str, Any], mu: float) -> float:
    """The largest distance :func:`snap_phi` puts between phi_c + offset and the run's phi.

    Half the widest gap between the saved states of ``mu`` (5e-4 on a 1e-3 grid): a run
    of a phi_offset block lies within this of its nominal offset, which is how the
    figures and the report find it again (0 with fewer than two saved states).
    """
    saved = saved_phis(cfg, mu)
    return 0.5 * max((b - a for a, b in zip(saved, saved[1:], strict=False)), default=0.0)


def _grid_step(saved: list[float]) -> float:
    if len(saved) < 2:
        return 0.0
    return min(b - a for a, b in zip(saved, saved[1:], strict=False))


def resolve_relative(
    cfg: Mapping[str, Any],
    phi_c: Mapping[tuple[float, int], float] | Any,
    on_missing: str | None = None,
    warn: Any = None,
) -> list[RunKey]:
    """Absolute run keys of the phi_offset blocks, given the phi_c table.

    ``phi_c``: a mapping (mu, seed) -> phi_c (:func:`phi_c_table`) or phi_c.csv (a path
    or its DataFrame). A missing or NaN phi_c is an error (``phi_c.on_missing: error``)
    or skipped with a warning printed to stderr (``skip``).
    """
    table = phi_c if isinstance(phi_c, Mapping) else phi_c_table(phi_c)
    mode = on_missing or cfg["phi_c"]["on_missing"]
    warn = warn or (lambda msg: print(f"jamshear: warning: {msg}", file=sys.stderr))
    keys = []
    missing: set[tuple[float, int]] = set()
    for k in relative_runs(cfg):
        pc = table.get((k.mu, k.seed), math.nan)
        if not math.isfinite(pc):
            if mode == "error":
                raise JamshearError(
                    f"phi_c(mu={canon(k.mu)}, seed={k.seed}) is missing or NaN in the phi_c table: "
                    f"the scan ({window_where(cfg, k.mu)}) never jammed; widen it or set "
                    "phi_c.on_missing: skip"
                )
            missing.add((k.mu, k.seed))
            continue
        keys.append(RunKey(k.seed, k.mu, snap_phi(cfg, k.mu, pc, k.phi_offset), k.gamma0, k.omega))
    for mu, seed in sorted(missing):
        warn(f"phi_c(mu={canon(mu)}, seed={seed}) not found: its phi_offset runs are skipped")
    return _dedup_sorted(keys)


def all_runs(cfg: Mapping[str, Any], phi_c: Any = None) -> list[RunKey]:
    """Every run: :func:`fixed_runs` plus, given a phi_c table, the resolved relative runs."""
    keys = fixed_runs(cfg)
    if phi_c is not None:
        keys = keys + resolve_relative(cfg, phi_c)
    return _dedup_sorted(keys)


def compressions(cfg: Mapping[str, Any]) -> list[tuple[int, float]]:
    """(seed, mu) of every compression (known before the checkpoint)."""
    pairs = {(k.seed, k.mu) for k in fixed_runs(cfg)}
    pairs.update((k.seed, k.mu) for k in relative_runs(cfg))
    return sorted(pairs)


def prepare_seeds(cfg: Mapping[str, Any]) -> list[int]:
    """Seeds of the initial states needed."""
    return sorted({s for s, _ in compressions(cfg)})
