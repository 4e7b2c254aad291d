"""The package layering (docs/conventions.md, "Package layering"): every import between meshkit
modules runs downward or within a layer, and no chain of imports comes back to where it started.

The imports are read from the source with :mod:`ast`, so imports inside functions (the lazy
ones that keep ``import meshkit`` light) count as much as those at the top of a module.
"""

import ast
from fnmatch import fnmatchcase
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Source directory -> importable package name (pyproject's package-dir).
PACKAGES = {"meshkit": "meshkit", "cli": "meshkit_cli"}

#: Layers from the bottom up; a module may import modules of its own layer or of a lower one.
#: Patterns are matched against dotted module names (a package is its ``__init__``).
LAYERS = [
    ("base", ["meshkit.errors", "meshkit._optional", "meshkit._options", "meshkit._ahead"]),
    ("kernels", ["meshkit._kernels", "meshkit._kernels.*"]),
    ("construction", ["meshkit.build", "meshkit.triangulate"]),
    ("mesh", ["meshkit.mesh"]),
    ("mesh-level", ["meshkit.geometry", "meshkit.shapes", "meshkit.report", "meshkit.io",
                    "meshkit.io.*"]),
    ("algorithms", ["meshkit.subdivision", "meshkit.subdivision.*", "meshkit.simplify",
                    "meshkit.remesh", "meshkit.texture", "meshkit.bezier"]),
    ("tools", ["meshkit.crossval", "meshkit.interop", "meshkit.batch", "meshkit.viz"]),
    ("api", ["meshkit"]),
    ("cli", ["meshkit_cli", "meshkit_cli.*"]),
    ("entry", ["meshkit.__main__"]),
]

#: Known imports that break the rules, in files this test's author does not own; each entry is
#: (importer, imported). Remove an entry once the import is gone; the test fails on entries
#: that no longer match anything, so the list can only shrink.
ALLOWED = set()


def module_files():
    """{dotted module name: path} of every module of the meshkit and meshkit_cli packages."""
    out = {}
    for src, pkg in PACKAGES.items():
        for path in sorted((ROOT / src).rglob("*.py")):
            parts = list(path.relative_to(ROOT / src).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join([pkg] + parts)] = path
    return out


def imports_of(name, path, known):
    """[(imported module, line)] for every import of a known module in the file, at any depth
    (module level, inside functions, under ``if``/``try``)."""
    is_pkg = path.name == "__init__.py"
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = []

    def add(target, line):
        # the longest known prefix: "meshkit.io.obj.read" -> "meshkit.io.obj"
        parts = target.split(".")
        for i in range(len(parts), 0, -1):
            cand = ".".join(parts[:i])
            if cand in known:
                found.append((cand, line))
                return

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name, node.lineno)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                base = base[:len(base) - (node.level - 1)]
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                add(sub if sub in known else base, node.lineno)
    return found


def import_graph():
    """{importer: {imported: first line}} over the meshkit and meshkit_cli modules."""
    files = module_files()
    graph = {}
    for name, path in files.items():
        edges = graph.setdefault(name, {})
        for target, line in imports_of(name, path, files):
            if target != name:
                edges[target] = min(line, edges.get(target, line))
    return graph


def layer_of(name):
    for rank, (_, patterns) in enumerate(LAYERS):
        if any(fnmatchcase(name, p) for p in patterns):
            return rank
    return None


def upward_edges(graph, allowed=frozenset()):
    """Imports from a lower layer into a higher one: [(importer, imported, line)]."""
    return sorted((a, b, line) for a, targets in graph.items() for b, line in targets.items()
                  if (a, b) not in allowed and layer_of(b) > layer_of(a))


