"""The layer rules of pyproject.toml's import-linter contracts hold, and a wrong import breaks them."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import fractscape
from tests.conftest import ROOT


def lint_imports(package_parent: Path | None = None) -> subprocess.CompletedProcess:
    """Run ``lint-imports`` with the repository's contracts (on ``package_parent``'s copy of fractscape)."""
    command = shutil.which("lint-imports")
    if command is None:
        message = "lint-imports is not installed (pip install -c constraints.txt '.[test]')"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(message)
        pytest.skip(message)
    env = dict(os.environ)
    if package_parent is not None:
        env["PYTHONPATH"] = str(package_parent) + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run([command, "--config", str(ROOT / "pyproject.toml"), "--no-cache"], capture_output=True,
                          text=True, env=env, cwd=package_parent or ROOT, timeout=120)


def test_the_package_keeps_every_layer_contract():
    result = lint_imports()
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Contracts: 6 kept, 0 broken." in result.stdout


@pytest.mark.parametrize("module, wrong_import, contract", [
    ("kernels/slope.py", "from ..pipeline import STAGES", "kernels import nothing of the package"),
    ("io/exr.py", "from ..terrain.stage import TerrainStage", "io imports no feature package"),
    ("config/model.py", "from ..vegetation.species import library", "config imports no feature package"),
    ("analysis/dimension.py", "from ..cli import main", "nothing imports the CLI"),
    ("water/stage.py", "from ..design.shaping import ZonesStage", "no stage imports another stage"),
    ("outputs.py", "from .vegetation.stage import Plants", "outputs and memory import no stage"),
], ids=["kernel", "io", "config", "cli", "stage", "outputs"])
def test_a_wrong_import_breaks_its_contract(tmp_path, module, wrong_import, contract):
    copy = tmp_path / "fractscape"
    shutil.copytree(Path(fractscape.__file__).parent, copy, ignore=shutil.ignore_patterns("__pycache__"))
    target = copy / module
    target.write_text(target.read_text() + f"\n{wrong_import}  # noqa\n")
    result = lint_imports(tmp_path)
    assert result.returncode != 0, result.stdout
    broken = [line for line in result.stdout.splitlines() if "BROKEN" in line]
    assert any(line.startswith(contract) for line in broken), result.stdout


def test_the_suite_tests_the_installed_package():
    """The tests import fractscape from where pip installed it (--import-mode=append), not from the
    checkout, so a module the wheel leaves out fails here; an editable install is the checkout."""
    import json
    from importlib import metadata

    # every fractscape distribution on the path (a build leaves fractscape.egg-info in the checkout)
    editable = any(json.loads(d.read_text("direct_url.json") or "{}").get("dir_info", {}).get("editable")
                   for d in metadata.distributions(name="fractscape"))
    location = Path(fractscape.__file__).resolve().parent
    if editable:
        assert location == ROOT / "fractscape"
    else:
        assert ROOT not in location.parents, f"the tests imported the checkout's fractscape ({location})"
        packaged = {p.relative_to(location).as_posix() for p in location.rglob("*.py")}
        checkout = {p.relative_to(ROOT / "fractscape").as_posix() for p in (ROOT / "fractscape").rglob("*.py")}
        assert checkout <= packaged, f"missing from the installed package: {sorted(checkout - packaged)}"
