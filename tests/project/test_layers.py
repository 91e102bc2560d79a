"""The packages' layers: the import graph, built from the sources, has no cycle and no import of a higher layer.

Every ``import`` and ``from ... import`` statement counts, at module level, in a function or under
``if TYPE_CHECKING:`` (relative imports resolved); so does, in a module that imports by name
(``importlib.import_module``, ``lazy_exports``), every string constant naming a module (the command
registries, a package's lazy re-exports). The layers, lowest first (README's Layout section):

====  =============================================  ===================================================
rank  packages                                       what
====  =============================================  ===================================================
0     ``fmu_models``                                 the C model, the FMI layer, the builder
1     ``estimators``                                 arrays and a well in, estimates out
2     ``cosim.io``                                   file formats and output paths
3     ``cosim.engine``, ``cosim.scenarios``          blocks and the master; scenario files
4     ``cosim.run``                                  one run: the plant, its blocks, result, files
5     ``cosim.batch``                                many runs: executor, sweeps, network training
6     ``cosim.studies``                              the paper's studies
7     ``cosim`` (its ``__init__``)                   the public names of the suite
8     ``cosim.cli``, ``cosim/__main__.py``           the command line
9     ``tools``                                      developer tools (the README's variable table)
====  =============================================  ===================================================

A module may import modules of its own layer or lower ones; packages of one layer may import each other
as long as the graph stays without cycles.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from pathlib import Path

import pytest
from repo_paths import ROOT

#: Package (dotted prefix) -> its layer's rank; a module takes the rank of its longest matching prefix.
LAYERS = {
    "fmu_models": 0,
    "estimators": 1,
    "cosim.io": 2,
    "cosim.engine": 3,
    "cosim.scenarios": 3,
    "cosim.run": 4,
    "cosim.batch": 5,
    "cosim.studies": 6,
    "cosim": 7,
    "cosim.cli": 8,
    "cosim.__main__": 8,
    "tools": 9,
}

#: The sub-packages of ``cosim``: no module sits beside them but these.
COSIM_MODULES = {"__init__.py", "__main__.py"}


def module_files(root: Path, packages: Iterable[str]) -> dict[str, Path]:
    """Dotted module name -> its source file, for every ``.py`` file under the top-level ``packages`` of ``root``."""
    modules = {}
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            modules[".".join(parts)] = path
    return modules


def _absolute(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    """The absolute name a ``from`` import in ``module`` names (its relative dots resolved)."""
    if not node.level:
        return node.module or ""
    base = module.split(".")
    base = base[: len(base) - node.level + (1 if is_package else 0)]
    return ".".join(base + ([node.module] if node.module else []))


def _string_constants(tree: ast.Module) -> set[str]:
    """Every string constant of a module: the candidates of its lazy exports and command registries."""
    return {node.value for node in ast.walk(tree) if isinstance(node, ast.Constant) and isinstance(node.value, str)}


def _imports_by_name(tree: ast.Module) -> bool:
    """Whether the module imports modules by a name given at run time (``importlib.import_module``, a lazy table)."""
    return any(
        isinstance(node, ast.Attribute)
        and node.attr == "import_module"
        or isinstance(node, ast.Name)
        and node.id == "lazy_exports"
        for node in ast.walk(tree)
    )


def imported(module: str, path: Path, known: Mapping[str, Path]) -> set[str]:
    """The modules of ``known`` that ``module`` (source at ``path``) imports, at any depth of its code."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    is_package = path.name == "__init__.py"
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(module, is_package, node)
            submodules = {f"{base}.{alias.name}" for alias in node.names} & known.keys()  # from package import module
            found.update(submodules)
            if len(submodules) < len(node.names):  # and names the package defines
                found.add(base)
    if _imports_by_name(tree):
        found.update(_string_constants(tree))
    return {name for name in found if name in known and name != module}


