"""What may import what (docs/architecture.md): the data flows one way, and imports follow it.

Every import counts, those inside functions included: a function-local import is still a room
reaching another, and one against the flow is how the cycles of the past came in. The subprocess
test in test_runner_pure.py checks what actually gets loaded.
"""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[2] / "eild_lmp"

#: each room's place in the flow (scene -> specimen -> plan -> deck -> run -> run directory ->
#: analysis -> report); a room imports only rooms of a lower rank. Rooms of one rank do not
#: import each other.
RANKS = {
    # foundations every room may use
    "errors": 0, "": 1,            # "": the package itself (its other names are loaded lazily, by name)
    "_io": 1, "_arrays": 1, "_plugin_sources": 1,
    "config": 1,                    # the strict base of every configuration section
    # pure definitions: bond laws, rock-mechanics formulas, the shipped scene files
    "laws": 2, "labtests": 2, "examples": 2,
    "loadings": 3,                  # one class per loading test (it declares its shapes and keys)
    "scene": 4,                     # the typed scene (accepts the registered bond laws and tests)
    "scene_doc": 5,                 # docs/scene.md from the scene and the tests' keys
    "model": 5,                     # packing, bonds, heterogeneity, specimen
    "image": 6,                     # EILD (its memory guard is the model's)
    "plan": 6,                      # joins scene, specimen, bond law and loading test
    "rundir": 6,                    # the run directory's contract: what writers and readers share
    "ae": 7,                        # event detection and statistics, the analysis of a run directory
    "lammps": 7,                    # deck, engine, reporters (the only LAMMPS users, with ae.live)
    "ae.live": 8,                   # AE reporters inside a run
    "run": 9,                       # the runner: scene -> run directory; reading runs back
    "viz": 10,                      # figures and exports of runs and specimens
    "api": 11,                      # run_scene: a run, then its analysis and figures
    "batch": 12,                    # cases on rank groups, for studies and calibrations
    "study": 13, "calibration": 13,
    "cli": 14, "__main__": 15,
}
#: imports against the ranks that remain, each with its reason (none today)
ALLOWED: dict[tuple[str, str], str] = {}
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


def test_every_room_has_a_rank():
    rooms = {_room(m) for m, _ in _modules()}
    assert rooms <= set(RANKS), f"rooms without a place in the flow: {sorted(rooms - set(RANKS))}"


@pytest.mark.parametrize("module,path", list(_modules()), ids=[m for m, _ in _modules()])
def test_imports_follow_the_flow_function_local_ones_included(module, path):
    room = _room(module)
    mods = dict(_modules())
    bad = []
    for name in set(_all_imports(module, path)):
        if name.split(".")[0] in ("lammps", "mpi4py") and room not in ENGINE_ROOMS and name in _top_level_imports_set(path):
            bad.append(f"{name} (LAMMPS at module level)")
        if name not in mods or name == "eild_lmp":
            continue
        other = _room(name)
        if other == room or (room, other) in ALLOWED:
            continue
        if RANKS.get(other, 99) >= RANKS.get(room, -1):
            bad.append(f"{name} ({other}, rank {RANKS.get(other)})")
    assert not bad, f"{module} ({room}, rank {RANKS.get(room)}) imports against the flow: {sorted(bad)}"


def _top_level_imports_set(path: Path) -> set[str]:
    return set(_top_level_imports(path))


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
