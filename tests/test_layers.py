"""The layer rules of the package, checked on the source: who may import whom, module size, cheap import."""

import ast
import subprocess
import sys

import pytest

from tests.helpers import ROOT

PACKAGES = ("sandbox", "agents")
#: Lines a module may have (the rule is "about 400").
MAX_LINES = 420


def _modules() -> dict[str, ast.Module]:
    out = {}
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            rel = path.relative_to(ROOT).with_suffix("")
            parts = list(rel.parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = ast.parse(path.read_text(), filename=str(path))
    return out


MODULES = _modules()


def _imports(name: str, tree: ast.Module) -> set[str]:
    """Every module ``name`` imports, at module level or inside functions, as absolute names."""
    is_pkg = (ROOT / name.replace(".", "/") / "__init__.py").exists()
    here = name.split(".") if is_pkg else name.split(".")[:-1]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            found.add(mod)
            for a in node.names:  # "from . import geometry" imports a module
                if f"{mod}.{a.name}" in MODULES:
                    found.add(f"{mod}.{a.name}")
    return found


IMPORTS = {name: _imports(name, tree) for name, tree in MODULES.items()}


def _under(mod: str, prefix: str) -> bool:
    return mod == prefix or mod.startswith(prefix + ".")


RULES = [
    # (layer, forbidden imports)
    ("sandbox.core", ("pygame", "pygame_gui", "agents", "sandbox.viewer", "sandbox.cli", "sandbox.session")),
    ("sandbox.viewer", ("agents", "sandbox.cli", "torch")),
    ("sandbox.session", ("agents", "sandbox.cli")),
    ("sandbox.pz_env", ("agents", "sandbox.cli")),
    ("agents", ("pygame", "pygame_gui", "sandbox.viewer", "sandbox.cli", "sandbox.session")),
]


@pytest.mark.parametrize("layer, forbidden", RULES, ids=[r[0] for r in RULES])
def test_layer_imports(layer, forbidden):
    bad = [
        f"{name} imports {mod}"
        for name, mods in IMPORTS.items()
        if _under(name, layer)
        for mod in mods
        if any(_under(mod, f) for f in forbidden)
    ]
    assert not bad, "; ".join(bad)


def test_the_rule_checker_sees_imports_inside_functions():
    tree = ast.parse("def f():\n    from ..viewer import render\n    import pygame\n")
    assert {"sandbox.viewer", "pygame"} <= _imports("sandbox.core.env", tree)


def test_no_import_cycles():
    graph = {
        name: {m for m in mods if m in MODULES and m != name and not name.startswith(m + ".")}
        for name, mods in IMPORTS.items()
    }
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycle = stack[stack.index(nxt) :] + [nxt]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name)


def test_modules_stay_small():
    big = []
    for pkg in PACKAGES:
        for path in (ROOT / pkg).rglob("*.py"):
            n = len(path.read_text().splitlines())
            if n > MAX_LINES:
                big.append(f"{path.relative_to(ROOT)}: {n} lines")
    assert not big, ", ".join(big)


def test_import_sandbox_is_cheap():
    code = (
        "import sys, sandbox, sandbox.cli; "
        "heavy = [m for m in ('pymunk', 'shapely', 'pettingzoo', 'pygame', 'torch', 'matplotlib') if m in sys.modules]; "
        "print(','.join(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "", f"import sandbox loads {out.stdout.strip()}"


def test_top_level_names_load_on_first_use():
    import sandbox

    assert sandbox.CoverageEnv.__name__ == "CoverageEnv"
    assert callable(sandbox.parallel_env) and callable(sandbox.env)
    with pytest.raises(AttributeError):
        sandbox.no_such_name  # noqa: B018