def import_graph(root: Path, packages: Iterable[str]) -> dict[str, set[str]]:
    """Module -> the modules it imports, over the top-level ``packages`` of ``root``."""
    known = module_files(root, packages)
    return {module: imported(module, path, known) for module, path in known.items()}


def cycles(graph: Mapping[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted: every import cycle."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in sorted(graph.get(node, ())):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def layer(module: str, layers: Mapping[str, int]) -> int | None:
    """The rank of the longest prefix of ``module`` in ``layers`` (None: the module has no layer)."""
    parts = module.split(".")
    for n in range(len(parts), 0, -1):
        rank = layers.get(".".join(parts[:n]))
        if rank is not None:
            return rank
    return None


def upward_imports(graph: Mapping[str, set[str]], layers: Mapping[str, int]) -> list[str]:
    """Every import of a higher layer, as ``importer (rank) -> imported (rank)``."""
    return [
        f"{module} ({layer(module, layers)}) -> {target} ({layer(target, layers)})"
        for module, targets in sorted(graph.items())
        for target in sorted(targets)
        if layer(target, layers) > layer(module, layers)
    ]


GRAPH = import_graph(ROOT, ("fmu_models", "estimators", "cosim", "tools"))


def test_every_module_has_a_layer():
    assert [module for module in GRAPH if layer(module, LAYERS) is None] == [], "add its package to LAYERS"


def test_no_import_cycle():
    found = cycles(GRAPH)
    assert found == [], "import cycles (break each by moving what both sides share into a lower module):\n" + (
        "\n".join(" <-> ".join(cycle) for cycle in found)
    )


def test_no_layer_imports_a_higher_one():
    found = upward_imports(GRAPH, LAYERS)
    assert found == [], "imports of a higher layer (rank in parentheses):\n" + "\n".join(found)


def test_cosim_has_only_sub_packages():
    loose = sorted(p.name for p in (ROOT / "cosim").glob("*.py") if p.name not in COSIM_MODULES)
    assert loose == [], "cosim/ holds sub-packages only: move these into the one of their concern"


def test_the_graph_sees_function_level_and_relative_imports():
    """The graph holds imports made inside a function and relative ones: those that hid the old cycles."""
    assert "cosim.run.blocks.record_estimators" in GRAPH["cosim.run.simulation"]  # inside a function
    assert "cosim.cli" in GRAPH["cosim.__main__"]
    assert "cosim.cli.run_commands" in GRAPH["cosim.cli"]  # named in the command registry
    assert "cosim.run.simulation" in GRAPH["cosim"]  # a lazy re-export


def _write(root: Path, files: Mapping[str, str]) -> None:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")


@pytest.fixture
def tiny(tmp_path):
    """A two-layer tree: ``low`` (rank 0) and ``high`` (rank 1), ``high.b`` importing ``low.a``."""
    _write(
        tmp_path,
        {"low/__init__.py": "", "low/a.py": "X = 1\n", "high/__init__.py": "", "high/b.py": "from low.a import X\n"},
    )
    return tmp_path


def test_a_clean_tree_passes(tiny):
    graph = import_graph(tiny, ("low", "high"))
    assert graph["high.b"] == {"low.a"}
    assert cycles(graph) == [] and upward_imports(graph, {"low": 0, "high": 1}) == []


def test_a_cycle_through_a_function_level_relative_import_is_found(tiny):
    _write(tiny, {"low/a.py": "def f():\n    from .c import Y\n", "low/c.py": "from low import a\nY = 2\n"})
    assert cycles(import_graph(tiny, ("low", "high"))) == [["low.a", "low.c"]]


def test_an_import_of_a_higher_layer_is_found(tiny):
    _write(tiny, {"low/a.py": "def f():\n    import high.b\n"})
    graph = import_graph(tiny, ("low", "high"))
    assert upward_imports(graph, {"low": 0, "high": 1}) == ["low.a (0) -> high.b (1)"]
