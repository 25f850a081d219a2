"""The layers of brakelib: the generic dynamics toolkit knows nothing of the brake, and the
studies and design tools of the brake know nothing of the book or the command line."""
import pkgutil
import subprocess
import sys

import pytest

import brakelib.design
import brakelib.dynamics
import brakelib.studies

DYNAMICS = sorted(f"brakelib.dynamics.{m.name}" for m in pkgutil.iter_modules(brakelib.dynamics.__path__))
ABOVE = ("brakelib.model", "brakelib.studies", "brakelib.design", "brakelib.book", "brakelib.cli")
STUDIES = sorted(f"brakelib.{pkg.__name__.split('.')[-1]}.{m.name}" for pkg in (brakelib.studies, brakelib.design)
                 for m in pkgutil.iter_modules(pkg.__path__))
ABOVE_STUDIES = ("brakelib.book", "brakelib.cli")


def _loaded(module, prefixes):
    code = (f"import sys, {module}\n"
            f"print('\\n'.join(m for m in sys.modules if m.startswith({prefixes!r})))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    return [m for m in out.stdout.split() if m]


def test_the_dynamics_modules_are_found():
    assert {"brakelib.dynamics.integrate", "brakelib.dynamics.lyapunov", "brakelib.dynamics.continuation"} <= \
        set(DYNAMICS)


@pytest.mark.parametrize("module", DYNAMICS)
def test_importing_a_dynamics_module_loads_no_brake_module(module):
    loaded = _loaded(module, ABOVE)
    assert not loaded, f"{module} loads {loaded}"


@pytest.mark.parametrize("module", STUDIES)
def test_importing_a_study_loads_neither_the_book_nor_the_command_line(module):
    loaded = _loaded(module, ABOVE_STUDIES)
    assert not loaded, f"{module} loads {loaded}"


def test_the_check_can_fail():
    # the same probes on modules that do import what they look for report it
    assert "brakelib.model.presets" in _loaded("brakelib.studies.maps", ABOVE)
    assert "brakelib.cli.core" in _loaded("brakelib.cli.explore_state", ABOVE_STUDIES)


def test_the_readme_layout_names_every_module():
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    text = (root / "README.md").read_text()
    block = text.split("## Layout", 1)[1].split("```")[1]
    # each package's paragraph runs from its "brakelib/<pkg>/" to the next top-level entry
    parts = re.split(r"^(\S+/)\s", block, flags=re.M)
    paragraphs = {parts[i].rstrip("/"): parts[i + 1] for i in range(1, len(parts) - 1, 2)}
    for pkg in ("model", "dynamics", "design", "studies", "book", "cli"):
        para = paragraphs[f"brakelib/{pkg}"]
        words = set(re.findall(r"[A-Za-z_0-9]+", para))
        modules = {m.stem for m in (root / "brakelib" / pkg).glob("*.py") if not m.stem.startswith("__")}
        missing = sorted(modules - words)
        assert not missing, f"README layout: brakelib/{pkg}/ does not name {missing}"


#: import cycles among brakelib's modules counting imports inside functions too, other
#: than these (the list may only shrink): periodic_orbit(method="collocation") imports
#: collocation, which imports continuation, which imports orbits (its modules are being
#: edited elsewhere; issue 16)
KNOWN_CYCLES = [
    {"brakelib.dynamics.collocation", "brakelib.dynamics.continuation", "brakelib.dynamics.normal_forms",
     "brakelib.dynamics.orbits"},
]


def _import_graph(top_level_only: bool) -> dict:
    """Module -> the brakelib modules it imports (``from pkg import sub`` is an import of
    pkg.sub, not of pkg's __init__, which every submodule runs anyway)."""
    import ast
    from pathlib import Path

    root = Path(brakelib.dynamics.__file__).resolve().parents[1]
    paths = {".".join(p.relative_to(root.parent).with_suffix("").parts).removesuffix(".__init__"): p
             for p in root.rglob("*.py")}
    graph = {}
    for mod, path in paths.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        deps = set()
        for node in tree.body if top_level_only else ast.walk(tree):
            if isinstance(node, ast.Import):
                deps |= {a.name for a in node.names if a.name in paths}
            elif isinstance(node, ast.ImportFrom) and node.module in paths and node.level == 0:
                subs = {f"{node.module}.{a.name}" for a in node.names} & paths.keys()
                deps |= subs if subs else {node.module}
        graph[mod] = deps - {mod}
    return graph


def _cycles(graph: dict) -> list:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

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
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(comp)

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle_among_brakelib_modules():
    assert _cycles(_import_graph(top_level_only=True)) == []
    cycles = _cycles(_import_graph(top_level_only=False))
    new = [sorted(c) for c in cycles if c not in KNOWN_CYCLES]
    assert not new, f"import cycles (counting imports inside functions): {new}"
    stale = [sorted(c) for c in KNOWN_CYCLES if c not in cycles]
    assert not stale, f"no longer a cycle, remove from KNOWN_CYCLES: {stale}"


def test_the_cycle_check_can_fail():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [{"a", "b", "c"}]
