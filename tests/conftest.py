import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))

MINIMAL = textwrap.dedent("""\
    name: test site
    seed: 7
    site:
      width_m: 20
      depth_m: 15
      cell_size_m: 0.5
    terrain:
      n_max: 60
    """)


@pytest.fixture
def write_project(tmp_path):
    """Write YAML text to a file in tmp_path and return its path."""
    def _write(text: str = MINIMAL, name: str = "project.yaml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text), encoding="utf-8")
        return path
    return _write




def with_threads(n, fn, *args, **kwargs):
    """Call fn with Numba limited to n threads, then restore the previous count.

    Skips the test where this machine cannot run n threads, so that a "1 vs 2
    threads" comparison never silently compares 1 with 1.
    """
    import pytest

    from fractscape import _jit
    if n > _jit.max_threads():
        pytest.skip(f"needs {n} threads, NUMBA_NUM_THREADS is {_jit.max_threads()}")
    used = _jit.get_threads()
    try:
        _jit.set_threads(n)
        return fn(*args, **kwargs)
    finally:
        _jit.set_threads(used)


def gltf_validator():
    """The command that runs the Khronos glTF validator (tools/validate_gltf.js via node).

    Installed by `npm ci` (package.json). Missing: skip locally, fail in CI (CI=true).
    """
    import os
    import shutil

    import pytest

    node = shutil.which("node")
    if node and (ROOT / "node_modules" / "gltf-validator").is_dir():
        return [node, str(ROOT / "tools" / "validate_gltf.js")]
    message = "the glTF validator is not installed (run `npm ci` in the repository)"
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(message)
    pytest.skip(message)


def generate_once(tmp_path_factory, name: str, project_text: str) -> Path:
    """Generate ``project_text`` into a fresh folder (for module-scoped fixtures); the output folder."""
    from click.testing import CliRunner

    from fractscape.cli import main

    root = tmp_path_factory.mktemp(name)
    (root / "p.yaml").write_text(project_text)
    result = CliRunner().invoke(main, ["generate", str(root / "p.yaml"), "-o", str(root / "o"), "-q"],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return root / "o"
