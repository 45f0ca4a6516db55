"""Reproduce the L-system and ripple figures of docs/performance-history.md ("Vegetation and water cases").

    python bench/forest_and_ripple.py [--repeats 7]

Medians (min, max) of: the L-system forest of `fractscape bench` (64 stochastic fractal plants,
6 iterations) at 1 and 2 threads, its derivation and turtle separately (stochastic and
deterministic grammar), the thesis's approach (Python strings + Python turtle, one plant), and
one ripple frame of eq. (11) at 1920 × 1080 at 1 and 2 threads against the NumPy expression.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from fractscape import _jit  # noqa: E402
from fractscape.benchmark import lsystem_forest  # noqa: E402
from fractscape.benchmark.baselines import python_lsystem_plant  # noqa: E402
from fractscape.kernels.ripple import ripple_frame  # noqa: E402
from fractscape.vegetation.lsystem import PLANAR, LSystem, derive_many, interpret_many  # noqa: E402
from _timing import samples_s  # noqa: E402

PLANTS, ITERATIONS = 64, 6


def timed(fn, repeats: int) -> str:
    samples = samples_s(fn, repeats)
    return f"{1e3 * statistics.median(samples):.1f} ms (min {1e3 * min(samples):.1f}, max {1e3 * max(samples):.1f})"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--plants", type=int, default=PLANTS)
    args = parser.parse_args()
    r = args.repeats
    for threads in sorted({1, min(2, _jit.max_threads())}):
        _jit.set_threads(threads)
        print(f"L-system forest {args.plants} × {ITERATIONS}, {threads} thread(s): "
              f"{timed(lambda: lsystem_forest(args.plants, ITERATIONS), r)}")
    _jit.set_threads(1)
    stochastic = LSystem("X", ["X -(1)-> F+[[X]-X]-F[-FX]+X", "X -(1)-> F-[[X]+X]+F[+FX]-X", "F -> FF"])
    deterministic = LSystem("X", ["X -> F+[[X]-X]-F[-FX]+X", "F -> FF"])
    for name, system in (("stochastic", stochastic), ("deterministic", deterministic)):
        grammar, its, seeds = np.zeros(args.plants, np.int64), np.full(args.plants, ITERATIONS), np.arange(args.plants)
        strings = derive_many([system], grammar, its, seeds)
        print(f"  {name}, 1 thread: derive {timed(lambda: derive_many([system], grammar, its, seeds), r)}, "
              f"turtle {timed(lambda: interpret_many(strings, step=1.0, angle_deg=25.0, frame=PLANAR), r)}")
    print(f"Python strings + turtle, one plant × {ITERATIONS}: {timed(lambda: python_lsystem_plant(ITERATIONS), r)} "
          f"(× {args.plants} for the forest)")
    shape = (1080, 1920)
    rng = np.random.default_rng(1)
    b, phase = rng.uniform(-1, 1, shape), rng.uniform(0, 2 * np.pi, shape)
    amp, freq, out = np.full(shape, 0.05), np.full(shape, 0.75), np.empty(shape)
    for threads in sorted({1, min(2, _jit.max_threads())}):
        _jit.set_threads(threads)
        print(f"ripple frame 1920×1080, {threads} thread(s): "
              f"{timed(lambda: ripple_frame(b, phase, amp, freq, 0.4, out), r)}")
    print(f"NumPy ripple frame: {timed(lambda: amp * np.sin(2 * np.pi * freq * 0.4 + phase) * b, r)}")


if __name__ == "__main__":
    main()
