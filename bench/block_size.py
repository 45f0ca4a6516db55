"""The escape-time block loop's BLOCK and STEPS, measured (the figures behind their values).

    python bench/block_size.py            # the table in docs/performance-history.md
    python bench/block_size.py --quick    # two variants on a 270 × 480 grid (the test's smoke run)

Each variant is the kernel module's own source with BLOCK / STEPS replaced, compiled fresh (no
cache), timed at 1 thread (median of 5) on the boundary window of `fractscape bench` (no interior
shortcut) and the default window, integer counts, 1920 × 1080, N_max 300; every variant's counts
are checked against the plain per-pixel loop.
"""

from __future__ import annotations

import re
import sys
import types
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import fractscape.kernels.escape_time as escape_module  # noqa: E402
from _timing import median_s  # noqa: E402
from fractscape import _jit  # noqa: E402

SHAPE = (1080, 1920)
BLOCKS = (16, 24, 32, 64)
WINDOWS = {"boundary": dict(centre=(-0.7435, 0.1314), width=0.01), "default": dict(centre=(-0.75, 0.0), width=3.5)}


def variant(block: int, steps: int):
    """The escape-time module compiled with other BLOCK and STEPS (its source, constants replaced)."""
    source = Path(escape_module.__file__).read_text(encoding="utf-8")
    source = re.sub(r"^BLOCK = \d+", f"BLOCK = {block}", source, flags=re.M)
    source = re.sub(r"^STEPS = \d+", f"STEPS = {steps}", source, flags=re.M)
    # the same decorators as fractscape._jit, without the on-disk cache (an exec'd module has no file)
    source = source.replace("from .._jit import helper, kernel", (
        "import numba\n"
        "def helper():\n    return numba.njit(cache=False, fastmath=False)\n"
        "def kernel(*, parallel=False):\n"
        "    return numba.njit(cache=False, parallel=parallel, fastmath=False, error_model='numpy')\n"))
    module = types.ModuleType(f"escape_time_{block}_{steps}")
    module.__dict__["__package__"] = "fractscape.kernels"
    exec(compile(source, module.__name__, "exec"), module.__dict__)
    return module


def main(quick: bool = False) -> None:
    global SHAPE
    if quick:
        SHAPE = (270, 480)
    _jit.set_threads(1)
    reference = {name: escape_module.escape_time(SHAPE, n_max=300, smooth=False, vectorised=False, **w)
                 for name, w in WINDOWS.items()}
    scalar = median_s(lambda: escape_module.escape_time(SHAPE, n_max=300, smooth=False, vectorised=False,
                                                        **WINDOWS["boundary"]), repeats=3)
    print(f"per-pixel loop, boundary window: {scalar * 1e3:.0f} ms")
    print("| BLOCK | STEPS | boundary window ms | vs per-pixel | default window ms | counts equal |")
    print("|---|---|---|---|---|---|")
    for block in (16, 32) if quick else BLOCKS:
        for steps in (8,) if quick else (8, 16):
            m = variant(block, steps)
            times, equal = {}, True
            for name, w in WINDOWS.items():
                run = lambda w=w: m.escape_time(SHAPE, n_max=300, smooth=False, **w)  # noqa: E731
                equal &= bool(np.array_equal(run(), reference[name]))
                times[name] = median_s(run, 5)
            print(f"| {block} | {steps} | {times['boundary'] * 1e3:.0f} | {scalar / times['boundary']:.2f}× "
                  f"| {times['default'] * 1e3:.1f} | {equal} |", flush=True)


if __name__ == "__main__":
    main(quick="--quick" in sys.argv[1:])
