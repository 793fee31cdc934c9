"""Expand a pipeline configuration into jobs: run keys, file paths, job counts and cost.

This module is what the Snakefile (``workflow/rules/common.smk``), the tests and the
CLI share; it imports nothing from Snakemake. The configuration layout is documented
in ``workflow/schemas/config.schema.yaml`` and ``docs/pipeline.md``.

* :func:`load_config` -- read + validate a config (schema, defaults, cross checks);
  every problem is one line ``config error: <key path>: <problem>``.
* :class:`RunKey` (absolute: seed, mu, phi, gamma0, omega) and :class:`RelativeKey`
  (seed, mu, phi_offset, gamma0, omega) -- one shear run each.
* :func:`scan_runs`, :func:`absolute_runs`, :func:`relative_runs`,
  :func:`resolve_relative` (given a phi_c table), :func:`fixed_runs`,
  :func:`all_runs`, :func:`loop_runs`, :func:`compressions`, :func:`prepare_seeds`.
* :func:`paths` / :func:`run_path` ... -- the file layout under ``results/``.
* :func:`job_counts`, :func:`cost` (particle-steps per rule), :func:`estimate`
  (core-hours per rule); ``python -m jamshear.pipeline.sweep CONFIG`` prints them.

All floats of run keys are canonical (``float(canon(x))``) so that keys from
different figures deduplicate exactly and map one-to-one onto file names.
"""

from __future__ import annotations

import argparse
import copy
import math
import os
import re
import sys
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any, NamedTuple

from jamshear.errors import JamshearError
from jamshear.naming import canon

__all__ = [
    "FIGURES",
    "RESULTS",
    "RelativeKey",
    "RunKey",
    "absolute_runs",
    "all_runs",
    "compression_spec",
    "compressions",
    "cost",
    "estimate",
    "figure_blocks",
    "fixed_runs",
    "job_counts",
    "load_config",
    "loop_runs",
    "paths",
    "phi_c_mus",
    "phi_c_seeds",
    "prepare_seeds",
    "read_phi_c",
    "relative_runs",
    "resolve_relative",
    "run_path",
    "saved_phis",
    "scan_config",
    "scan_phis",
    "scan_runs",
    "selected_figures",
    "shear_steps",
    "snap_phi",
]

#: the figure keys of the configuration, one Snakemake rule / target each
FIGURES: tuple[str, ...] = tuple(f"fig{k:02d}" for k in range(1, 18))
#: root of every pipeline output (relative to the Snakemake working directory)
RESULTS = "results"
#: relative tolerance of float comparisons (the same as the dataset's ``select``)
REL_TOL = 1e-9

_SCHEMA_REL = Path("workflow") / "schemas" / "config.schema.yaml"


class RunKey(NamedTuple):
    """One shear run at an absolute packing fraction."""

    seed: int
    mu: float
    phi: float
    gamma0: float
    omega: float

    def sort_key(self) -> tuple[float, float, float, float, int]:
        """The dataset order: (mu, phi, gamma0, omega, seed)."""
        return (self.mu, self.phi, self.gamma0, self.omega, self.seed)


class RelativeKey(NamedTuple):
    """One shear run at phi = phi_c(mu, seed) + phi_offset (resolved after phi_c)."""

    seed: int
    mu: float
    phi_offset: float
    gamma0: float
    omega: float


def cf(x: float) -> float:
    """The canonical float: ``float(canon(x))`` (10 significant digits)."""
    return float(canon(float(x)))


def _close(a: float, b: float, rel: float = REL_TOL) -> bool:
    return abs(a - b) <= rel * max(abs(a), abs(b))


# ----------------------------------------------------------------------------- config


def schema_path() -> Path:
    """Where the config schema lives: $JAMSHEAR_SCHEMA, else the source tree."""
    env = os.environ.get("JAMSHEAR_SCHEMA")
    if env:
        return Path(env)
    here = Path(__file__).resolve()
    for parent in here.parents:
        cand = parent / _SCHEMA_REL
        if cand.is_file():
            return cand
    raise JamshearError(
        f"config schema {_SCHEMA_REL} not found above {here.parent}; set JAMSHEAR_SCHEMA"
    )


_NUM_RE = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_INT_RE = re.compile(r"[-+]?\d+")


