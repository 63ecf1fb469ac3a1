"""The package's import graph: each layer imports only the layers below it, and no module
imports itself back through others. ``python tests/test_layers.py`` prints the picture kept
in docs/architecture.md; a test checks that the picture is the graph."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "quadcurr"
ARCHITECTURE = PACKAGE.parent / "docs" / "architecture.md"

# bottom first; a module belongs to the first layer one of whose names it is or lies under
LAYERS: list[tuple[str, list[str]]] = [
    (
        "base",
        [
            "quadcurr.errors",
            "quadcurr.atomicfiles",
            "quadcurr.configtools",
            "quadcurr.renamed",
            "quadcurr.provenance",
            "quadcurr.runfiles",
            "quadcurr.study",
            "quadcurr.tracking",
            "quadcurr.vehicle",
        ],
    ),
    ("sim", ["quadcurr.sim"]),
    ("task", ["quadcurr.task", "quadcurr.config"]),
    ("envs", ["quadcurr.envs"]),
    ("controllers", ["quadcurr.controllers"]),
    ("export", ["quadcurr.export"]),
    ("evaluation", ["quadcurr.evaluation"]),
    ("reports", ["quadcurr.reports"]),
    ("training", ["quadcurr.training", "quadcurr.bench"]),
    ("commands", ["quadcurr.commands", "quadcurr.cli", "quadcurr.pretrained", "quadcurr"]),
]
PEERS = {("envs", "controllers")}  # one level: neither may import the other


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imports(path: Path, known: set[str]) -> set[str]:
    """The quadcurr modules ``path`` imports anywhere (top level or inside functions)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        found |= {n for n in names if n in known}
    return found


def layer(module: str) -> str:
    for name, prefixes in LAYERS:
        if any(module == p or module.startswith(p + ".") for p in prefixes):
            return name
    raise AssertionError(f"{module} is in no layer: add it to LAYERS")


def graph() -> dict[str, set[str]]:
    found = modules()
    return {m: imports(p, set(found)) - {m} for m, p in found.items()}


def layer_edges() -> set[tuple[str, str]]:
    return {(layer(a), layer(b)) for a, targets in graph().items() for b in targets if layer(a) != layer(b)}


def mermaid() -> str:
    lines = ["```mermaid", "graph BT"]
    lines += [f"    {a} --> {b}" for a, b in sorted(layer_edges(), key=lambda e: (_rank(e[0]), _rank(e[1])))]
    return "\n".join([*lines, "```"])


def _rank(name: str) -> int:
    return [n for n, _ in LAYERS].index(name)


def test_every_import_points_down() -> None:
    upward = []
    for a, targets in graph().items():
        for b in targets:
            la, lb = layer(a), layer(b)
            if _rank(lb) > _rank(la) or (la, lb) in PEERS or (lb, la) in PEERS:
                upward.append(f"{a} ({la}) imports {b} ({lb})")
    assert not upward, "\n".join(upward)


def test_no_module_imports_itself_back() -> None:
    edges = graph()
    cycles = []

    def visit(node: str, path: list[str]) -> None:
        for nxt in edges[node]:
            if nxt in path:
                cycles.append([*path[path.index(nxt) :], nxt])
            elif nxt not in done:
                visit(nxt, [*path, nxt])
        done.add(node)

    done: set[str] = set()
    for start in edges:
        if start not in done:
            visit(start, [start])
    assert not cycles, cycles


def test_the_architecture_picture_is_the_import_graph() -> None:
    assert mermaid() in ARCHITECTURE.read_text(), f"regenerate with: python {Path(__file__).name}"


def test_the_layer_test_sees_an_upward_import(tmp_path: Path) -> None:
    """The checker itself: a sim module that imports training would be caught."""
    known = set(modules())
    planted = tmp_path / "planted.py"
    planted.write_text("def f():\n    from quadcurr.training.stage import StageRun\n")
    assert imports(planted, known) == {"quadcurr.training.stage"}
    assert _rank(layer("quadcurr.training.stage")) > _rank(layer("quadcurr.sim.vector"))


if __name__ == "__main__":
    sys.stdout.write(mermaid() + "\n")
