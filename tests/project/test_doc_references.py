"""Every name the documentation gives resolves: the Sphinx roles (``:func:``, ``:class:``, ...), the
dotted names of the packages in double backticks, and the class names (with a member or not) in double
backticks, of every docstring of the packages, the tests and the benchmarks; the dotted names,
repository paths and options in backticks in README.md and docs/*.md; and the names the README lists
after ``from cosim import ...`` and ``from estimators import ...``."""

from __future__ import annotations

import ast
import builtins
import importlib
import re
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

import pytest
from repo_paths import ROOT

PACKAGES = ("cosim", "estimators", "fmu_models")
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
ROLE = re.compile(r":(?:py:)?(?:func|class|mod|meth|data|attr|exc|obj|const):`([^`]+)`")
DOTTED = re.compile(r"``((?:cosim|estimators|fmu_models)(?:\.\w+)+)``")
#: A class name, or a member of one, in double backticks (as ``BitReconstructor.reconstruct``).
CLASS_NAME = re.compile(r"``([A-Z][A-Za-z0-9]*[a-z][A-Za-z0-9]*(?:\.\w+)*)``")
#: Names in double backticks that are not Python names, and what they are.
NOT_PYTHON = {
    "cosim.fmu": "the name of the FMU block's logger (logging.getLogger)",
    "DrillString.fmu": "the FMU's file name",
}


def _attribute(owner: object, name: str) -> object:
    """``owner.name``, or a dataclass field / annotated / ``self.name = ...`` attribute of the class ``owner``."""
    try:
        return getattr(owner, name)
    except AttributeError:
        if isinstance(owner, type) and (
            name in getattr(owner, "__annotations__", {}) or name in _self_attributes(owner)
        ):
            return None
        raise


def _self_attributes(cls: type) -> set[str]:
    """The names a class's methods assign as ``self.name`` (fitted attributes such as ``filter_``)."""
    import inspect
    import textwrap

    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    except (OSError, TypeError):
        return set()
    return {
        t.attr
        for n in ast.walk(tree)
        if isinstance(n, ast.Assign | ast.AnnAssign)
        for target in (n.targets if isinstance(n, ast.Assign) else [n.target])
        for t in (target.elts if isinstance(target, ast.Tuple) else [target])
        if isinstance(t, ast.Attribute) and isinstance(t.value, ast.Name) and t.value.id == "self"
    }


def resolves(target: str, *scopes: object) -> bool:
    """Whether ``target`` (``~`` and leading dots stripped) names an object: an absolute ``pkg.mod.attr`` by
    import, a relative one as an attribute path of one of ``scopes`` (the docstring's class, its module)."""
    parts = target.lstrip("~.").split(".")
    if parts[0] in PACKAGES:
        for i in range(len(parts), 0, -1):
            try:
                owner = importlib.import_module(".".join(parts[:i]))
            except ImportError:
                continue
            return _walk(owner, parts[i:])
        return False
    return any(scope is not None and _walk(scope, parts) for scope in scopes)


def _walk(owner: object, parts: list[str]) -> bool:
    try:
        for name in parts:
            owner = _attribute(owner, name)
    except AttributeError:
        return False
    return True