def _coerce_numbers(obj: Any) -> Any:
    """Numbers given as strings become numbers.

    PyYAML reads ``1e-3`` (no dot) as a string and ``snakemake --config`` passes nested
    values as strings (``select={mu: [0.01]}`` gives ``'0.01'``); both mean numbers.
    """
    if isinstance(obj, Mapping):
        return {k: _coerce_numbers(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_coerce_numbers(v) for v in obj]
    if isinstance(obj, str):
        s = obj.strip()
        if _INT_RE.fullmatch(s):
            return int(s)
        if _NUM_RE.fullmatch(s):
            return float(s)
        if s in ("null", "~"):
            return None
        if s in ("true", "True"):
            return True
        if s in ("false", "False"):
            return False
    return obj


def _path_str(parts: Iterable[Any]) -> str:
    out = ""
    for p in parts:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += f".{p}" if out else str(p)
    return out or "(top level)"


def _short(v: Any, n: int = 60) -> str:
    s = repr(v)
    return s if len(s) <= n else s[: n - 3] + "..."


def _format_error(err: Any) -> str:
    """One line ``config error: <key path>: <problem> (schema rule: <keyword>)``."""
    path = list(err.absolute_path)
    kw = err.validator
    inst = err.instance
    rule = f"{kw} {err.validator_value!r}" if kw not in ("$ref", "properties") else kw
    if kw == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        extra = sorted(set(inst) - set(allowed)) if isinstance(inst, Mapping) else []
        key = extra[0] if extra else "?"
        return (
            f"config error: {_path_str(path + [key])}: unknown key "
            f"(allowed here: {', '.join(allowed)}) (schema rule: additionalProperties false)"
        )
    if kw == "required":
        missing = [k for k in err.validator_value if k not in inst]
        key = missing[0] if missing else "?"
        where = _path_str(path + [key])
        return f"config error: {where}: required key is missing (schema rule: required)"
    if kw == "minItems" and isinstance(inst, list) and not inst:
        problem = "empty list: give at least one value"
    elif kw in ("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"):
        op = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=", "exclusiveMaximum": "<"}
        problem = f"{_short(inst)} is not allowed: must be {op[kw]} {err.validator_value}"
    elif kw == "multipleOf":
        problem = f"{_short(inst)} is not allowed: must be a multiple of {err.validator_value}"
    elif kw == "type":
        problem = f"{_short(inst)} is not of type {err.validator_value}"
    elif kw == "enum":
        problem = f"{_short(inst)} is not one of {', '.join(map(str, err.validator_value))}"
    elif kw == "oneOf":
        problem = f"{_short(inst)} matches none of the allowed forms"
        rule = "oneOf"
    else:
        problem = err.message.splitlines()[0]
        if len(problem) > 160:
            problem = problem[:157] + "..."
    if kw == "oneOf" and err.context:
        best = min(err.context, key=lambda e: len(list(e.absolute_path)))
        if best.validator != "type":
            return _format_error(best)
    return f"config error: {_path_str(path)}: {problem} (schema rule: {rule})"


def _validator(schema: Mapping[str, Any]) -> Any:
    """A Draft 2020-12 validator that fills ``default`` values (as snakemake.utils.validate)."""
    import jsonschema

    base = jsonschema.Draft202012Validator
    validate_properties = base.VALIDATORS["properties"]

    def set_defaults(validator: Any, properties: Any, instance: Any, schema: Any) -> Any:
        if isinstance(instance, dict):
            for prop, sub in properties.items():
                if isinstance(sub, Mapping) and "default" in sub and prop not in instance:
                    instance[prop] = copy.deepcopy(sub["default"])
        yield from validate_properties(validator, properties, instance, schema)

    cls = jsonschema.validators.extend(base, {"properties": set_defaults})
    return cls(schema)


def _read_yaml(path: Path) -> Any:
    import yaml

    try:
        with open(path, encoding="utf-8") as fh:
            return yaml.safe_load(fh)
    except OSError as exc:
        raise JamshearError(f"config error: {path}: cannot read ({exc.strerror})") from exc
    except yaml.YAMLError as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise JamshearError(f"config error: {path}: not valid YAML ({first})") from exc


def load_config(
    source: str | os.PathLike[str] | Mapping[str, Any],
    schema: str | os.PathLike[str] | None = None,
) -> dict[str, Any]:
    """Read (a path) or copy (a mapping) a config; validate it; return it with defaults.

    Raises :class:`JamshearError` with one line ``config error: <key path>:
    <problem>`` for the first problem: a schema violation (unknown key, negative mu,
    odd N, empty list, phi outside (0, 1), gamma0 <= 0, ...) or a cross check (a phi
    that is not a saved compression state, a block with both phi and phi_offset, ...).
    The Snakefile calls this before any job is scheduled.
    """
    if isinstance(source, Mapping):
        raw = copy.deepcopy(dict(source))
    else:
        raw = _read_yaml(Path(source))
        if raw is None:
            raw = {}
        if not isinstance(raw, Mapping):
            raise JamshearError(f"config error: {source}: top level must be a mapping")
    cfg = _coerce_numbers(raw)
    sch = _read_yaml(Path(schema) if schema is not None else schema_path())
    errors = list(_validator(sch).iter_errors(cfg))
    if errors:
        import jsonschema

        # the shallowest error (as best_match), ties broken in key-path order; a oneOf
        # error is then replaced by its most relevant sub-error
        first = min(
            errors,
            key=lambda e: (
                e.validator in ("anyOf", "oneOf"),
                len(e.absolute_path),
                [str(x) for x in e.absolute_path],
            ),
        )
        err = jsonschema.exceptions.best_match([first])
        raise JamshearError(_format_error(err))
    _fill_derived(cfg)
    _check_semantics(cfg)
    return cfg


def _fill_derived(cfg: dict[str, Any]) -> None:
    cfg.setdefault("figure_seeds", [cfg["seeds"][0]])
    figs = cfg.setdefault("figures", {})
    for f in FIGURES:
        fig = figs.setdefault(f, {})
        fig.setdefault("runs", [])
        fig.setdefault("loops", False)
    ana = cfg.setdefault("analysis", {})
    if "gamma0_phi_c" not in ana:
        ana["gamma0_phi_c"] = cfg["phi_c"]["gamma0"]


def _fail(path: str, problem: str) -> None:
    raise JamshearError(f"config error: {path}: {problem}")


def _grid(start: float, stop: float, step: float, path: str) -> list[float]:
    if stop < start - REL_TOL * abs(start):
        _fail(path, f"stop {stop} < start {start}")
    n = (stop - start) / step
    k = round(n)
    if abs(n - k) > 1e-6:
        _fail(path, f"(stop - start) / step = {n:.6g} is not an integer")
    return [cf(start + i * step) for i in range(k + 1)]


def _on_compression_grid(cfg: Mapping[str, Any], phi: float) -> bool:
    p0 = cfg["system"]["phi_init"]
    d = cfg["compression"]["dphi"]
    n = (phi - p0) / d
    return abs(n - round(n)) <= 1e-6 * max(1.0, abs(n)) and n > 0.5


def _check_semantics(cfg: dict[str, Any]) -> None:
    sysc = cfg["system"]
    comp = cfg["compression"]
    p0 = sysc["phi_init"]
    seeds = cfg["seeds"]
    sh = cfg["shear"]
    if sh["measure_period"] is not None and sh["measure_period"] > sh["periods"]:
        _fail(
            "shear.measure_period",
            f"{sh['measure_period']} is not allowed: must be <= shear.periods = {sh['periods']}",
        )
    for i, s in enumerate(cfg["figure_seeds"]):
        if s not in seeds:
            _fail(f"figure_seeds[{i}]", f"seed {s} is not listed in seeds {seeds}")
    # saved sets on the compression grid
    entries = [("compression", comp)] + [
        (f"compression.overrides[{i}]", o) for i, o in enumerate(comp["overrides"])
    ]
    if "save_range" not in comp and not comp["save_phi"]:
        _fail("compression", "give save_range or save_phi (the states the runs start from)")
    for where, ent in entries:
        if "save_range" in ent:
            r = ent["save_range"]
            _grid(r["start"], r["stop"], r["step"], f"{where}.save_range")
            if not _on_compression_grid(cfg, r["start"]):
                _fail(
                    f"{where}.save_range.start",
                    f"{r['start']} is not on the compression grid phi_init + k dphi "
                    f"({p0} + k {comp['dphi']}, k >= 1)",
                )
            k = r["step"] / comp["dphi"]
            if abs(k - round(k)) > 1e-6 or round(k) < 1:
                _fail(
                    f"{where}.save_range.step",
                    f"{r['step']} is not a multiple of compression.dphi = {comp['dphi']}",
                )
        for j, p in enumerate(ent.get("save_phi", [])):
            if not _on_compression_grid(cfg, p):
                _fail(
                    f"{where}.save_phi[{j}]",
                    f"{p} is not on the compression grid phi_init + k dphi "
                    f"({p0} + k {comp['dphi']}, k >= 1)",
                )
    # phi_c block
    pc = cfg["phi_c"]
    if pc["seeds"] is not None:
        for i, s in enumerate(pc["seeds"]):
            if s not in seeds:
                _fail(f"phi_c.seeds[{i}]", f"seed {s} is not listed in seeds {seeds}")
    windows = [("phi_c.scan", pc["scan"])] + [
        (f"phi_c.windows[{i}]", w) for i, w in enumerate(pc["windows"])
    ]
    for where, w in windows:
        _grid(w["start"], w["stop"], w["step"], where)
    for mu in phi_c_mus(cfg):
        saved = saved_phis(cfg, mu)
        for phi in scan_phis(cfg, mu):
            if not _is_saved(saved, phi):
                _fail(
                    _window_where(cfg, mu),
                    f"phi {canon(phi)} (mu={canon(mu)}) is not a saved compression state "
                    f"({_saved_desc(cfg, mu)})",
                )
    # figures
    sel = cfg["select"]
    for f in FIGURES:
        fig = cfg["figures"][f]
        pcs = cfg["phi_c"]["seeds"] or seeds
        for i, s in enumerate(fig.get("seeds", [])):
            if s not in pcs:
                _fail(f"figures.{f}.seeds[{i}]", f"seed {s} is not a phi_c scan seed {pcs}")
        for b, block in enumerate(fig["runs"]):
            where = f"figures.{f}.runs[{b}]"
            has_phi, has_off = "phi" in block, "phi_offset" in block
            if has_phi == has_off:
                _fail(where, "give exactly one of phi, phi_offset")
            bseeds = block.get("seeds", cfg["figure_seeds"])
            for i, s in enumerate(bseeds):
                if s not in seeds:
                    _fail(f"{where}.seeds[{i}]", f"seed {s} is not listed in seeds {seeds}")
                if has_off and s not in pcs:
                    _fail(
                        f"{where}.seeds[{i}]",
                        f"seed {s} has no phi_c scan (phi_c seeds {pcs}); phi_offset needs one",
                    )
            if has_phi:
                for mu in block["mu"]:
                    saved = saved_phis(cfg, mu)
                    for j, phi in enumerate(block["phi"]):
                        if not _is_saved(saved, phi):
                            _fail(
                                f"{where}.phi[{j}]",
                                f"{phi} (mu={canon(mu)}) is not a saved compression state "
                                f"({_saved_desc(cfg, mu)})",
                            )
            else:
                for mu in block["mu"]:
                    saved = saved_phis(cfg, mu)
                    top = max(scan_phis(cfg, mu))
                    for j, off in enumerate(block["phi_offset"]):
                        if top + off > max(saved) * (1 + REL_TOL):
                            _fail(
                                f"{where}.phi_offset[{j}]",
                                f"phi_c + {off} can reach {canon(top + off)} (scan up to "
                                f"{canon(top)}) beyond the last saved state {canon(max(saved))} "
                                f"for mu={canon(mu)}",
                            )
    for i, v in enumerate(sel.get("mu", [])):
        if not any(_close(v, m) or v == m for m in _all_config_mus(cfg)):
            _fail(f"select.mu[{i}]", f"{v} is not a mu of any figure or of phi_c")


def _all_config_mus(cfg: Mapping[str, Any]) -> list[float]:
    out = set(cf(m) for m in cfg["phi_c"]["mu"])
    for f in FIGURES:
        fig = cfg["figures"][f]
        out.update(cf(m) for m in fig.get("phi_c_mu", []))
        for block in fig["runs"]:
            out.update(cf(m) for m in block["mu"])
    return sorted(out)


# ----------------------------------------------------------------------------- grids


def _override(entries: Iterable[Mapping[str, Any]], mu: float) -> Mapping[str, Any] | None:
    for ent in entries:
        if any(_close(cf(mu), cf(m)) or cf(mu) == cf(m) for m in ent["mu"]):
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
    return {"save_range": save_range, "save_phi": save_phi, "phi_stop": max(phis)}


def saved_phis(cfg: Mapping[str, Any], mu: float) -> list[float]:
    """Sorted canonical phis saved by the (seed, mu) compression."""
    comp = cfg["compression"]
    ent: Mapping[str, Any] = _override(comp["overrides"], mu) or comp
    out = set(cf(p) for p in ent.get("save_phi", []))
    rng = ent.get("save_range")
    if rng:
        out.update(_grid(rng["start"], rng["stop"], rng["step"], "compression.save_range"))
    if not out:
        _fail("compression", f"no saved states for mu={canon(mu)}")
    return sorted(out)


def _saved_desc(cfg: Mapping[str, Any], mu: float) -> str:
    spec = compression_spec(cfg, mu)
    parts = []
    if spec["save_range"]:
        parts.append("save_range " + ":".join(canon(x) for x in spec["save_range"]))
    if spec["save_phi"]:
        parts.append("save_phi [" + ", ".join(canon(x) for x in spec["save_phi"]) + "]")
    return "; ".join(parts)


def _is_saved(saved: list[float], phi: float) -> bool:
    return any(abs(p - phi) <= 1e-9 for p in saved)


def _window(cfg: Mapping[str, Any], mu: float) -> Mapping[str, Any]:
    pc = cfg["phi_c"]
    return _override(pc["windows"], mu) or pc["scan"]


def _window_where(cfg: Mapping[str, Any], mu: float) -> str:
    pc = cfg["phi_c"]
    for i, w in enumerate(pc["windows"]):
        if _override([w], mu) is not None:
            return f"phi_c.windows[{i}]"
    return "phi_c.scan"


def scan_phis(cfg: Mapping[str, Any], mu: float) -> list[float]:
    """The phi grid of the phi_c scan at ``mu`` (``phi_c.windows`` or ``phi_c.scan``)."""
    w = _window(cfg, mu)
    return _grid(w["start"], w["stop"], w["step"], _window_where(cfg, mu))


# ----------------------------------------------------------------------------- sweep


def selected_figures(cfg: Mapping[str, Any]) -> list[str]:
    """The figures the pipeline builds (``select.figures`` or all 17)."""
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
    """The phi_c scan: gamma0 = phi_c.gamma0 at every scan phi, seed and phi_c mu."""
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
                        for w in _omegas(cfg, block):
                            keys.add(RelativeKey(s, cf(mu), cf(off), cf(g0), w))
    return sorted(keys, key=lambda k: (k.mu, k.phi_offset, k.gamma0, k.omega, k.seed))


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


def read_phi_c(path_or_frame: Any) -> dict[tuple[float, int], float]:
    """phi_c per (mu, seed) from phi_c.csv (columns mu, seed, phi_c; 'mean' rows skipped).

    Accepts a path or a pandas DataFrame; a NaN / empty phi_c stays NaN.
    """
    import pandas as pd

    if isinstance(path_or_frame, pd.DataFrame):
        df = path_or_frame
    else:
        p = Path(path_or_frame)
        if not p.is_file():
            raise JamshearError(f"{p}: phi_c table not found")
        df = pd.read_csv(p, dtype={"seed": str})
    for col in ("mu", "seed", "phi_c"):
        if col not in df.columns:
            raise JamshearError(f"phi_c table lacks column {col!r} (has {list(df.columns)})")
    out: dict[tuple[float, int], float] = {}
    for mu, seed, pc in zip(df["mu"], df["seed"], df["phi_c"], strict=True):
        s = str(seed).strip()
        if not _INT_RE.fullmatch(s):
            continue  # the per-mu "mean" rows
        val = float(pc) if pc is not None and str(pc).strip() not in ("", "nan") else math.nan
        out[(cf(float(mu)), int(s))] = val
    return out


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
                f"phi_c = {canon(phi_c)} for mu={canon(mu)} ({_saved_desc(cfg, mu)})"
            )
        best = above[0]
    if target > max(saved) + 0.5 * _grid_step(saved):
        raise JamshearError(
            f"phi_c + {canon(offset)} = {canon(target)} lies beyond the last saved state "
            f"{canon(max(saved))} for mu={canon(mu)} ({_saved_desc(cfg, mu)})"
        )
    return best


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

    ``phi_c``: a mapping (mu, seed) -> phi_c (:func:`read_phi_c`) or a path/DataFrame.
    A missing or NaN phi_c is an error (``phi_c.on_missing: error``) or skipped with a
    warning printed to stderr (``skip``).
    """
    table = phi_c if isinstance(phi_c, Mapping) else read_phi_c(phi_c)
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
                    f"the scan ({_window_where(cfg, k.mu)}) never jammed; widen it or set "
                    "phi_c.on_missing: skip"
                )
            missing.add((k.mu, k.seed))
            continue
        keys.append(RunKey(k.seed, k.mu, snap_phi(cfg, k.mu, pc, k.phi_offset), k.gamma0, k.omega))
    for mu, seed in sorted(missing):
        warn(f"phi_c(mu={canon(mu)}, seed={seed}) not found: its phi_offset runs are skipped")
    return _dedup_sorted(keys)


def scan_config(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The part of the config the phi_c scan and its analysis depend on.

    The same config with no figures, ``phi_c.mu`` / ``phi_c.seeds`` set to the scanned
    mu and seeds, and no ``select`` / ``cost``: results/config_scan.yaml, the config
    of aggregate_scan and of the phi_c checkpoint, so that editing a figure does not
    rerun the checkpoint. Valid input for :func:`load_config`.
    """
    out = copy.deepcopy(dict(cfg))
    out["phi_c"]["mu"] = phi_c_mus(cfg)
    out["phi_c"]["seeds"] = phi_c_seeds(cfg) or None
    out["figures"] = {}
    for key in ("select", "cost"):
        out.pop(key, None)
    return out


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


