"""The layout holds: no import cycles, and every import runs down the layers.

Every module of ``sph/``, ``validation/`` and ``workflow/scripts/`` is parsed (``ast``, nothing is
imported), and every import it makes is read, those inside functions too: importing ``a.b.c`` runs
``a``, ``a.b`` and ``a.b.c``, so it depends on all three. From the bottom up: the solver (``sph``)
imports neither ``validation`` nor the workflow; ``validation`` does not import the workflow, nor a
private name of the solver; inside ``validation`` each package imports only from its own layer and
those below it (``LAYERS``), and no two modules import each other, however far round.
"""
import ast
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# validation's layers, bottom up: a module imports only from its own layer and those below it.
# The top-level modules (gridding, surface, metrics, vocabulary) are the ground every package stands on.
LAYERS = ("validation", "validation.foam", "validation.benchmarks", "validation.scoring", "validation.report")
# the report's palette and table builder, which a benchmark's own figures and tables use too
SHARED_UP = {"validation.report", "validation.report.style", "validation.report.tables"}


def module_files(root: Path) -> dict[str, Path]:
    """Dotted name -> file of every module of the project; a workflow script is workflow.scripts.<name>."""
    out = {}
    for folder in ("sph", "validation"):
        for path in sorted((root / folder).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = path
    for path in sorted((root / "workflow" / "scripts").glob("*.py")):
        out[f"workflow.scripts.{path.stem}"] = path
    return out


def _imports(name: str, path: Path):
    """(dotted name, the names it brings in, line) of every import in the module, at any depth."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, [], node.lineno
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[:len(parts) - (node.level - 1)]
                base = ".".join(parts + ([base] if base else []))
            elif name.startswith("workflow.scripts.") and base == "_common":  # the scripts' sys.path
                base = "workflow.scripts._common"
            yield base, [alias.name for alias in node.names], node.lineno


def import_graph(root: Path = ROOT) -> tuple[dict[str, dict[str, int]], dict[str, list]]:
    """{module: {project module it imports: line}} and {module: [(module imported from, name, line)]}."""
    files = module_files(root)
    graph, names = {}, {}
    for name, path in files.items():
        deps, brought = {}, []
        for target, imported, line in _imports(name, path):
            brought += [(target, n, line) for n in imported]
            parts = target.split(".")
            wanted = [".".join(parts[:i]) for i in range(1, len(parts) + 1)]
            wanted += [f"{target}.{n}" for n in imported]
            for w in wanted:
                if w in files and w != name:
                    deps.setdefault(w, line)
        graph[name], names[name] = deps, brought
    return graph, names


def cycles(graph: dict[str, dict]) -> list[list[str]]:
    """Every strongly connected set of two or more modules (Tarjan), each as one cycle through it."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            members = set()
            while True:
                w = stack.pop()
                on.discard(w)
                members.add(w)
                if w == v:
                    break
            if len(members) > 1:
                found.append(_a_cycle(graph, members))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _a_cycle(graph, members) -> list[str]:
    """A path round the strongly connected ``members``, back to where it starts."""
    start = min(members)
    path, seen = [start], {start}
    while True:
        nxt = sorted(w for w in graph[path[-1]] if w in members)
        back = [w for w in nxt if w == start]
        if back and len(path) > 1:
            return path + [start]
        step = next((w for w in nxt if w not in seen), None)
        if step is None:
            return path + [nxt[0]]
        path.append(step)
        seen.add(step)


def _describe(graph, cycle) -> str:
    return " -> ".join(f"{a} (line {graph[a][b]})" for a, b in zip(cycle, cycle[1:])) + f" -> {cycle[-1]}"


def _layer(name: str) -> int:
    return max(i for i, layer in enumerate(LAYERS) if name == layer or name.startswith(layer + "."))


def _edges(graph, source_prefix, target_prefix):
    return [(a, b, line) for a, deps in graph.items() if a == source_prefix or a.startswith(source_prefix + ".")
            for b, line in deps.items() if b == target_prefix or b.startswith(target_prefix + ".")]


GRAPH, NAMES = import_graph()


def test_no_two_modules_import_each_other_however_far_round():
    found = cycles(GRAPH)
    assert not found, "import cycles:\n" + "\n".join(_describe(GRAPH, c) for c in found)


def test_the_solver_imports_neither_validation_nor_the_workflow():
    up = _edges(GRAPH, "sph", "validation") + _edges(GRAPH, "sph", "workflow")
    assert not up, up


def test_validation_never_imports_the_workflow():
    up = _edges(GRAPH, "validation", "workflow")
    assert not up, up


def test_validation_names_no_private_name_of_the_solver():
    """Neither ``from sph.x import _y`` nor ``x._y`` on a solver module it imported."""
    private, files = [], module_files(ROOT)
    for name, brought in NAMES.items():
        if not name.startswith("validation"):
            continue
        private += [(name, f"{module}.{n}", line) for module, n, line in brought
                    if module.split(".")[0] == "sph" and n.startswith("_") and not n.startswith("__")]
        tree = ast.parse(files[name].read_text())
        solver = {a.asname or a.name.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.Import)
                  for a in node.names if a.name.split(".")[0] == "sph"}
        solver |= {a.asname or a.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                   and (node.module or "").split(".")[0] == "sph" for a in node.names}
        private += [(name, f"{node.value.id}.{node.attr}", node.lineno) for node in ast.walk(tree)
                    if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in solver
                    and node.attr.startswith("_") and not node.attr.startswith("__")]
    assert not private, private


