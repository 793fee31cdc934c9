"""The package's layers hold: no import climbs back up, and no module imports itself
back through others.

Layers, top to bottom (docs/architecture.md): cli > report > figures > pipeline >
analysis, engine > the shared modules at the package's top (errors, naming, paper,
progress, provenance). A module may import its own layer or any below it; analysis and
engine are siblings and import neither each other. Every import counts, at module level
or inside a function, ``if TYPE_CHECKING`` ones too: a lazy import is still a dependency.
The graph is read from the source with :mod:`ast`, nothing is imported.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PKG = SRC / "jamshear"
#: the rank of each sub-package; the top-level modules are the shared layer (0)
LAYERS = {"cli": 5, "report": 4, "figures": 3, "pipeline": 2, "analysis": 1, "engine": 1}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {module_name(p): p for p in sorted(PKG.rglob("*.py"))}


def group(mod: str) -> str:
    """The sub-package of a module ('shared' for the top-level ones)."""
    parts = mod.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYERS else "shared"


def rank(mod: str) -> int:
    return LAYERS.get(group(mod), 0)


def _known(name: str) -> str | None:
    """The jamshear module ``name`` is (or is inside), None if not jamshear's."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def imports(mod: str) -> set[tuple[str, int]]:
    """(module imported, line) for every jamshear import in ``mod``."""
    path = MODULES[mod]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    pkg = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
    out = set()
    for node in ast.walk(tree):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                base = ".".join(up + ([node.module] if node.module else []))
            # "from X import y": y may be a module of its own
            names = [
                f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names
            ]
        for n in names:
            known = _known(n)
            if known is not None and known != mod:
                out.add((known, node.lineno))
    return out


def graph() -> dict[str, set[str]]:
    g: dict[str, set[str]] = defaultdict(set)
    for mod in MODULES:
        g[mod] |= {dep for dep, _ in imports(mod)}
    return g


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(g[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(MODULES):
        if v not in index:
            visit(v)
    return out


def test_no_import_climbs_a_layer() -> None:
    bad = [
        f"{mod}:{line} imports {dep} ({group(mod)} -> {group(dep)})"
        for mod in MODULES
        for dep, line in sorted(imports(mod))
        if rank(dep) > rank(mod)
        or (rank(dep) == rank(mod) and group(dep) != group(mod))  # analysis <-> engine
    ]
    assert not bad, "imports that climb the layers:\n" + "\n".join(bad)


def test_no_import_cycle() -> None:
    found = cycles(graph())
    assert not found, "import cycles:\n" + "\n".join(" <-> ".join(c) for c in found)


def test_the_check_sees_what_it_must() -> None:
    """The reader finds lazy, relative and TYPE_CHECKING imports (so that the two tests
    above cannot pass by missing them), and the cycle finder finds a planted circle."""
    deps = {d for d, _ in imports("jamshear.cli")}
    assert "jamshear.cli.engine_commands" in deps  # from jamshear.cli.x import ...
    assert {d for d, _ in imports("jamshear.report.systematics")} >= {
        "jamshear.report.verdict",  # relative: from .verdict import ...
        "jamshear.pipeline.systematics",
    }
    assert "jamshear.engine.protocols" in {d for d, _ in imports("jamshear.cli.engine_commands")}
    planted = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycles_of(planted) == [["a", "b", "c"]]


def _cycles_of(g: dict[str, set[str]]) -> list[list[str]]:
    global MODULES
    saved = MODULES
    MODULES = dict.fromkeys(g, Path())  # type: ignore[assignment]
    try:
        return cycles(defaultdict(set, g))
    finally:
        MODULES = saved