# ----------------------------------------------------------------------------- paths


def system_tag(cfg: Mapping[str, Any]) -> str:
    """Directory of everything that depends on the initial states: N, T_th, history."""
    s = cfg["system"]
    return f"N{s['N']}_Tth{canon(s['T_th'])}_{s['history']}"


def paths(cfg: Mapping[str, Any]) -> dict[str, str]:
    """File patterns (Snakemake wildcards in braces) of every pipeline output.

    The particle system (N, T_th, history) and dphi are literal directory names, the
    sweep parameters are wildcards: a changed value gives new paths, so only the jobs
    it affects run. Other numerics (dt, phi_init, contact constants, periods, ...) are
    rule params, which Snakemake's params rerun trigger watches.
    """
    sim = f"{RESULTS}/sim/{system_tag(cfg)}"
    cmp_ = f"{sim}/dphi{canon(cfg['compression']['dphi'])}"
    run = "seed{seed}/mu{mu}/phi{phi}/g{gamma0}_w{omega}"
    return {
        "initial": f"{sim}/initial/seed{{seed}}.h5",
        "compress": f"{cmp_}/compress/seed{{seed}}/mu{{mu}}.h5",
        "run": f"{cmp_}/runs/{run}.h5",
        "moduli": f"{cmp_}/moduli/{run}.json",
        "config": f"{RESULTS}/config.yaml",
        "config_scan": f"{RESULTS}/config_scan.yaml",
        "dataset_scan": f"{RESULTS}/dataset_scan.nc",
        "dataset": f"{RESULTS}/dataset.nc",
        "loops": f"{RESULTS}/loops.nc",
        "phi_c": f"{RESULTS}/analysis/phi_c.csv",
        "analysis_dir": f"{RESULTS}/analysis",
        "exponents": f"{RESULTS}/analysis/exponents.json",
        "figure_png": f"{RESULTS}/figures/{{fig}}.png",
        "figure_pdf": f"{RESULTS}/figures/{{fig}}.pdf",
        "report": f"{RESULTS}/report.md",
        "logs": f"{RESULTS}/logs",
        "benchmarks": f"{RESULTS}/benchmarks",
    }


