"""The import graph of the packages, read from the source (`ast`): one-way, without cycles.

Every ``import`` statement counts, inside functions and under ``TYPE_CHECKING`` too (a cycle
hidden in a function is still a cycle). `msl_env` (the world) imports neither `demonstrators`
nor `learner`; `demonstrators` does not import `learner`; inside `learner` the layers follow the
data flow, observe -> discovery -> act -> loop -> report -> sweep -> cli, never backwards.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("msl_env", "demonstrators", "learner")
LAYERS = (
    "msl_env",
    "demonstrators",
    "learner.seeds",
    "learner.observe",
    "learner.discovery",
    "learner.act",
    "learner.loop",
    "learner.report",
    "learner.sweep",
    "learner.cli",
)
"""Lowest first: a module may import from its own layer and the layers below it."""


def _modules() -> dict[str, Path]:
    out = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """The modules of this tree that `name` imports (``from p import m`` names module p.m if it
    is one, else p)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            targets = [
                f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base
                for alias in node.names
            ]
        else:
            continue
        found |= {t for t in targets if t in MODULES}
    return found - {name}


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _layer(module: str) -> int | None:
    """Index of the layer of `module` (None: the `learner` face, which sits above all)."""
    for index in range(len(LAYERS) - 1, -1, -1):
        layer = LAYERS[index]
        if module == layer or module.startswith(layer + "."):
            return index
    return None


def test_the_graph_is_read_from_every_package() -> None:
    """A guard on the reader itself: the known edges are there."""
    assert "learner.observe.features" in GRAPH["learner.discovery.spec"]
    assert "msl_env.files" in GRAPH["demonstrators.dataset"]
    assert "learner.seeds" in GRAPH["learner.act.training"]
    assert len(MODULES) > 60


def test_no_module_imports_itself_through_a_cycle() -> None:
    state: dict[str, int] = {}  # 1: on the current path, 2: finished
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(GRAPH[node]):
            if state.get(nxt) == 1:
                cycle = [*stack[stack.index(nxt) :], nxt]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(GRAPH):
        if node not in state:
            visit(node)


@pytest.mark.parametrize("module", sorted(m for m in MODULES if _layer(m) is not None))
def test_imports_follow_the_layers(module: str) -> None:
    """`module` imports only its own layer and the layers below; nothing imports the `learner`
    face (it only hands the public API on)."""
    own = _layer(module)
    for target in sorted(GRAPH[module]):
        layer = _layer(target)
        assert layer is not None, f"{module} imports the package face {target}"
        assert layer <= own, f"{module} ({LAYERS[own]}) imports {target} ({LAYERS[layer]})"


@pytest.mark.parametrize(
    "package", ["msl_env", "demonstrators", "learner.observe", "learner.discovery", "learner.act"]
)
def test_every_package_names_its_public_api(package: str) -> None:
    import importlib

    module = importlib.import_module(package)
    exported = getattr(module, "__all__", None)
    assert exported, f"{package} has no __all__"
    assert all(hasattr(module, name) for name in exported)