def cycles(graph, allowed=frozenset()):
    """Strongly connected components of more than one module, each as its sorted edge list
    [(importer, imported, line)] (Tarjan's algorithm, iterative)."""
    succ = {a: [b for b in t if (a, b) not in allowed and b in graph] for a, t in graph.items()}
    index, low, on_stack, stack, comps = {}, {}, set(), [], []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, 0)]
        while work:
            v, i = work.pop()
            if i == 0:
                index[v] = low[v] = counter
                counter += 1
                stack.append(v)
                on_stack.add(v)
            if i < len(succ[v]):
                work.append((v, i + 1))
                w = succ[v][i]
                if w not in index:
                    work.append((w, 0))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[v])
            if low[v] == index[v]:
                comp = set()
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    comp.add(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    comps.append(sorted((a, b, graph[a][b]) for a in comp for b in succ[a]
                                        if b in comp))
    return comps


def _describe(edges):
    return "\n".join(f"  {a} -> {b} (line {line})" for a, b, line in edges)


GRAPH = import_graph()


def test_every_module_has_a_layer():
    missing = sorted(m for m in GRAPH if layer_of(m) is None)
    assert not missing, f"modules outside every layer of LAYERS: {missing}"


def test_no_upward_import():
    up = upward_edges(GRAPH, ALLOWED)
    assert not up, ("imports from a lower layer into a higher one (see LAYERS):\n"
                    + _describe([(f"{a} [{LAYERS[layer_of(a)][0]}]", f"{b} "
                                  f"[{LAYERS[layer_of(b)][0]}]", n) for a, b, n in up]))


def test_no_import_cycle():
    found = cycles(GRAPH, ALLOWED)
    assert not found, "import cycles:\n" + "\n\n".join(_describe(c) for c in found)


def test_allow_list_entries_still_match():
    stale = sorted(e for e in ALLOWED if e[1] not in GRAPH.get(e[0], {}))
    assert not stale, f"ALLOWED lists imports that are gone; remove them: {stale}"


def test_the_build_layer_knows_no_mesh():
    """The circle the layering broke: construction and triangulation produce arrays and never
    import the Mesh class (Mesh builds itself from what they return)."""
    for name in ("meshkit.build", "meshkit.triangulate"):
        assert "meshkit.mesh" not in GRAPH[name]


# -- the checker itself, on small made-up packages ---------------------------------------------

def _write(tmp_path, files):
    for rel, text in files.items():
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)


def test_reader_resolves_relative_lazy_and_submodule_imports(tmp_path):
    _write(tmp_path, {
        "meshkit/__init__.py": "from .mesh import Mesh\nfrom . import io\n",
        "meshkit/mesh.py": "def f():\n    if True:\n        from .build import x\n",
        "meshkit/build.py": "import numpy\n",
        "meshkit/io/__init__.py": "",
        "meshkit/io/obj.py": "from ..mesh import Mesh\nfrom .. import errors\n"
                             "import meshkit.build as b\n",
        "meshkit/errors.py": "",
    })
    files = {}
    for path in sorted((tmp_path / "meshkit").rglob("*.py")):
        parts = list(path.relative_to(tmp_path / "meshkit").with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        files[".".join(["meshkit"] + parts)] = path
    got = {n: sorted(t for t, _ in imports_of(n, p, files)) for n, p in files.items()}
    assert got == {
        "meshkit": ["meshkit.io", "meshkit.mesh"],
        "meshkit.build": [],
        "meshkit.errors": [],
        "meshkit.io": [],
        "meshkit.io.obj": ["meshkit.build", "meshkit.errors", "meshkit.mesh"],
        "meshkit.mesh": ["meshkit.build"],
    }


def test_checker_reports_upward_edges_and_cycles():
    graph = {"meshkit.mesh": {"meshkit.build": 3, "meshkit.geometry": 7},
             "meshkit.build": {"meshkit.mesh": 9},
             "meshkit.geometry": {"meshkit.mesh": 1},
             "meshkit.errors": {}}
    assert upward_edges(graph) == [("meshkit.build", "meshkit.mesh", 9),
                                   ("meshkit.mesh", "meshkit.geometry", 7)]
    assert cycles(graph) == [[("meshkit.build", "meshkit.mesh", 9),
                              ("meshkit.geometry", "meshkit.mesh", 1),
                              ("meshkit.mesh", "meshkit.build", 3),
                              ("meshkit.mesh", "meshkit.geometry", 7)]]
    allowed = {("meshkit.build", "meshkit.mesh"), ("meshkit.mesh", "meshkit.geometry")}
    assert upward_edges(graph, allowed) == [] and cycles(graph, allowed) == []


@pytest.mark.parametrize("name,layer", [("meshkit._kernels.qem", "kernels"),
                                        ("meshkit.io.obj", "mesh-level"),
                                        ("meshkit", "api"), ("meshkit_cli.main", "cli")])
def test_layer_patterns(name, layer):
    assert LAYERS[layer_of(name)][0] == layer