def _wc(key: RunKey) -> dict[str, str]:
    return {
        "seed": str(key.seed),
        "mu": canon(key.mu),
        "phi": canon(key.phi),
        "gamma0": canon(key.gamma0),
        "omega": canon(key.omega),
    }


def run_path(cfg: Mapping[str, Any], key: RunKey, kind: str = "run") -> str:
    """The file of one run (``kind`` "run" or "moduli")."""
    return paths(cfg)[kind].format(**_wc(key))


def compress_path(cfg: Mapping[str, Any], seed: int, mu: float) -> str:
    return paths(cfg)["compress"].format(seed=seed, mu=canon(mu))


def initial_path(cfg: Mapping[str, Any], seed: int) -> str:
    return paths(cfg)["initial"].format(seed=seed)


# ----------------------------------------------------------------------------- cost


def shear_steps(cfg: Mapping[str, Any], omega: float) -> int:
    """Integration steps of one shear run: periods x 2 pi / (omega dt)."""
    per = 2.0 * math.pi / (float(omega) * cfg["system"]["dt"])
    return int(math.ceil(cfg["shear"]["periods"] * per))


def compress_steps(cfg: Mapping[str, Any], mu: float) -> int:
    """Assumed integration steps of one compression (cost.relax_steps per dphi step)."""
    spec = compression_spec(cfg, mu)
    n = round((spec["phi_stop"] - cfg["system"]["phi_init"]) / cfg["compression"]["dphi"])
    return int(n * cfg["cost"]["relax_steps"])


