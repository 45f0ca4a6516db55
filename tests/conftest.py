import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))

#: a small project that every stage runs on: site plan (zones, a building, an entrance), layered
#: terrain (Mandelbrot, Perlin, diamond-square, thermal relaxation), water with ripple frames,
#: paths, materials, vegetation, the design checks
EVERY_STAGE = textwrap.dedent("""\
    name: every stage
    seed: 5
    site: {width_m: 30, depth_m: 24, cell_size_m: 0.5}
    terrain:
      method: layered
      h_min_m: 0.0
      h_max_m: 3.0
      layers:
        - {method: mandelbrot, wavelength_m: 24, weight: 1.0}
        - {method: perlin, wavelength_m: 8, weight: 0.5}
        - {method: diamond_square, wavelength_m: 12, weight: 0.5}
      post:
        - {op: thermal, talus_deg: 30}
    water:
      frames: true
      bodies:
        - {name: pond, area_m2: 16}
    buildings:
      - {name: house, polygon: [[24, 18], [28, 18], [28, 22], [24, 22]]}
    entrances:
      - {name: gate, point: [0, 12]}
    zones:
      - {name: lawn, function: leisure, polygon: [[2, 2], [14, 2], [14, 10], [2, 10]]}
      - {name: wood, function: ecological, polygon: [[16, 2], [28, 2], [28, 16], [16, 16]]}
    """)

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


@pytest.fixture(scope="session")
def shipped_runs(tmp_path_factory):
    """Every shipped config generated once per session, through the CLI as a user runs it:
    {stem: (output folder, CliRunner result)}. The golden checks and the reader checks share
    these runs instead of generating each community twice."""
    from click.testing import CliRunner

    from fractscape.cli import main

    root = tmp_path_factory.mktemp("shipped")
    runs = {}
    for config in CONFIGS:
        out = root / config.stem
        result = CliRunner().invoke(main, ["generate", str(config), "-o", str(out), "-q"], catch_exceptions=False)
        runs[config.stem] = (out, result)
    return runs


#: the cold-compile run of ``cold_generate``, started beside the tests (``pytest_collection_modifyitems``)
_COLD: dict = {}


def _cold_run(root: Path) -> None:
    """``EVERY_STAGE`` generated in a fresh process with an empty kernel cache, then again on the
    cache it filled (what ``cold_generate`` returns); an exception is kept for the fixture to raise."""
    import json
    import os
    import subprocess
    import sys

    from fractscape.benchmark import cold_start

    try:
        (root / "p.yaml").write_text(EVERY_STAGE)
        cold = cold_start(root / "p.yaml", cache_dir=root / "cache", out_dir=root / "o0")
        env = dict(os.environ, NUMBA_CACHE_DIR=str(root / "cache"))
        subprocess.run([sys.executable, "-m", "fractscape", "generate", str(root / "p.yaml"), "-o", str(root / "o1"),
                        "-q"], check=True, capture_output=True, timeout=900, env=env)
        _COLD["result"] = {"cold": cold, "first": json.loads((root / "o0" / "report.json").read_text()),
                           "warm": json.loads((root / "o1" / "report.json").read_text()), "cache": root / "cache"}
    except BaseException as exc:            # noqa: BLE001 - handed to the fixture, raised there
        _COLD["error"] = exc


def pytest_collection_modifyitems(session, config, items):
    """Start the suite's one cold compile (a fresh process, about a minute) as soon as a selected
    test needs it, in a thread that waits on it: it takes the core the in-process tests leave idle
    while they compile their own kernels, so it costs the suite's CPU time, not its wall time. The
    tests that use it run last, so that it has the whole suite to finish in."""
    users = [item for item in items if "cold_generate" in getattr(item, "fixturenames", ())]
    if users and session is not None:
        items[:] = [item for item in items if item not in users] + users
    if users and "thread" not in _COLD:
        import tempfile
        import threading

        root = Path(tempfile.mkdtemp(prefix="fractscape-cold-"))
        _COLD["root"] = root
        _COLD["thread"] = threading.Thread(target=_cold_run, args=(root,), name="cold-generate", daemon=True)
        _COLD["thread"].start()


def pytest_sessionfinish(session, exitstatus):
    import shutil

    thread = _COLD.get("thread")
    if thread is not None:
        thread.join(timeout=900)
        shutil.rmtree(_COLD["root"], ignore_errors=True)


@pytest.fixture(scope="session")
def cold_generate():
    """The suite's one cold-compile run: ``EVERY_STAGE`` generated in a fresh process with an empty
    kernel cache (as after installing), then again on the cache it filled. {"cold": cold_start's
    figures, "first": the first run's report, "warm": the second run's report, "cache": the cache
    folder}. It runs beside the tests from collection on; this waits for it."""
    if "thread" not in _COLD:               # collected without it (a plugin reordering): run it now
        pytest_collection_modifyitems(None, None, [type("Item", (), {"fixturenames": ("cold_generate",)})()])
    _COLD["thread"].join()
    if "error" in _COLD:
        raise _COLD["error"]
    return _COLD["result"]


def run_declared(stage, ctx):
    """Run one stage on ``ctx`` as the pipeline does: through its declared view, so a test that
    drives a stage alone still fails on an input the stage's spec does not declare."""
    from fractscape.stage_spec import declared_view

    stage.run(declared_view(ctx, stage))
    ctx.units.update(stage.channels)
    return ctx
