"""The package's layers: each subpackage imports only from the ones before it, and
no module imports itself back through others (no cycle).

Every import counts, also those inside functions and under TYPE_CHECKING: a
lazy import of a later stage is still a back-edge. `python tests/test_layering.py`
prints the layers and the edges between them.
"""

from __future__ import annotations

import ast
import sys
from collections import Counter
from pathlib import Path

import pytest

PACKAGE = "robosim_cli"
ROOT = Path(__file__).resolve().parent.parent / PACKAGE

# Pipeline order. The shared modules at the top of the package (BASE) are the
# base every layer may use.
BASE = ("errors", "numbers", "output", "parallel", "progress")
LAYERS = (
    "<base>",
    "primitives",
    "language",
    "model",
    "sources",
    "kinematics",
    "motion",
    "workspace",
    "importing",
    "simulation",
    "drawing",
    "cli",
)
DATA_PACKAGES = ("grammar", "robots")  # shipped data, imported by name only


def module_name(path: Path, root: Path = ROOT) -> str:
    rel = path.relative_to(root).with_suffix("")
    parts = [PACKAGE, *rel.parts]
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def layer_of(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYERS else "<base>"


def imports_of(path: Path, modules: set[str], root: Path = ROOT) -> set[str]:
    """The package modules `path` imports, anywhere in its body."""
    name = module_name(path, root)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module or ""
            # `from pkg import mod` imports the module pkg.mod when there is one.
            targets = [
                f"{prefix}.{a.name}" if f"{prefix}.{a.name}" in modules else prefix
                for a in node.names
            ]
        else:
            continue
        for t in targets:
            while t and t not in modules:  # `import robosim_cli.cli.app.x` -> the module
                t = t.rpartition(".")[0]
            if t and t.startswith(PACKAGE) and t != name:
                out.add(t)
    return out


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    paths = sorted(root.rglob("*.py"))
    modules = {module_name(p, root) for p in paths}
    return {module_name(p, root): imports_of(p, modules, root) for p in paths}


def back_edges(graph: dict[str, set[str]], layer=layer_of) -> list[str]:
    """Imports from a layer to a later one."""
    rank = {name: i for i, name in enumerate(LAYERS)}
    out = []
    for src, targets in sorted(graph.items()):
        for dst in sorted(targets):
            if rank[layer(dst)] > rank[layer(src)]:
                out.append(f"{src} ({layer(src)}) imports {dst} ({layer(dst)})")
    return out


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Import cycles between modules (Tarjan's strongly connected components).

    A module's import of its own package's __init__ is left out: Python runs the
    package first anyway, and `from . import x` inside a package is not a cycle."""
    edges = {m: {t for t in ts if not m.startswith(t + ".")} for m, ts in graph.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []
    counter = 0
    sys.setrecursionlimit(max(10_000, sys.getrecursionlimit()))

    def visit(v: str) -> None:
        nonlocal counter
        index[v] = low[v] = counter
        counter += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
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
                found.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


GRAPH = import_graph()


def test_every_subpackage_is_a_known_layer():
    subpackages = {p.parent.name for p in ROOT.glob("*/__init__.py")}
    assert subpackages == set(LAYERS[1:]), "add a new subpackage to LAYERS, in pipeline order"


def test_no_layer_imports_a_later_one():
    assert back_edges(GRAPH) == []


def test_no_import_cycle():
    assert cycles(GRAPH) == []


def test_base_modules_import_only_the_base():
    base = [m for m in GRAPH if layer_of(m) == "<base>" and m != PACKAGE]
    assert sorted(m.rpartition(".")[2] for m in base) == sorted(BASE), "the base is BASE"
    for m in base:
        assert all(layer_of(t) == "<base>" for t in GRAPH[m]), (m, GRAPH[m])


def test_function_level_imports_are_seen():
    # cli/fk.py imports the batch reader only inside the command.
    assert "robosim_cli.cli.fk_batch" in GRAPH["robosim_cli.cli.fk"]
    # The Pinocchio layer is reached lazily from cli/options.py.
    assert "robosim_cli.kinematics.layer" in GRAPH["robosim_cli.cli.options"]


def test_the_checks_catch_a_back_edge_and_a_cycle(tmp_path):
    """The checker itself: a lazy import of a later stage and a two-module cycle."""
    pkg = tmp_path / PACKAGE
    for sub in ("language", "model"):
        (pkg / sub).mkdir(parents=True)
        (pkg / sub / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "language" / "a.py").write_text("def f():\n    from ..model import b\n")
    (pkg / "model" / "b.py").write_text("from . import c\n")
    (pkg / "model" / "c.py").write_text("from .b import x\n")
    graph = import_graph(pkg)

    def layer(module: str) -> str:
        parts = module.split(".")
        return parts[1] if len(parts) > 2 else "<base>"

    assert back_edges(graph, layer) == [
        f"{PACKAGE}.language.a (language) imports {PACKAGE}.model.b (model)"
    ]
    assert cycles(graph) == [[f"{PACKAGE}.model.b", f"{PACKAGE}.model.c"]]


HEAVY = ("pinocchio", "trimesh", "yourdfpy", "matplotlib", "manifold3d", "xacro")


def heavy_imports(tmp_path: Path, *args: str) -> list[str]:
    """The heavy libraries loaded by one run of the CLI with `args`."""
    import subprocess

    code = (
        "import sys\n"
        "from robosim_cli.cli import cli\n"
        "try:\n"
        f"    cli({list(args)!r}, standalone_mode=False)\n"
        "finally:\n"
        f"    print(sorted(m for m in {HEAVY!r} if m in sys.modules))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, check=True
    )
    return ast.literal_eval(proc.stdout.strip().splitlines()[-1])


ROBOTS = ROOT.parent / "robots"


@pytest.mark.parametrize(
    ("args", "loaded"),
    [
        (["--help"], []),
        (["compile", str(ROBOTS / "paper_robot.lsp"), "-o", "out.urdf"], []),
        # overlapping primitives: their union's mass needs manifold3d, nothing else
        (["check", str(ROBOTS / "six_axis.lsp")], ["manifold3d"]),
        (["show", str(ROBOTS / "paper_robot.lsp"), "arm4"], []),
        (["fk", str(ROBOTS / "paper_robot.lsp"), "-j", "arm1=45"], ["pinocchio"]),
        (["dyn", str(ROBOTS / "paper_robot.lsp")], ["pinocchio"]),
    ],
    ids=["help", "compile", "check", "show", "fk", "dyn"],
)
def test_heavy_libraries_load_only_in_the_commands_that_need_them(tmp_path, args, loaded):
    assert heavy_imports(tmp_path, *args) == loaded


def main() -> None:
    counts = Counter((layer_of(s), layer_of(d)) for s, ts in GRAPH.items() for d in ts)
    print(f"{len(GRAPH)} modules, {sum(len(t) for t in GRAPH.values())} imports between them")
    for name in LAYERS:
        members = sorted(m for m in GRAPH if layer_of(m) == name)
        uses = sorted({d for (s, d) in counts if s == name and d != name}, key=LAYERS.index)
        print(f"  {name:<11} {len(members):>2} modules; imports from: {', '.join(uses) or '-'}")
    print("back-edges:", back_edges(GRAPH) or "none")
    print("cycles:", cycles(GRAPH) or "none")


if __name__ == "__main__":
    main()