def _target_rules(cfg: Mapping[str, Any], target: str) -> dict[str, int]:
    figs = selected_figures(cfg)
    out = {"resolved_config": 2, "aggregate": 1, "analyze": 1}
    out.update({f: 1 for f in figs})
    out["report"] = 1
    out[target] = 1
    return out


def job_counts(
    cfg: Mapping[str, Any],
    phi_c: Any = None,
    *,
    pre_checkpoint: bool = False,
    target: str = "reproduce-paper",
) -> dict[str, int]:
    """Jobs per rule of a fresh run of ``target`` (rule names as in the Snakefile).

    ``pre_checkpoint=True``: exactly what ``snakemake -n`` lists before the phi_c
    checkpoint has run (the relative runs are not known yet). Otherwise the relative
    runs are resolved with ``phi_c`` if given, else counted as their distinct
    unresolved keys (an upper bound: resolved keys may coincide with others).
    """
    n_runs = len(fixed_runs(cfg))
    if not pre_checkpoint:
        if phi_c is not None:
            n_runs = len(all_runs(cfg, phi_c))
        else:
            n_runs += len(relative_runs(cfg))
    counts = {
        "prepare": len(prepare_seeds(cfg)),
        "compress": len(compressions(cfg)),
        "shear": n_runs,
        "moduli": n_runs,
    }
    if scan_runs(cfg):
        counts["aggregate_scan"] = 1
        counts["phi_c"] = 1
    counts.update(_target_rules(cfg, target))
    return {k: v for k, v in counts.items() if v}


