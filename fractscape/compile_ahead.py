"""Compiling ahead on a first run: a helper process compiles the later stages' kernels meanwhile.

On an empty kernel cache a run spends most of its time compiling (community A: 61 s, of which
23 s for the vegetation's kernels and 15 s for the water's), one kernel after another, on one
core. When the cache holds none of the vegetation's kernels, `generate` starts a helper process
that runs the pipeline's stages on the same project with its terrain reduced to one small
diamond-square layer and without water (overrides :data:`HELPER_OVERRIDES`), and writes
nothing. It compiles the site, zones, paths, materials, vegetation and design-check kernels into
the shared cache (the same ``NUMBA_CACHE_DIR``, the same argument types) while this process
compiles the terrain and water kernels; when this process reaches a stage whose kernels the
helper has cached, it loads them instead of compiling. The results do not depend on which
process compiled a kernel: the machine code is the same.

The helper is stopped when the run ends. ``FRACTSCAPE_COMPILE_AHEAD=0`` turns it off; it is
never started where the cache is not writable, the project has no file on disk, or the
vegetation's kernels are cached already (a warm run starts no process).
"""

from __future__ import annotations

import atexit
import json
import os
import subprocess
import sys
from pathlib import Path

__all__ = ["HELPER_OVERRIDES", "ENV_SWITCH", "should_start", "start", "stop", "main"]

#: the helper's project: the run's own, with a terrain that compiles little and no water (the
#: water kernels are this process's to compile, after the terrain's), and no writers
HELPER_OVERRIDES = ("terrain.method=layered", "terrain.layers=[{method: diamond_square, wavelength_m: 8}]",
                    "terrain.post=[]", "water.bodies=[]")
ENV_SWITCH = "FRACTSCAPE_COMPILE_AHEAD"
#: a kernel of the vegetation stage: its cache index present means the cache is warm for it
_MARKER = "turtle.interpret-*.nbi"


def should_start(project) -> bool:
    """Whether a run of ``project`` should start a helper (module docstring)."""
    from . import _jit

    if os.environ.get(ENV_SWITCH, "1") == "0" or not _jit.CACHE or not _jit.CACHE_DIR:
        return False
    if not project.config.vegetation.enabled or not Path(project.file).is_file():
        return False
    cache = Path(_jit.CACHE_DIR)
    return not (cache.is_dir() and any(cache.rglob(_MARKER)))


def start(project) -> subprocess.Popen | None:
    """Start the helper for ``project`` where :func:`should_start` says so; None otherwise."""
    if not should_start(project):
        return None
    from . import _jit

    # the helper must import the very files this process runs (their paths and stamps key Numba's
    # cache): -P keeps the working folder off its path (a checkout there would shadow an installed
    # copy), and this package's folder goes first on PYTHONPATH
    package_parent = str(Path(__file__).resolve().parent.parent)
    command = [sys.executable, "-P", "-m", "fractscape.compile_ahead", str(Path(project.file).resolve())]
    given = [f"{o['key']}={json.dumps(o['value'])}" for o in project.overrides]     # JSON is YAML
    for override in [*given, *HELPER_OVERRIDES]:
        command += ["--set", override]
    path = os.pathsep.join([package_parent] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else []))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(_jit.CACHE_DIR), PYTHONPATH=path, **{ENV_SWITCH: "0"})
    try:
        helper = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL, env=env, cwd=os.getcwd())
    except OSError:
        return None
    atexit.register(stop, helper)
    return helper


def stop(helper: subprocess.Popen | None) -> None:
    """End the helper if it still runs (what it cached stays cached)."""
    if helper is None or helper.poll() is not None:
        return
    helper.terminate()
    try:
        helper.wait(timeout=5)
    except subprocess.TimeoutExpired:
        helper.kill()
        helper.wait()


def main(argv=None) -> int:
    """The helper: ``python -m fractscape.compile_ahead PROJECT [--set KEY=VALUE …]``; runs the
    stages and writes nothing."""
    args = list(sys.argv[1:] if argv is None else argv)
    path, overrides = args[0], []
    rest = args[1:]
    while rest:
        flag, value, *rest = rest
        if flag != "--set":
            return 2
        overrides.append(value)
    from .pipeline import Context, run_stages
    from .project import load_project
    from .site.frame import SiteGrid

    try:
        project = load_project(path, overrides)
    except Exception:                  # noqa: BLE001 - a helper that cannot run helps no one; say nothing
        return 1
    run_stages(Context(project=project, grid=SiteGrid.from_site(project.config.site)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
