"""The package python/sphimpact has no import cycle, counting the imports inside functions (which
only hide a cycle from the interpreter, not from the design)."""
import ast
import importlib
import importlib.util
from pathlib import Path

import sphimpact

PACKAGE = Path(sphimpact.__file__).parent


def module_name(path: Path) -> str:
    parts = ("sphimpact",) + path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports, anywhere in its source (ast.walk). ``from X
    import name`` counts as importing X.name when that is a module, else X. A module's parent
    packages, which Python runs first, are not counted as edges: the package ``__init__`` importing
    its submodules would otherwise make every submodule part of a cycle."""
    files = {module_name(p): p for p in PACKAGE.rglob("*.py")}

    def is_module(qualified: str) -> bool:
        # Compiled extensions (sphimpact._core, installed beside the sources or elsewhere by an
        # editable install) are modules too, with no imports of the package's.
        if qualified in files:
            return True
        try:
            return importlib.util.find_spec(qualified) is not None
        except (ImportError, ValueError):
            return False
    graph = {}
    for name, path in files.items():
        is_package = path.name == "__init__.py"
        here = name.split(".") if is_package else name.split(".")[:-1]
        edges = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = here[:len(here) - node.level + 1] if node.level else []
                mod = ".".join(base + (node.module.split(".") if node.module else []))
                targets = [f"{mod}.{a.name}" if is_module(f"{mod}.{a.name}") else mod
                           for a in node.names]
            else:
                continue
            edges.update(t for t in targets if t in files and t != name)
        graph[name] = edges
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state, stack = {}, []

    def visit(u):
        state[u] = "open"
        stack.append(u)
        for v in sorted(graph[u]):
            if state.get(v) == "open":
                return stack[stack.index(v):] + [v]
            if v not in state and (cycle := visit(v)):
                return cycle
        state[u] = "done"
        stack.pop()
        return None

    for u in sorted(graph):
        if u not in state and (cycle := visit(u)):
            return cycle
    return None


def test_graph_sees_function_level_and_relative_imports():
    g = import_graph()
    assert "sphimpact.cases.common.cantilever_model" in g["sphimpact.cases.parkes_beam"]
    assert "sphimpact.cases" in g["sphimpact.cli"]                  # imported inside main()
    assert "sphimpact.theory" in g["sphimpact.cases.common.cantilever_model"]  # from ... import theory
    assert "sphimpact" not in g["sphimpact.beam"]                    # from . import _core: the extension
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


def test_package_import_graph_is_acyclic():
    cycle = find_cycle(import_graph())
    assert cycle is None, " -> ".join(cycle)


def test_cantilever_model_is_a_leaf_of_the_cases():
    g = import_graph()
    cases = {m for m in g if m.startswith("sphimpact.cases.")}
    assert not g["sphimpact.cases.common.cantilever_model"] & (cases - {"sphimpact.cases.common.base",
                                                                        "sphimpact.cases.common.runner"})


def test_cases_is_one_module_a_case_and_a_common_part():
    # Every module directly in cases/ defines cases (CASE) and imports no other case module; what
    # they share lives in cases/common/, which imports no case module.
    import sphimpact.cases as cases_package
    g = import_graph()
    case_modules = {m for m in g if m.startswith("sphimpact.cases.") and m.count(".") == 2
                    and m != "sphimpact.cases.common"}
    common = {m for m in g if m.startswith("sphimpact.cases.common")}
    defined = {c.name for c in cases_package.CASES.values()}
    found = set()
    for m in sorted(case_modules):
        module = importlib.import_module(m)
        here = [v for v in vars(module).values() if isinstance(v, cases_package.Case)]
        assert here, f"{m} defines no case"
        found.update(c.name for c in here)
        assert not g[m] & (case_modules - {m}), f"{m} imports another case module"
    assert found == defined
    for m in common:
        assert not g[m] & case_modules, f"{m} imports a case module"