def cost(cfg: Mapping[str, Any], phi_c: Any = None) -> dict[str, dict[str, float]]:
    """Per rule: ``{"jobs", "particle_steps", "fixed_s"}`` of a fresh full run.

    particle_steps = N x integration steps (shear: periods x 2 pi/(omega dt); compress:
    (phi_stop - phi_init)/dphi x cost.relax_steps; prepare: cost.prepare_steps);
    fixed_s is the per-job start cost (cost.engine_start_s or cost.job_s) summed.
    Relative runs are counted unresolved when no phi_c table is given.
    """
    n = cfg["system"]["N"]
    c = cfg["cost"]
    runs = fixed_runs(cfg)
    rel = [] if phi_c is not None else relative_runs(cfg)
    if phi_c is not None:
        runs = all_runs(cfg, phi_c)
    counts = job_counts(cfg, phi_c)
    out: dict[str, dict[str, float]] = {}
    steps_shear = sum(shear_steps(cfg, k.omega) for k in runs) + sum(
        shear_steps(cfg, k.omega) for k in rel
    )
    engine = {
        "prepare": len(prepare_seeds(cfg)) * c["prepare_steps"],
        "compress": sum(compress_steps(cfg, mu) for _, mu in compressions(cfg)),
        "shear": steps_shear,
    }
    for rule, jobs in counts.items():
        if rule in engine:
            out[rule] = {
                "jobs": jobs,
                "particle_steps": float(n) * engine[rule],
                "fixed_s": jobs * c["engine_start_s"],
            }
        elif rule in ("reproduce-paper", "reproduce_paper", "resolved_config"):
            out[rule] = {"jobs": jobs, "particle_steps": 0.0, "fixed_s": 0.0}
        else:
            out[rule] = {"jobs": jobs, "particle_steps": 0.0, "fixed_s": jobs * c["job_s"]}
    return out


