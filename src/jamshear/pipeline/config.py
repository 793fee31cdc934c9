"""Read and check a pipeline configuration: schema, defaults, cross checks, errors.

* :func:`load_config` -- read (a YAML path) or copy (a mapping) a config, validate it
  against ``workflow/schemas/config.schema.yaml`` (JSON Schema draft 2020-12, filling
  its ``default`` values), fill the derived defaults and run the cross checks the
  schema cannot express (a phi that is not a saved compression state, a block with
  both phi and phi_offset, ...). Every problem is one line ``config error: <key path>:
  <problem>``; the Snakefile calls it before any job. config/README.md has every key.
* :func:`scan_config` -- the part of a config that the phi_c scan depends on.
* :func:`base_config` -- the base config of a systematics variant (issue 17): a config
  with a ``systematics`` block is its ``systematics.base`` with the variant's keys
  merged over it (:func:`merge_over`), checked against the base where the two share
  files (the simulation tree, the phi_c outputs).
"""

from __future__ import annotations

import copy
import functools
import os
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from jamshear.errors import JamshearError
from jamshear.naming import REL_TOL, canon, close
from jamshear.naming import canon_float as cf
from jamshear.pipeline.bisect import quiet_start
from jamshear.pipeline.repo import repo_root, schema_path
from jamshear.pipeline.sweep import (
    FIGURES,
    bad_config,
    compression_spec,
    fine_step,
    grid,
    is_saved,
    phi_c_mus,
    phi_c_seeds,
    saved_desc,
    saved_phis,
    scan_phis,
    window_where,
)

__all__ = ["base_config", "load_config", "merge_over", "scan_config"]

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
    raw = _with_base(raw)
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
    if cfg.get("systematics"):
        _check_variant(cfg, schema)
    return cfg


# ----------------------------------------------------------------------------- variants


