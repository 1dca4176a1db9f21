"""The layout is the architecture (docs/architecture.md): which package may import which,
checked on the source with ``ast`` (imports inside functions count too), and every module
imports cleanly, so a command whose module is broken fails here rather than only in the slow
end-to-end tests."""

from __future__ import annotations

import ast
import importlib
import pkgutil
from pathlib import Path

import pytest

import repro

ROOT = Path(repro.__file__).parent

# package -> the repro packages it must never import. The learning core and the worlds know
# nothing of each other; the pipeline never reaches up into a study, the CLI or a front end.
FORBIDDEN = {
    "learning": {"worlds", "envs", "pipeline", "studies", "analysis", "cli", "play", "bench"},
    "worlds": {"learning", "envs", "pipeline", "studies", "analysis", "cli", "play", "bench"},
    "envs": {"pipeline", "studies", "analysis", "cli", "play", "bench"},
    "pipeline": {"studies", "cli", "play", "envs", "bench"},
    "analysis": {"learning", "worlds", "studies", "cli", "play", "envs", "bench"},
    "studies": {"cli", "envs", "bench"},
    "bench": {"cli", "studies", "play", "envs"},
    "play": {"cli", "bench"},
    "schema": {"learning", "worlds", "envs", "pipeline", "studies", "analysis", "cli", "play",
               "bench"},
}


def _package(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[0] == "repro" else None


def _imports(path: Path) -> set[str]:
    """Every ``repro.*`` module a source file imports, absolute or relative."""
    tree = ast.parse(path.read_text(), str(path))
    here = ["repro", *path.relative_to(ROOT).with_suffix("").parts]
    if here[-1] == "__init__":
        here = here[:-1]
    else:
        here = here[:-1]  # a module's relative imports start from its package
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            out.add(name)
            out.update(f"{name}.{a.name}" for a in node.names)
    return {m for m in out if m == "repro" or m.startswith("repro.")}


SOURCES = sorted(p for p in ROOT.rglob("*.py"))


def _owner(path: Path) -> str:
    rel = path.relative_to(ROOT).parts
    return rel[0] if len(rel) > 1 else Path(rel[0]).stem


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_package_imports_what_its_layer_forbids(path):
    owner = _owner(path)
    bad = sorted(m for m in _imports(path) if _package(m) in FORBIDDEN.get(owner, set()))
    assert not bad, f"{path.relative_to(ROOT)} ({owner}) imports {bad}"


def test_the_checker_sees_a_forbidden_import(tmp_path):
    # The rule above must be able to fail: a learning module importing a world is caught,
    # written absolute, relative or inside a function.
    fake = ROOT / "learning" / "_probe_for_architecture_test.py"
    fake.write_text("from ..worlds import make_world\n"
                    "def f():\n    import repro.pipeline.trial\n")
    try:
        found = {_package(m) for m in _imports(fake)}
    finally:
        fake.unlink()
    assert {"worlds", "pipeline"} <= found


MODULES = sorted(m.name for m in pkgutil.walk_packages([str(ROOT)], "repro.")
                 if not m.name.endswith("__main__"))


@pytest.mark.parametrize("name", MODULES)
def test_every_module_imports(name):
    if name.startswith("repro.play") or name.startswith("repro.envs"):
        pytest.importorskip("pygame" if name.startswith("repro.play") else "gymnasium")
    importlib.import_module(name)