def job_seconds(cfg: Mapping[str, Any], rule: str, steps: int = 0) -> float:
    """Estimated seconds of one job of ``rule`` with ``steps`` integration steps."""
    c = cfg["cost"]
    if rule in ("prepare", "compress", "shear"):
        return c["engine_start_s"] + cfg["system"]["N"] * steps * c["ns_per_particle_step"] * 1e-9
    return c["job_s"]


def estimate(
    config: Any,
    ns_per_particle_step: float | None = None,
    phi_c: Any = None,
) -> dict[str, float]:
    """Core-hours per rule of a fresh run (plus ``"total"``), at the given engine speed.

    ``config``: a path or mapping (validated with :func:`load_config`) or an already
    loaded config; ``ns_per_particle_step`` defaults to the config's cost block.
    """
    cfg = config if _is_loaded(config) else load_config(config)
    ns = (
        cfg["cost"]["ns_per_particle_step"]
        if ns_per_particle_step is None
        else ns_per_particle_step
    )
    out = {}
    for rule, c in cost(cfg, phi_c).items():
        out[rule] = (c["particle_steps"] * ns * 1e-9 + c["fixed_s"]) / 3600.0
    out["total"] = sum(out.values())
    return out


def _is_loaded(config: Any) -> bool:
    return (
        isinstance(config, Mapping)
        and "cost" in config
        and "figures" in config
        and all(f in config["figures"] for f in FIGURES)
    )