def merge_over(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """``over`` merged over ``base`` (new dict): mappings key by key (recursively), every
    other value -- lists included -- replaced. Idempotent: merging the result over
    ``base`` again gives the result."""
    out = copy.deepcopy(dict(base))
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge_over(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def base_path(name: str) -> Path:
    """Where ``systematics.base`` points: an absolute path, a path from the current
    folder, else one from the repository root (the folder above workflow/)."""
    p = Path(name)
    if p.is_absolute() or p.is_file():
        return p
    root = repo_root()
    return root / p if (root / p).is_file() else p


def _with_base(raw: Mapping[str, Any]) -> Mapping[str, Any]:
    """A variant's keys merged over its base config (``systematics.base``); a plain
    config as it is."""
    sy = raw.get("systematics")
    if not isinstance(sy, Mapping) or not isinstance(sy.get("base"), str):
        return raw
    path = base_path(sy["base"])
    base = _read_yaml(path)
    if not isinstance(base, Mapping):
        bad_config("systematics.base", f"{sy['base']}: top level must be a mapping")
    if base.get("systematics"):
        bad_config("systematics.base", f"{sy['base']} is itself a variant: give a plain config")
    return merge_over(base, raw)


@functools.lru_cache(maxsize=8)
def _load_base(path: str, mtime_ns: int, schema: str | None) -> dict[str, Any]:
    return load_config(path, schema)


def base_config(
    cfg: Mapping[str, Any], schema: str | os.PathLike[str] | None = None
) -> dict[str, Any] | None:
    """The loaded base config of a systematics variant (a copy; cached per file
    version), None for a plain config."""
    sy = cfg.get("systematics")
    if not sy:
        return None
    path = base_path(sy["base"])
    try:
        mtime = path.stat().st_mtime_ns
    except OSError as exc:
        raise JamshearError(
            f"config error: systematics.base: {sy['base']}: cannot read ({exc.strerror})"
        ) from exc
    return copy.deepcopy(_load_base(str(path), mtime, None if schema is None else str(schema)))


#: the shear keys whose values the untagged runs of a shared simulation tree stand for
#: (jamshear.pipeline.periods.protocol_tag): a variant may change them only through the
#: tagged keys measure_period and T_start (periods only together with measure_period)
_UNTAGGED_SHEAR = ("omega", "same_averaging_time", "yield_gamma0", "yield_periods")


def shares_sim_tree(cfg: Mapping[str, Any], base: Mapping[str, Any]) -> bool:
    """Whether the two configs' runs live in one results/sim tree (same N, T_th,
    history and compression step): then a run path means the same run in both."""
    from jamshear.pipeline.paths import system_tag

    return system_tag(cfg) == system_tag(base) and close(
        cfg["compression"]["dphi"], base["compression"]["dphi"]
    )


def _check_variant(cfg: Mapping[str, Any], schema: Any) -> None:
    """A variant's cross checks against its base (shared files must mean one thing)."""
    from jamshear.analysis.settings import ANALYSIS_DEFAULTS
    from jamshear.pipeline.paths import phi_c_shared
    from jamshear.pipeline.sweep import compressions, relative_runs

    for key in cfg["systematics"]["compare"]:
        if key not in ANALYSIS_DEFAULTS:
            bad_config(
                f"systematics.compare.{key}",
                f"unknown key (allowed here: the keys of analysis: {', '.join(ANALYSIS_DEFAULTS)})",
            )
    base = base_config(cfg, schema)
    assert base is not None
    if shares_sim_tree(cfg, base):
        for key in ("system", "compression"):
            if cfg[key] != base[key]:
                bad_config(
                    key,
                    "differs from the base config's in a key its file names do not carry: "
                    "a variant in the base's results/sim tree needs the same "
                    f"{key} block (change N, T_th, history or compression.dphi instead)",
                )
        sh, bs = cfg["shear"], base["shear"]
        for key in (*_UNTAGGED_SHEAR, "samples_per_period"):
            if sh[key] != bs[key]:
                bad_config(
                    f"shear.{key}",
                    f"{sh[key]!r} differs from the base's {bs[key]!r}: the untagged runs of "
                    "the shared results/sim tree are the base's (give a run block its own "
                    "omega, or change the protocol with shear.measure_period / T_start)",
                )
        if sh["periods"] != bs["periods"] and sh["measure_period"] is None:
            bad_config(
                "shear.periods",
                f"{sh['periods']} differs from the base's {bs['periods']}: set "
                "shear.measure_period too, so that these runs get their own file names",
            )
        for mu in sorted({mu for _, mu in compressions(cfg)}):
            if compression_spec(cfg, mu) != compression_spec(base, mu):
                bad_config(
                    "compression",
                    f"the saved states of mu={canon(mu)} differ from the base's (its "
                    "figures ask phi_c for other mu): give the same figures' mu",
                )
    if phi_c_shared(cfg):
        if not shares_sim_tree(cfg, base):
            bad_config(
                "systematics.phi_c",
                "base needs the base config's results/sim tree (same N, T_th, history, "
                "compression.dphi); give phi_c: own",
            )
        if cfg["phi_c"] != base["phi_c"]:
            bad_config(
                "phi_c",
                "differs from the base's: with systematics.phi_c: base the base's phi_c is "
                "used (give phi_c: own for a phi_c of this config's own)",
            )
        mus = phi_c_mus(base)
        seeds = phi_c_seeds(base)
        for k in relative_runs(cfg):
            if not any(close(k.mu, m) for m in mus) or k.seed not in seeds:
                bad_config(
                    "systematics.phi_c",
                    f"base has no phi_c for mu={canon(k.mu)}, seed={k.seed} (the base scans "
                    f"mu {[canon(m) for m in mus]}, seeds {seeds}); give phi_c: own",
                )


def _fill_derived(cfg: dict[str, Any]) -> None:
    cfg.setdefault("figure_seeds", [cfg["seeds"][0]])
    figs = cfg.setdefault("figures", {})
    for f in FIGURES:
        fig = figs.setdefault(f, {})
        fig.setdefault("runs", [])
        fig.setdefault("loops", False)
        for block in fig["runs"]:
            # `seeds: first` -> the first figure seed (one home: every later reader
            # sees a plain list)
            if block.get("seeds") == "first":
                block["seeds"] = [cfg["figure_seeds"][0]]
    ana = cfg.setdefault("analysis", {})
    if "gamma0_phi_c" not in ana:
        ana["gamma0_phi_c"] = cfg["phi_c"]["gamma0"]


def _on_compressiongrid(cfg: Mapping[str, Any], phi: float) -> bool:
    p0 = cfg["system"]["phi_init"]
    d = cfg["compression"]["dphi"]
    n = (phi - p0) / d
    return abs(n - round(n)) <= 1e-6 * max(1.0, abs(n)) and n > 0.5


def _check_semantics(cfg: dict[str, Any]) -> None:
    """The cross-field checks the schema cannot state, in order; the first failure is
    one :func:`bad_config` error."""
    _check_shear_and_seeds(cfg)
    _check_compression(cfg)
    _check_phi_c(cfg)
    for f in FIGURES:
        _check_figure(cfg, f)
    for i, v in enumerate(cfg["select"].get("mu", [])):
        if not any(close(v, m) for m in _all_config_mus(cfg)):
            bad_config(f"select.mu[{i}]", f"{v} is not a mu of any figure or of phi_c")


def _check_shear_and_seeds(cfg: Mapping[str, Any]) -> None:
    """shear.measure_period within the periods; every figure seed a seed."""
    seeds = cfg["seeds"]
    sh = cfg["shear"]
    if sh["measure_period"] is not None and sh["measure_period"] > sh["periods"]:
        bad_config(
            "shear.measure_period",
            f"{sh['measure_period']} is not allowed: must be <= shear.periods = {sh['periods']}",
        )
    for i, s in enumerate(cfg["figure_seeds"]):
        if s not in seeds:
            bad_config(f"figure_seeds[{i}]", f"seed {s} is not listed in seeds {seeds}")


def _check_compression(cfg: Mapping[str, Any]) -> None:
    """Saved sets on the compression grid; the fine step and windows fit it."""
    comp = cfg["compression"]
    p0 = cfg["system"]["phi_init"]
    entries = [("compression", comp)] + [
        (f"compression.overrides[{i}]", o) for i, o in enumerate(comp["overrides"])
    ]
    if "save_range" not in comp and not comp["save_phi"]:
        bad_config("compression", "give save_range or save_phi (the states the runs start from)")
    for where, ent in entries:
        if "save_range" in ent:
            r = ent["save_range"]
            grid(r["start"], r["stop"], r["step"], f"{where}.save_range")
            if not _on_compressiongrid(cfg, r["start"]):
                bad_config(
                    f"{where}.save_range.start",
                    f"{r['start']} is not on the compression grid phi_init + k dphi "
                    f"({p0} + k {comp['dphi']}, k >= 1)",
                )
            k = r["step"] / comp["dphi"]
            if abs(k - round(k)) > 1e-6 or round(k) < 1:
                bad_config(
                    f"{where}.save_range.step",
                    f"{r['step']} is not a multiple of compression.dphi = {comp['dphi']}",
                )
        for j, p in enumerate(ent.get("save_phi", [])):
            if not _on_compressiongrid(cfg, p):
                bad_config(
                    f"{where}.save_phi[{j}]",
                    f"{p} is not on the compression grid phi_init + k dphi "
                    f"({p0} + k {comp['dphi']}, k >= 1)",
                )
    if comp["fine"]:
        k = comp["dphi"] / comp["fine"]["dphi"]
        if abs(k - round(k)) > 1e-6:
            bad_config(
                "compression.fine.dphi",
                f"{comp['fine']['dphi']} does not divide compression.dphi = {comp['dphi']}",
            )
        for mu in phi_c_mus({**cfg, "select": {}}):
            if not _on_compressiongrid(cfg, scan_phis(cfg, mu)[0]):
                bad_config(
                    window_where(cfg, mu),
                    f"start {canon(scan_phis(cfg, mu)[0])} (the fine compression window of "
                    f"mu={canon(mu)}) is not on the compression grid phi_init + k dphi",
                )


def _check_phi_c(cfg: Mapping[str, Any]) -> None:
    """The phi_c seeds, the scan windows on saved states, the refinement."""
    seeds = cfg["seeds"]
    pc = cfg["phi_c"]
    if pc["seeds"] is not None:
        for i, s in enumerate(pc["seeds"]):
            if s not in seeds:
                bad_config(f"phi_c.seeds[{i}]", f"seed {s} is not listed in seeds {seeds}")
    windows = [("phi_c.scan", pc["scan"])] + [
        (f"phi_c.windows[{i}]", w) for i, w in enumerate(pc["windows"])
    ]
    for where, w in windows:
        grid(w["start"], w["stop"], w["step"], where)
    for mu in phi_c_mus(cfg):
        saved = saved_phis(cfg, mu)
        for phi in scan_phis(cfg, mu):
            if not is_saved(saved, phi):
                bad_config(
                    window_where(cfg, mu),
                    f"phi {canon(phi)} (mu={canon(mu)}) is not a saved compression state "
                    f"({saved_desc(cfg, mu)})",
                )
    if pc["refine"]:
        _check_refine(cfg)
    elif quiet_start(cfg):
        bad_config(
            "phi_c.T_start",
            f"{pc['T_start']} is the start of the bisection's runs; it needs phi_c.refine: true",
        )


def _check_figure(cfg: Mapping[str, Any], f: str) -> None:
    """One figure's run blocks: seeds, phi or phi_offset, x window, saved states."""
    seeds = cfg["seeds"]
    fig = cfg["figures"][f]
    pcs = cfg["phi_c"]["seeds"] or seeds
    for i, s in enumerate(fig.get("seeds", [])):
        if s not in pcs:
            bad_config(f"figures.{f}.seeds[{i}]", f"seed {s} is not a phi_c scan seed {pcs}")
    for b, block in enumerate(fig["runs"]):
        where = f"figures.{f}.runs[{b}]"
        has_phi, has_off = "phi" in block, "phi_offset" in block
        if has_phi == has_off:
            bad_config(where, "give exactly one of phi, phi_offset")
        bseeds = block.get("seeds", cfg["figure_seeds"])
        for i, s in enumerate(bseeds):
            if s not in seeds:
                bad_config(f"{where}.seeds[{i}]", f"seed {s} is not listed in seeds {seeds}")
            if has_off and s not in pcs:
                bad_config(
                    f"{where}.seeds[{i}]",
                    f"seed {s} has no phi_c scan (phi_c seeds {pcs}); phi_offset needs one",
                )
        if "x_window" in block:
            win = block["x_window"]
            if has_phi and win.get("b2", 0.0) != 0.0:
                bad_config(
                    f"{where}.x_window.b2",
                    f"{win['b2']} is not allowed with absolute phi: x = gamma0 / mu^b1 "
                    "there (give b2: 0)",
                )
            if not win["min"] < win["max"]:
                bad_config(f"{where}.x_window", f"min = {win['min']} must be < max = {win['max']}")
            if any(mu <= 0 for mu in block["mu"]):
                bad_config(f"{where}.mu", "x_window needs mu > 0 (x = gamma0 / mu^b1 ...)")
        if has_phi:
            for mu in block["mu"]:
                saved = saved_phis(cfg, mu)
                for j, phi in enumerate(block["phi"]):
                    if not is_saved(saved, phi):
                        bad_config(
                            f"{where}.phi[{j}]",
                            f"{phi} (mu={canon(mu)}) is not a saved compression state "
                            f"({saved_desc(cfg, mu)})",
                        )
        else:
            for mu in block["mu"]:
                saved = saved_phis(cfg, mu)
                top = max(scan_phis(cfg, mu))
                for j, off in enumerate(block["phi_offset"]):
                    if top + off > max(saved) * (1 + REL_TOL):
                        bad_config(
                            f"{where}.phi_offset[{j}]",
                            f"phi_c + {off} can reach {canon(top + off)} (scan up to "
                            f"{canon(top)}) beyond the last saved state {canon(max(saved))} "
                            f"for mu={canon(mu)}",
                        )


def _check_refine(cfg: Mapping[str, Any]) -> None:
    """phi_c.refine: each scan step a multiple of the fine step, every fine state saved."""
    step = fine_step(cfg)
    for mu in phi_c_mus(cfg):
        where = window_where(cfg, mu)
        phis = scan_phis(cfg, mu)
        if len(phis) > 1:
            k = (phis[1] - phis[0]) / step
            if abs(k - round(k)) > 1e-6:
                bad_config(
                    f"{where}.step",
                    f"{canon(phis[1] - phis[0])} is not a multiple of the fine step "
                    f"{canon(step)} (phi_c.refine)",
                )
        saved = saved_phis(cfg, mu)
        for phi in grid(phis[0], phis[-1], step, where):
            if not is_saved(saved, phi):
                bad_config(
                    "phi_c.refine",
                    f"fine state {canon(phi)} (mu={canon(mu)}, step {canon(step)}) is not a "
                    f"saved compression state ({saved_desc(cfg, mu)}); set compression.fine "
                    "or save every fine state of the scan window",
                )


def _all_config_mus(cfg: Mapping[str, Any]) -> list[float]:
    out = set(cf(m) for m in cfg["phi_c"]["mu"])
    for f in FIGURES:
        fig = cfg["figures"][f]
        out.update(cf(m) for m in fig.get("phi_c_mu", []))
        for block in fig["runs"]:
            out.update(cf(m) for m in block["mu"])
    return sorted(out)


def scan_config(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The part of the config the phi_c scan and its analysis depend on.

    The same config with no figures, ``phi_c.mu`` / ``phi_c.seeds`` set to the scanned
    mu and seeds, and no ``select`` / ``cost`` / ``systematics``: results/config_scan.yaml,
    the config of aggregate_scan and of the phi_c checkpoint, so that editing a figure does not
    rerun the checkpoint. Valid input for :func:`load_config`.
    """
    out = copy.deepcopy(dict(cfg))
    out["phi_c"]["mu"] = phi_c_mus(cfg)
    out["phi_c"]["seeds"] = phi_c_seeds(cfg) or None
    out["figures"] = {}
    # a variant's scan is a plain config (its own system; no merge over the base again)
    for key in ("select", "cost", "systematics"):
        out.pop(key, None)
    return out
