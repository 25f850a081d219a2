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
