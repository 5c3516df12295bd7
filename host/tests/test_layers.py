"""The one-way layers of docs/architecture.md: import-linter's contracts in pyproject.toml
hold for the tree, every module of `meeso` has a layer, and the check does fail when a
module imports upward or two modules of a package import each other."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PYPROJECT = REPO / "pyproject.toml"


def lint_imports(root: Path) -> subprocess.CompletedProcess[str]:
    """Run lint-imports on the packages under root (host/meeso, sim/meeso_sim)."""
    exe = Path(sys.executable).with_name("lint-imports")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(root / "host"), str(root / "sim")])}
    return subprocess.run(
        [str(exe), "--config", str(root / "pyproject.toml"), "--no-cache"],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


def layers() -> list[list[str]]:
    config = tomllib.loads(PYPROJECT.read_text())["tool"]["importlinter"]
    (contract,) = [c for c in config["contracts"] if c["type"] == "layers"]
    return [[m.strip() for m in layer.split("|")] for layer in contract["layers"]]


def test_the_tree_keeps_its_layers_and_has_no_cycles() -> None:
    result = lint_imports(REPO)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Contracts: 2 kept, 0 broken." in result.stdout


def test_every_module_of_meeso_has_a_layer() -> None:
    named = {m for layer in layers() for m in layer}
    package = REPO / "host" / "meeso"
    modules = {
        f"meeso.{p.stem if p.is_file() else p.name}"
        for p in package.iterdir()
        if (p.suffix == ".py" and p.stem != "__init__") or (p / "__init__.py").is_file()
    }
    assert modules - named == set(), "give these a layer in pyproject.toml (and architecture.md)"
    assert "meeso_sim" in named


def test_the_simulator_sits_between_the_native_binding_and_the_bench() -> None:
    order = [m for layer in layers() for m in layer]
    assert order.index("meeso.vbench") < order.index("meeso_sim") < order.index("meeso.native")
    assert order.index("meeso.native") < order.index("meeso.device") < order.index("meeso.errors")


@pytest.fixture(scope="module")
def tree_copy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("tree")
    skip = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(REPO / "host" / "meeso", root / "host" / "meeso", ignore=skip)
    shutil.copytree(REPO / "sim" / "meeso_sim", root / "sim" / "meeso_sim", ignore=skip)
    shutil.copy(PYPROJECT, root / "pyproject.toml")
    return root


@pytest.mark.parametrize(
    ("module", "line", "broken"),
    [
        # the device layer reaching up into the CLI
        ("host/meeso/device/protocol.py", "import meeso.cli.main", "meeso.device is not allowed"),
        # the native binding importing the simulator (the simulator sits above it)
        ("host/meeso/native/__init__.py", "import meeso_sim.params", "meeso.native is not allowed"),
        # the simulator importing the virtual bench (a lazy import counts too)
        (
            "sim/meeso_sim/controllers.py",
            "def _f() -> None:\n    import meeso.vbench\n",
            "meeso_sim is not allowed",
        ),
        # the bench and the demo are siblings: neither imports the other
        ("host/meeso/demo.py", "from .vbench import VirtualBench", "meeso.demo is not allowed"),
        # figures and experiments importing each other (even for type checking only)
        (
            "sim/meeso_sim/figures.py",
            "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
            "    from .experiments import ScenarioSpec\n",
            "No cycles are allowed in meeso_sim",
        ),
    ],
)
def test_an_upward_import_or_a_cycle_breaks_the_check(
    tree_copy: Path, module: str, line: str, broken: str
) -> None:
    path = tree_copy / module
    original = path.read_text()
    path.write_text(original + "\n" + line + "\n")
    try:
        result = lint_imports(tree_copy)
    finally:
        path.write_text(original)
    assert result.returncode != 0, result.stdout
    assert broken in result.stdout, result.stdout