def format_estimate(cfg: Mapping[str, Any], ns: float | None = None, cores: int = 1) -> str:
    """A table of jobs, particle-steps and core-hours per rule (and wall hours on ``cores``)."""
    est = estimate(cfg, ns)
    cst = cost(cfg)
    lines = [f"{'rule':<16}{'jobs':>8}{'particle-steps':>16}{'core-h':>11}"]
    for rule, c in cst.items():
        lines.append(f"{rule:<16}{int(c['jobs']):>8}{c['particle_steps']:>16.3g}{est[rule]:>11.3f}")
    lines.append(f"{'total':<16}{'':>8}{'':>16}{est['total']:>11.3f}")
    lines.append(
        f"wall time on {cores} core(s), perfect packing: {est['total'] / cores:.3f} h "
        f"(shear alone {est.get('shear', 0.0) / cores:.3f} h); relative runs unresolved "
        "(upper bound)"
    )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """``python -m jamshear.pipeline.sweep CONFIG [--ns-per-particle-step X] [--cores C]
    [--runs]``."""
    ap = argparse.ArgumentParser(
        prog="python -m jamshear.pipeline.sweep",
        description="Validate a pipeline config; print its jobs and estimated cost.",
    )
    ap.add_argument("config", help="config YAML (e.g. config/paper.yaml)")
    ap.add_argument("--ns-per-particle-step", type=float, default=None)
    ap.add_argument("--cores", type=int, default=1)
    ap.add_argument("--runs", action="store_true", help="list the run keys known pre-checkpoint")
    args = ap.parse_args(argv)
    try:
        cfg = load_config(args.config)
    except JamshearError as exc:
        print(f"jamshear: error: {exc}", file=sys.stderr)
        return 2
    if args.runs:
        for k in fixed_runs(cfg):
            print(k.seed, canon(k.mu), canon(k.phi), canon(k.gamma0), canon(k.omega))
        for r in relative_runs(cfg):
            print(
                r.seed, canon(r.mu), f"phi_c+{canon(r.phi_offset)}", canon(r.gamma0), canon(r.omega)
            )
        return 0
    print(format_estimate(cfg, args.ns_per_particle_step, args.cores))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
