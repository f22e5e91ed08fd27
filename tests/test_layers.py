"""The packages of granet import only packages of the rows below their own (docs/architecture.md,
"Layers"): plotting above the study, the study above the network science, files above the engine.
Every import counts, including those inside functions."""

import ast
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parents[1] / "src" / "granet"

#: top to bottom, as docs/architecture.md draws them
LAYERS = (
    ("__main__",),
    ("cli",),
    ("figures", "refit", "testing"),
    ("study",),
    ("interop",),
    ("network",),
    ("io",),
    ("dem",),
    ("thresholds", "reproducibility", "provenance", "joblog"),
    ("limits",),
)
ROW = {name: row for row, names in enumerate(LAYERS) for name in names}


def _package(path: Path) -> str:
    part = path.relative_to(SOURCE).parts[0]
    return part.removesuffix(".py")


def _imported_packages(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            modules = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            modules = [node.module]
        else:
            continue
        for module in modules:
            parts = module.split(".")
            if parts[0] == "granet" and len(parts) > 1:
                found.add(parts[1])
    return found


def _modules():
    return [
        p for p in sorted(SOURCE.rglob("*.py")) if p.name != "__init__.py" or p.parent != SOURCE
    ]


def test_every_package_has_a_row():
    packages = {_package(path) for path in _modules()} - {"__init__"}
    assert packages <= set(ROW), sorted(packages - set(ROW))


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SOURCE)))
def test_imports_point_down(path):
    own = _package(path)
    upward = sorted(
        name for name in _imported_packages(path) - {own} if ROW.get(name, -1) <= ROW[own]
    )
    assert not upward, f"{path.relative_to(SOURCE)} imports granet.{upward} (not below its row)"


def test_the_check_sees_an_import_that_points_up(tmp_path):
    module = tmp_path / "probe.py"
    module.write_text("def f():\n    from granet.figures import make_figures\n")
    assert "figures" in _imported_packages(module)
    assert ROW["figures"] < ROW["study"]