def test_each_validation_package_imports_only_from_its_layer_and_below():
    """foam below benchmarks below scoring below report; a benchmark may use the report's palette and
    table builder (``SHARED_UP``), nothing else of it."""
    up = [(a, b, line) for a, b, line in _edges(GRAPH, "validation", "validation")
          if _layer(b) > _layer(a) and b not in SHARED_UP]
    assert not up, up


def test_every_module_has_a_layer_and_every_package_says_what_it_holds():
    for name, path in module_files(ROOT).items():
        if name.startswith("validation"):
            _layer(name)
        if path.name == "__init__.py":
            tree = ast.parse(path.read_text())
            assert ast.get_docstring(tree), f"{path.relative_to(ROOT)}: a package says what it holds"
            # an __init__ that imports its modules would put every one of them in a cycle with it
            assert not [n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))], path


def test_the_check_finds_a_cycle_through_an_import_inside_a_function(tmp_path):
    """The test above would fail on a cycle: two planted modules, one importing the other at the top,
    the other importing it back inside a function, are found, with the lines."""
    for folder in ("sph", "validation", "workflow/scripts"):
        (tmp_path / folder).mkdir(parents=True)
    (tmp_path / "validation" / "__init__.py").write_text('"""validation."""\n')
    (tmp_path / "validation" / "a.py").write_text("from validation.b import f\n")
    (tmp_path / "validation" / "b.py").write_text(textwrap.dedent("""\
        def f():
            from validation import a
            return a
        """))
    (tmp_path / "validation" / "c.py").write_text("from validation import b\n")
    graph, _ = import_graph(tmp_path)
    assert cycles(graph) == [["validation.a", "validation.b", "validation.a"]]
    assert graph["validation.b"]["validation.a"] == 2


def test_docs_layout_lists_every_validation_module_and_no_other():
    """docs/layout.md's tree (one line a module) is the code's: a module added, moved or removed
    shows here until the page says so."""
    listed, stack = set(), []
    for line in (ROOT / "docs" / "layout.md").read_text().splitlines():
        if not line.startswith("    ") or not line.strip():
            continue
        depth = (len(line) - len(line.lstrip()) - 4) // 2
        entry = line.split()[0]
        del stack[depth:]
        if entry.endswith("/"):
            stack.append(entry.rstrip("/"))
        elif entry.endswith(".py"):
            listed.add("/".join(stack + [entry]))
    code = {str(p.relative_to(ROOT)) for p in (ROOT / "validation").rglob("*.py")
            if p.name not in ("__init__.py", "__main__.py")}
    assert listed == code, {"not in docs/layout.md": sorted(code - listed), "not in the code": sorted(listed - code)}
