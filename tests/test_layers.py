"""The package's layers: no import cycles (module- or function-level) and imports only downwards."""
import ast
from pathlib import Path

import pytest

import mctd

PACKAGE = Path(mctd.__file__).parent
# (importing layer, layers it must not import): the model layer knows no task, tasks know no
# planner, planners know no evaluation, evaluation primitives know no notebook section; nothing in
# the library imports the notebooks' helpers.
FORBIDDEN = [
    ("mctd.diffusion", ("mctd.tasks", "mctd.planners", "mctd.eval", "mctd.checkpoints")),
    ("mctd.visual", ("mctd.tasks", "mctd.planners", "mctd.eval", "mctd.sections", "mctd.performer")),
    ("mctd.tasks", ("mctd.planners", "mctd.eval", "mctd.checkpoints", "mctd.performer", "mctd.expert")),
    ("mctd.performer", ("mctd.planners", "mctd.eval", "mctd.sections")),
    ("mctd.expert", ("mctd.tasks", "mctd.planners", "mctd.eval", "mctd.sections", "mctd.diffusion")),
    ("mctd.planners", ("mctd.eval", "mctd.checkpoints", "mctd.sections")),
    ("mctd.eval", ("mctd.sections",)),
    ("mctd", ("mctd.notebook", "mctd.__main__")),
]


def module_files(root: Path) -> dict[str, Path]:
    """{dotted module name: file} for the package at `root`."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def import_statements(name: str, path: Path):
    """(module, imported names, line) for every import in the file, function-level ones included;
    relative imports made absolute."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            yield from ((a.name, [], node.lineno) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            parts = package.split(".")
            base = ".".join(parts[: len(parts) - node.level + 1]) if node.level else ""
            yield ".".join(x for x in (base, node.module) if x), [a.name for a in node.names], node.lineno


def import_graph(root: Path) -> dict[str, dict[str, str]]:
    """{module: {imported package module: 'file:line' of the import}} for every module under the
    package at `root`; an imported name that is a submodule (`from mctd.diffusion import
    checkpoint`) counts as that submodule."""
    files = module_files(root)
    graph = {}
    for name, path in files.items():
        edges = graph[name] = {}
        for module, names, line in import_statements(name, path):
            for target in [f"{module}.{n}" if f"{module}.{n}" in files else module for n in names] or [module]:
                if target in files and target != name:
                    edges.setdefault(target, f"{path.relative_to(root.parent)}:{line}")
    return graph


def find_cycle(graph: dict[str, dict[str, str]]) -> list[str] | None:
    """One import cycle [a, b, ..., a], or None."""
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in graph.get(node, {}):
            if state.get(nxt) == "open":
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        state[node] = "done"
        stack.pop()
        return None

    return next((c for n in sorted(graph) if n not in state and (c := visit(n))), None)


def within(module: str, layer: str) -> bool:
    return module == layer or module.startswith(layer + ".")


def violations(graph, forbidden=FORBIDDEN) -> list[str]:
    return [f"{where}: {src} imports {dst} ({layer} must not import {', '.join(banned)})"
            for layer, banned in forbidden for src, edges in sorted(graph.items()) if within(src, layer)
            for dst, where in edges.items() if any(within(dst, b) for b in banned)]


@pytest.fixture(scope="module")
def graph():
    return import_graph(PACKAGE)


def test_the_package_has_no_import_cycle(graph):
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(
        f"{a} ({graph[a][b]})" for a, b in zip(cycle, cycle[1:])) + f" -> {cycle[-1]}"


def package_graph(graph: dict[str, dict[str, str]]) -> dict[str, dict[str, str]]:
    """The module graph collapsed to mctd's first-level packages and modules (mctd.tasks.cubes ->
    mctd.tasks); imports inside one package are dropped."""
    def top(module):
        return ".".join(module.split(".")[:2])

    out = {}
    for src, edges in graph.items():
        for dst, where in edges.items():
            if top(src) != top(dst):
                out.setdefault(top(src), {}).setdefault(top(dst), where)
    return out


def test_packages_have_no_import_cycle_between_them(graph):
    packages = package_graph(graph)
    cycle = find_cycle(packages)
    assert cycle is None, "package cycle: " + " -> ".join(
        f"{a} ({packages[a][b]})" for a, b in zip(cycle, cycle[1:])) + f" -> {cycle[-1]}"


def test_layers_import_only_downwards(graph):
    assert violations(graph) == []


def test_networks_are_built_in_one_place_and_config_is_plain_data(graph):
    transformer, unet = "mctd.diffusion.transformer", "mctd.diffusion.unet"
    assert unet not in graph[transformer] and transformer not in graph[unet]
    assert [m for m, edges in graph.items() if transformer in edges and unet in edges] == ["mctd.diffusion.networks"]
    reach, todo = set(), ["mctd.config"]  # mctd.config and everything it imports, transitively
    while todo:
        module = todo.pop()
        reach.add(module)
        todo += [m for m in graph[module] if m not in reach]
    files = module_files(PACKAGE)
    with_torch = sorted(m for m in reach if any(module.split(".")[0] == "torch"
                                                for module, _, _ in import_statements(m, files[m])))
    assert with_torch == [], f"mctd.config imports torch through {with_torch}"


def test_the_checks_catch_a_hidden_cycle_and_an_upward_import(tmp_path):
    pkg = tmp_path / "mctd"
    (pkg / "diffusion").mkdir(parents=True)
    (pkg / "tasks").mkdir()
    for init in (pkg, pkg / "diffusion", pkg / "tasks"):
        (init / "__init__.py").write_text("")
    (pkg / "diffusion" / "a.py").write_text("def f():\n    from mctd.diffusion import b\n")
    (pkg / "diffusion" / "b.py").write_text("from . import a\nfrom mctd.tasks.t import T\n")
    (pkg / "tasks" / "t.py").write_text("T = 1\n")
    fake = import_graph(pkg)
    assert find_cycle(fake) == ["mctd.diffusion.a", "mctd.diffusion.b", "mctd.diffusion.a"]
    assert violations(fake) == ["mctd/diffusion/b.py:2: mctd.diffusion.b imports mctd.tasks.t (mctd.diffusion must "
                                "not import mctd.tasks, mctd.planners, mctd.eval, mctd.checkpoints)"]


def test_presets_load_in_a_process_without_torch():
    import subprocess
    import sys

    code = ("import sys; sys.modules['torch'] = None\n"  # any `import torch` now fails
            "from mctd.config import load_preset, preset_names\n"
            "assert 'cpu' in preset_names() and load_preset('cpu').train.steps > 0\n"
            "assert 'torch' not in [m for m in sys.modules if sys.modules[m] is not None]\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=PACKAGE.parent)
    assert done.returncode == 0, done.stderr
