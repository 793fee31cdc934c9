"""``config/README.md`` generated from the config schema: every key, one table row.

The schema (``workflow/schemas/config.schema.yaml``) is the one home of what a config
key means, its unit, its default and its allowed range; this module only prints it as
Markdown so that the README cannot drift from it (``tests/pipeline/test_workflow.py``
checks that the file equals the output). Regenerate after editing the schema::

    python3 -m jamshear.pipeline.schema_doc > config/README.md
"""

from __future__ import annotations

import sys
from collections.abc import Iterator, Mapping
from typing import Any

__all__ = ["markdown", "rows", "schema_keys"]

_HEADER = """\
# Pipeline configuration

Every key of a pipeline config (`config/config.yaml`, `config/smoke.yaml`,
`config/paper.yaml`, or your own `--configfile`), generated from
`workflow/schemas/config.schema.yaml` by `python3 -m jamshear.pipeline.schema_doc`
(do not edit by hand). The config is validated by `jamshear.pipeline.config.load_config`
before any job runs; a bad value stops with one line
`config error: <key path>: <problem>`.

Units: d0 = m0 = k_n = tau = 1 (disk diameter, mass, normal spring constant, time
unit); an empty unit means dimensionless or a count. `a[]` is an entry of the list `a`; `<figNN>`
stands for each of `fig01` ... `fig18`. Keys without a default are required where
their section is given, or optional without a value (see the allowed column).

Shipped configs: `config.yaml` (default, reduced: ~1 h on 2 cores), `smoke.yaml`
(~3 min, every rule once), `paper.yaml` (the paper's parameters; cluster scale).
Print a config's jobs and cost with `jamshear cost CONFIG`.
"""

_DESCRIPTION = "description"


def _resolve(node: Mapping[str, Any], schema: Mapping[str, Any]) -> dict[str, Any]:
    """``node`` with its ``$ref`` (into ``$defs``) merged under its own keys."""
    out = dict(node)
    while "$ref" in out:
        ref = out.pop("$ref")
        target = schema["$defs"][ref.split("/")[-1]]
        out = {**target, **out}
    return out


def _fmt(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return v
    return repr(v) if not isinstance(v, (list, dict)) else str(v).replace("'", "")


def _allowed(node: Mapping[str, Any], schema: Mapping[str, Any]) -> str:
    """The allowed values of a (resolved) node: type, range, enum, list sizes."""
    if "oneOf" in node:
        return " or ".join(_allowed(_resolve(alt, schema), schema) for alt in node["oneOf"])
    parts = []
    typ = node.get("type")
    if "enum" in node:
        parts.append("one of " + ", ".join(f"`{_fmt(e)}`" for e in node["enum"]))
    elif typ is not None:
        parts.append(" or ".join(typ) if isinstance(typ, list) else typ)
    ops = (("minimum", ">="), ("exclusiveMinimum", ">"), ("maximum", "<="))
    ops += (("exclusiveMaximum", "<"), ("multipleOf", "multiple of"))
    parts += [f"{op} {_fmt(node[k])}" for k, op in ops if k in node]
    if node.get("minItems") == 1:
        parts.append("non-empty")
    elif node.get("minItems"):
        parts.append(f"at least {node['minItems']} entries")
    if node.get("maxItems"):
        parts.append(f"at most {node['maxItems']} entries")
    if node.get("uniqueItems"):
        parts.append("no repeats")
    if typ == "array" and "items" in node:
        item = _resolve(node["items"], schema)
        if "properties" not in item:
            parts.append(f"each: {_allowed(item, schema)}")
    return ", ".join(parts)


def _meaning(node: Mapping[str, Any], raw: Mapping[str, Any]) -> str:
    """The key's own description, else that of what it refers to (and of its items)."""
    text = raw.get(_DESCRIPTION) or node.get(_DESCRIPTION) or ""
    if not text and node.get("type") == "array" and isinstance(node.get("items"), Mapping):
        text = node["items"].get(_DESCRIPTION, "")
    return " ".join(str(text).split()).replace("|", "/")


def rows(schema: Mapping[str, Any]) -> Iterator[tuple[str, str, str, str, str]]:
    """(key path, meaning, unit, default, allowed) of every key, depth first."""

    def walk(
        props: Mapping[str, Any], prefix: str, required: list[str]
    ) -> Iterator[tuple[str, str, str, str, str]]:
        figures = [k for k in props if k.startswith("fig") and k[3:].isdigit()]
        for name, raw in props.items():
            if name in figures[1:]:
                continue  # fig01 ... fig18 share one definition: listed once
            node = _resolve(raw, schema)
            key = "<figNN>" if name in figures else name
            path = f"{prefix}{key}"
            meaning = _meaning(node, raw)
            if name in figures:
                meaning = (
                    "; ".join(f"`{f}`: {_meaning({}, props[f])}" for f in figures)
                    + ". "
                    + _meaning(_resolve({"$ref": raw["$ref"]}, schema), {})
                )
            default = _fmt(node["default"]) if "default" in node else ""
            unit = node.get("unit", "")
            allowed = _allowed(node, schema)
            if name in required:
                allowed = f"**required**; {allowed}"
            yield path, meaning, unit, default, allowed
            if "properties" in node:
                yield from walk(node["properties"], f"{path}.", node.get("required", []))
            item = node.get("items")
            if node.get("type") == "array" and isinstance(item, Mapping):
                item = _resolve(item, schema)
                if "properties" in item:
                    yield from walk(item["properties"], f"{path}[].", item.get("required", []))

    yield from walk(schema["properties"], "", schema.get("required", []))


def schema_keys(schema: Mapping[str, Any]) -> set[str]:
    """Every property name the schema defines (top level, nested and in ``$defs``)."""
    out: set[str] = set()

    def visit(node: Any) -> None:
        if isinstance(node, Mapping):
            for k, v in node.get("properties", {}).items():
                out.add(k)
                visit(v)
            for k, v in node.items():
                if k != "properties":
                    visit(v)
        elif isinstance(node, list):
            for v in node:
                visit(v)

    visit(schema)
    return out


def markdown(schema: Mapping[str, Any]) -> str:
    """The whole of ``config/README.md``: the top-level keys, then one table per section."""
    table = ["| key | meaning | unit | default | allowed |", "|---|---|---|---|---|"]
    lines = [_HEADER, "## Top level", "", *table]
    sections: list[str] = []
    for path, meaning, unit, default, allowed in rows(schema):
        top = path.split(".")[0]
        is_section = "properties" in _resolve(schema["properties"][top], schema)
        if path == top and is_section:
            sections += ["", f"## `{top}`", "", meaning, "", *table]
            continue
        cells = (f"`{path}`", meaning, unit, f"`{default}`" if default else "", allowed)
        row = "| " + " | ".join(cells) + " |"
        (sections if is_section else lines).append(row)
    return "\n".join(lines + sections).rstrip() + "\n"


def main() -> int:
    """Print ``config/README.md`` for the schema :func:`config.schema_path` finds."""
    import yaml

    from jamshear.pipeline.repo import schema_path

    with open(schema_path(), encoding="utf-8") as fh:
        sys.stdout.write(markdown(yaml.safe_load(fh)))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
