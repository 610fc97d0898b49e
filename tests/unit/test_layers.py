"""What may import what, at module level (docs/architecture.md): the data flows one way.

Imports inside functions are how a room reaches a later one only when asked (a bond law
names its reporter, the CLI loads what a command needs); they are not counted here. The
subprocess test in test_runner_pure.py checks the same for what actually gets loaded.
"""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[2] / "eild_lmp"

#: room -> rooms it must not import at module level
FORBIDDEN = {
    "scene": {"model", "laws", "lammps", "run", "ae", "study", "viz", "image", "cli"},
    "examples": {"model", "laws", "lammps", "run", "ae", "study", "viz", "image", "cli"},
    "model": {"lammps", "run", "ae", "study", "viz", "image", "cli"},
    "laws": {"lammps", "run", "ae", "study", "viz", "image", "cli"},
    "image": {"lammps", "run", "ae", "study", "cli"},
    "ae": {"lammps", "study", "cli"},  # ae.live is the exception, below
    "lammps": {"run", "study", "viz", "image", "cli"},
    "run": {"study", "cli"},
    "viz": {"lammps", "study", "cli"},
    "batch": {"study", "calibration", "cli"},
    "study": {"cli"},
    "labtests": {"lammps", "run", "study", "viz", "cli"},
    "loadings": {"lammps", "run", "ae", "study", "viz", "image", "cli"},
}
#: the only rooms that may import lammps or mpi4py at module level
ENGINE_ROOMS = {"lammps", "ae.live"}


def _room(module: str) -> str:
    parts = module.split(".")[1:]
    if parts[:2] == ["ae", "live"]:
        return "ae.live"
    return parts[0] if parts else ""


def _top_level_imports(path: Path):
    tree = ast.parse(path.read_text())
    for node in tree.body:  # module level only
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names)


def _modules():
    for p in sorted(PKG.rglob("*.py")):
        rel = p.relative_to(PKG.parent).with_suffix("")
        yield ".".join(rel.parts).removesuffix(".__init__"), p


@pytest.mark.parametrize("module,path", list(_modules()), ids=[m for m, _ in _modules()])
def test_module_level_imports_follow_the_layers(module, path):
    room = _room(module)
    forbidden = set() if room == "ae.live" else FORBIDDEN.get(room, set())
    bad = []
    for imp in _top_level_imports(path):
        if imp.split(".")[0] in ("lammps", "mpi4py") and room not in ENGINE_ROOMS:
            bad.append(imp)
        if imp.startswith("eild_lmp.") and _room(imp) != room and _room(imp).split(".")[0] in forbidden:
            bad.append(imp)
    assert not bad, f"{module} ({room}) imports {bad} at module level"


def _all_imports(module: str, path: Path):
    """Modules of the package that ``module`` imports anywhere (in functions too), as module names."""
    tree = ast.parse(path.read_text())
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package
                for _ in range(node.level - 1):
                    up = up.rpartition(".")[0]
                base = f"{up}.{base}" if base else up
            for a in node.names:
                yield f"{base}.{a.name}"
                yield base
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names)


def test_the_import_graph_has_no_cycles_function_local_imports_included():
    """A cycle, even through an import inside a function, is a room reaching back up the flow."""
    mods = dict(_modules())
    edges = {m: set() for m in mods}
    for m, p in mods.items():
        for name in _all_imports(m, p):
            if name in mods and name != m and not m.startswith(name + "."):
                # importing a package's module runs the package's __init__ first: the package
                # itself (`eild_lmp`, for __version__) is not an edge back
                if name != "eild_lmp":
                    edges[m].add(name)
    # depth-first search for a back edge, reporting the cycle it closes
    state, stack, cycles = {}, [], []

    def visit(v):
        state[v] = 1
        stack.append(v)
        for w in sorted(edges[v]):
            if state.get(w) == 1:
                cycles.append(stack[stack.index(w):] + [w])
            elif w not in state:
                visit(w)
        stack.pop()
        state[v] = 2

    for v in sorted(edges):
        if v not in state:
            visit(v)
    assert not cycles, "import cycles:\n" + "\n".join(" -> ".join(c) for c in cycles)


def test_every_lazy_export_of_a_package_resolves():
    """A name a package's __init__ promises (lazy_loader) is found where it says: a moved function
    leaves no stale entry behind."""
    import importlib

    for module, path in _modules():
        if path.name != "__init__.py":
            continue
        pkg = importlib.import_module(module)
        for name in getattr(pkg, "__all__", []):
            assert getattr(pkg, name) is not None, f"{module}.{name}"