def _sources() -> Iterator[tuple[str, Path]]:
    """(module name, path) of every Python file of the packages, the tests and the benchmarks."""
    for folder in (*PACKAGES, "tests", "benchmarks"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            if path.name != "__main__.py":  # running it is the command line
                yield ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__"), path


def _docstrings(tree: ast.Module) -> Iterator[tuple[str | None, str]]:
    """(name of the enclosing class or None, docstring) of the module, its classes and functions."""

    def walk(node: ast.AST, cls: str | None) -> Iterator[tuple[str | None, str]]:
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            cls = node.name if isinstance(node, ast.ClassDef) else cls
            doc = ast.get_docstring(node, clean=False)
            if doc:
                yield cls, doc
        for child in ast.iter_child_nodes(node):
            yield from walk(child, cls)

    yield from walk(tree, None)


def _defined(body: list[ast.stmt]) -> SimpleNamespace:
    """The names a script or a test file defines at its top level (classes with their members), read from
    its source: such files are not imported here."""
    names: dict[str, object] = {}
    for node in body:
        if isinstance(node, ast.ClassDef):
            names[node.name] = _defined(node.body)
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            names[node.name] = SimpleNamespace()
        elif isinstance(node, ast.Assign | ast.AnnAssign):
            names |= {
                t.id: None
                for t in (node.targets if isinstance(node, ast.Assign) else [node.target])
                if isinstance(t, ast.Name)
            }
        elif isinstance(node, ast.Import | ast.ImportFrom):
            names |= {(alias.asname or alias.name).split(".")[0]: None for alias in node.names}
    return SimpleNamespace(**names)


def docstring_references() -> list[tuple[str, str, tuple[object, ...]]]:
    """(module, reference, the scopes a relative reference resolves in) of every role and dotted name in every
    docstring: the enclosing class and the module (imported for the packages, read for tests and scripts),
    the packages, the builtins."""
    packages = tuple(importlib.import_module(p) for p in PACKAGES)
    out = []
    for module, path in _sources():
        tree = ast.parse(path.read_text())
        scope = importlib.import_module(module) if module.split(".")[0] in PACKAGES else _defined(tree.body)
        for cls, doc in _docstrings(tree):
            names = [m.group(1) for m in ROLE.finditer(doc)]
            names += [
                m.group(1)
                for pattern in (DOTTED, CLASS_NAME)
                for m in pattern.finditer(doc)
                if m.group(1) not in NOT_PYTHON
            ]
            scopes = (getattr(scope, cls, None) if cls else None, scope, *packages, builtins)
            out += [(module, re.sub(r"^.*<(.+)>$", r"\1", name).strip(), scopes) for name in names]
    return out


def test_every_docstring_reference_resolves():
    references = docstring_references()
    assert len(references) > 100, "the scan found too few references: is the pattern broken?"
    broken = [f"{module}: {name}" for module, name, scopes in references if not resolves(name, *scopes)]
    assert not broken, broken


@pytest.mark.parametrize(
    "name, ok",
    [
        ("estimators.swd._Arrivals.scan", False),
        ("estimators.well.PAPER_ROCKS", False),
        ("cosim.studies.run_table3", True),
        ("estimators.reconstruction.BitReconstructor.filter_", True),
        ("estimators.swd_fit.scan", True),
        ("RecursiveDirectEstimator.update", False),
    ],
)
def test_the_resolver_tells_a_broken_reference(name, ok):
    import cosim.engine.adapters as adapters

    assert resolves(name, adapters) is ok


def _backticked(text: str) -> list[str]:
    return re.findall(r"(?<!`)`([^`\n]+)`(?!`)", text)


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_dotted_name_in_the_docs_resolves(doc):
    names = [t for t in _backticked(doc.read_text()) if re.fullmatch(r"(cosim|estimators|fmu_models)(\.\w+)+", t)]
    broken = [name for name in names if not resolves(name)]
    assert not broken, f"{doc.name}: {broken}"


#: A cited section of a document: ``docs/model.md, "Noise"``, ``[decisions.md](decisions.md), "Depth step"``.
SECTION_CITATION = re.compile(r"\b(\w+)\.md\)?,?\s+\"([^\"]+)\"")


def _section_names(doc: Path) -> list[str]:
    """The names a citation of ``doc`` may give: its headings and its bold paragraph labels (``**Name.**``)."""
    text = doc.read_text()
    headings = [line.lstrip("#").strip() for line in text.splitlines() if line.startswith("#")]
    return headings + re.findall(r"\*\*([^*]+?)\.?\*\*", text)


def section_citations() -> list[tuple[str, str, str]]:
    """(citing file, cited document, cited name) of every section citation in the documents, the packages'
    sources (Python, C, the embedded scenarios), the tests and the benchmarks."""
    suffixes = {".py", ".c", ".h", ".toml"}
    files = [
        *DOCS,
        *(
            path
            for folder in (*PACKAGES, "tests", "benchmarks")
            for path in sorted((ROOT / folder).rglob("*"))
            if path.suffix in suffixes
        ),
    ]
    return [
        (str(path.relative_to(ROOT)), m.group(1), _one_line(m.group(2)))
        for path in files
        for m in SECTION_CITATION.finditer(path.read_text())
        if (ROOT / "docs" / f"{m.group(1)}.md").exists()
    ]


def _one_line(name: str) -> str:
    """A name broken over lines of a comment (`` * `` in C, ``#`` or ``#:`` in Python) as one line."""
    return " ".join(re.sub(r"\n\s*(?:\*|#:?)?", " ", name).split())


def test_every_cited_section_exists():
    """A citation names the start of a heading or a bold paragraph label of the document it cites."""
    citations = section_citations()
    assert len(citations) > 20, "the scan found too few citations: is the pattern broken?"
    names = {doc: _section_names(ROOT / "docs" / f"{doc}.md") for doc in {doc for _, doc, _ in citations}}
    broken = [
        f"{where}: {doc}.md, {name!r}"
        for where, doc, name in citations
        if not any(section.startswith(name) for section in names[doc])
    ]
    assert not broken, broken


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_repository_path_in_the_docs_exists(doc):
    roots = (*PACKAGES, "docs", "tests", "benchmarks", ".ci")
    paths = {
        m.group(0)
        for t in _backticked(doc.read_text())
        for m in [re.match(rf"(?:{'|'.join(map(re.escape, roots))})/[\w./-]*", t)]
        if m
    }
    missing = sorted(p for p in paths if not (ROOT / p.rstrip("/.")).exists())
    assert not missing, f"{doc.name}: {missing}"


def readme_import_lists() -> dict[str, list[str]]:
    """The README's paragraphs "`from PKG import ...` gives (`a`, `b`, ...)": PKG -> the names after it."""
    text = (ROOT / "README.md").read_text()
    parts = re.split(r"`from (\w+) import \.\.\.`", text)
    lists: dict[str, list[str]] = {}
    for package, segment in zip(parts[1::2], parts[2::2], strict=True):
        paragraph = re.split(r"\n\s*\n|`from \w+ import", segment)[0]
        lists[package] = [t for t in _backticked(paragraph) if t.isidentifier()]
    return lists


def test_every_name_the_readme_lists_imports():
    lists = readme_import_lists()
    assert set(lists) >= {"cosim", "estimators"}, lists
    missing = [
        f"{package}.{name}"
        for package, names in lists.items()
        for name in names
        if not hasattr(importlib.import_module(package), name)
    ]
    assert not missing, missing
    assert all(len(names) > 5 for names in lists.values()), lists


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_option_of_a_script_the_docs_name_exists(doc):
    """``benchmarks/NAME.py --option`` in backticks: the script defines the option."""
    unknown = []
    for span in _backticked(doc.read_text()):
        script = re.search(r"\b(benchmarks/\w+\.py)\b(.*)", span)
        if script:
            source = (ROOT / script.group(1)).read_text()
            unknown += [
                f"{script.group(1)} {option}"
                for option in re.findall(r"(?<!\S)--[\w-]+", script.group(2))
                if f'"{option}"' not in source
            ]
    assert not unknown, f"{doc.name}: {unknown}"


def _command_line_options() -> set[str]:
    """Every option of every drillcosim subcommand, and of the benchmark scripts."""
    import argparse

    from cosim.cli import parser

    def options(p: argparse.ArgumentParser) -> set[str]:
        found = set(p._option_string_actions)
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub in action.choices.values():
                    found |= options(sub)
        return found

    top = parser()
    found = options(top)
    for action in top._actions:
        if isinstance(action, argparse._SubParsersAction):
            found |= {o for name in action.choices for o in options(parser([name]))}
    for script in (ROOT / "benchmarks").glob("*.py"):
        found |= set(re.findall(r"""["'](--[\w-]+)["']""", script.read_text()))
    return found


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_option_the_docs_name_exists(doc):
    """A span that starts with an option (`--pair torsion`) names an option of a command or a script."""
    known = _command_line_options()
    unknown = sorted(
        {span.split()[0].split("=")[0] for span in _backticked(doc.read_text()) if re.match(r"--\w", span)} - known
    )
    assert not unknown, f"{doc.name}: {unknown}"
