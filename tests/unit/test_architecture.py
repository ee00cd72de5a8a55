"""The package's shape: imports go down the tree (no cycles, function-level imports counted),
imports inside functions only for heavy dependencies, and folders of at most 12 modules."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import footholds

ROOT = Path(footholds.__file__).parent
PACKAGE = "footholds"
MAX_MODULES_PER_FOLDER = 12

HEAVY = (
    "casadi",
    "mujoco",
    "matplotlib",
    "ray",
    "imageio",
    "pinocchio",
    "example_robot_data",
    "qpsolvers",
    "clarabel",
    "piqp",
    "hppfcl",
    "ndcurves",
    "hpp_bezier_com_traj",
    "hpp_centroidal_dynamics",
    "cvxpy",
    "ecos",
    "PIL",
    "tifffile",
    "rosbags",
    "viser",
    "yourdfpy",
    "fcntl",
    "scipy.optimize",
    "scipy.spatial",
    "scipy.ndimage",
)
"""Third-party modules (or one of their sub-modules: scipy.optimize, scipy.spatial,
scipy.ndimage) slow or large to import, optional, or of one platform (fcntl): imported at their first need. The package's own
modules that import one of them at their top, directly or through others, count as heavy too."""


def _is_heavy(target: str) -> bool:
    """Whether ``target`` is a :data:`HEAVY` module or inside one."""
    return any(target == name or target.startswith(name + ".") for name in HEAVY)


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path):
    """(target module, line, inside a function, the source lines around it) of every import."""
    is_package = path.name == "__init__.py"
    base = name.split(".") if is_package else name.split(".")[:-1]
    tree = ast.parse(path.read_text())
    lines = path.read_text().splitlines()
    functions = [n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]
    inner = {id(n) for f in functions for n in ast.walk(f) if isinstance(n, (ast.Import, ast.ImportFrom))}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                package = base[: len(base) - node.level + 1]
                module = ".".join(package + ([node.module] if node.module else []))
            else:
                module = node.module
            targets = [f"{module}.{a.name}" if f"{module}.{a.name}" in MODULES else module for a in node.names]
        else:
            continue
        context = "\n".join(lines[max(node.lineno - 3, 0) : node.end_lineno])
        for target in targets:
            yield target, node.lineno, id(node) in inner, context


def _graph() -> dict[str, set[str]]:
    return {name: {t for t, *_ in _imports(name, path) if t in MODULES and t != name} for name, path in MODULES.items()}


def _heavy_modules() -> set[str]:
    """The package's modules whose import (at module level, transitively) imports a :data:`HEAVY` one."""
    top_level = {name: {t for t, _, inside, _ in _imports(name, path) if not inside} for name, path in MODULES.items()}
    heavy = {name for name, targets in top_level.items() if any(_is_heavy(t) for t in targets)}
    while True:
        more = {name for name, targets in top_level.items() if name not in heavy and targets & heavy}
        if not more:
            return heavy
        heavy |= more


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of ``graph`` as a list of nodes, or None (depth-first search)."""
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        state[node] = "done"
        stack.pop()
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_no_module_import_cycle_with_function_level_imports_counted():
    assert _cycle(_graph()) is None


def test_no_cycle_between_subpackages():
    def top(name):
        parts = name.split(".")
        return ".".join(parts[:2]) if len(parts) > 1 else name

    packages: dict[str, set[str]] = {}
    for name, targets in _graph().items():
        packages.setdefault(top(name), set()).update(top(t) for t in targets if top(t) != top(name))
    packages.pop(PACKAGE, None)  # the top-level __init__ re-exports from everywhere
    assert _cycle(packages) is None


def test_imports_inside_functions_are_only_for_heavy_dependencies_and_say_so():
    offenders, own_heavy = [], _heavy_modules()
    for name, path in MODULES.items():
        for target, line, inside, context in _imports(name, path):
            if not inside:
                continue
            heavy = _is_heavy(target) or target in own_heavy
            if not heavy or "#" not in context:
                offenders.append(f"{path.relative_to(ROOT)}:{line} {target}")
    assert offenders == []


def test_the_command_line_starts_without_a_heavy_module():
    # `footholds --help`, and every command before its work, load only what the parser needs:
    # a heavy module imported at a module's top on the command line's way is paid by all.
    code = "import sys, footholds.cli; print(' '.join(sys.modules))"
    loaded = set(
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    )
    third_party = [name for name in HEAVY if name.split(".")[0] not in sys.stdlib_module_names]
    assert [name for name in third_party if name in loaded] == []


def test_no_folder_holds_more_than_twelve_modules():
    for folder in [ROOT, *(p for p in ROOT.rglob("*") if p.is_dir() and p.name != "__pycache__")]:
        modules = [p for p in folder.glob("*.py") if p.name != "__init__.py"]
        assert len(modules) <= MAX_MODULES_PER_FOLDER, folder


def test_the_independent_recheck_imports_no_solver():
    solvers = (
        "footholds.feasibility.convex",
        "footholds.feasibility.nonlinear",
        "footholds.feasibility.qp",
        "footholds.feasibility.candidates",
        "clarabel",
        "piqp",
        "casadi",
        "qpsolvers",
        "daqp",
    )
    seen, todo = set(), ["footholds.feasibility.verify"]
    while todo:
        name = todo.pop()
        if name in seen or name not in MODULES:
            continue
        seen.add(name)
        todo += [t for t, *_ in _imports(name, MODULES[name])]
        assert not any(t.startswith(solvers) for t, *_ in _imports(name, MODULES[name])), name
