"""Peak memory of each pipeline stage and writer (tracemalloc, which sees NumPy's and Numba's allocations).

    python bench/memory_stages.py configs/community_c.yaml [--set site.cell_size_m=0.25 ...]

One warm run first (kernels loaded), then a traced run: per stage and per output file, the memory
above the run's start when the step starts, its peak, and when it ends (before the pipeline frees
the step's reference cycles); then the whole run's peak. docs/performance-history.md quotes it beside
issue 8's target.
"""

from __future__ import annotations

import dataclasses
import sys
import tempfile
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import fractscape.outputs as outputs_registry  # noqa: E402
import fractscape.pipeline as pipeline  # noqa: E402
from fractscape.project import load_project  # noqa: E402


def main(path: str, overrides=()) -> None:
    project = load_project(path, overrides)
    with tempfile.TemporaryDirectory() as tmp:
        pipeline.generate(project, Path(tmp) / "o")
    rows, whole = [], [0]

    def traced(name, step):
        def run(*args):
            before, peak_so_far = tracemalloc.get_traced_memory()
            whole[0] = max(whole[0], peak_so_far)
            tracemalloc.reset_peak()
            result = step(*args)
            current, peak = tracemalloc.get_traced_memory()
            whole[0] = max(whole[0], peak)
            rows.append((name, before - base, peak - base, current - base))
            return result
        return run

    for stage in pipeline.STAGES:
        stage.run = traced(stage.name, stage.run)
    outputs, ripple = outputs_registry.OUTPUTS, outputs_registry.ripple_outputs
    outputs_registry.OUTPUTS = tuple(dataclasses.replace(o, write=traced(o.name, o.write)) for o in outputs)
    # the ripple frames' writers are made per run (their count follows the project): trace them too
    outputs_registry.ripple_outputs = lambda config: [dataclasses.replace(o, write=traced(o.name, o.write))
                                                      for o in ripple(config)]
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    try:
        with tempfile.TemporaryDirectory() as tmp:
            pipeline.generate(project, Path(tmp) / "o")
            whole[0] = max(whole[0], tracemalloc.get_traced_memory()[1])
    finally:
        tracemalloc.stop()
        outputs_registry.OUTPUTS, outputs_registry.ripple_outputs = outputs, ripple
    print("| step | at its start (MiB above the run's start) | peak | at its end |")
    print("|---|---|---|---|")
    for name, start, peak, end in rows:
        print(f"| {name} | {start / 2**20:.1f} | {peak / 2**20:.1f} | {end / 2**20:.1f} |")
    print(f"whole run: peak {(whole[0] - base) / 2**20:.1f} MiB above the start")


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("project", nargs="?", default=str(ROOT / "configs" / "community_c.yaml"))
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="a project override, as generate's --set")
    args = parser.parse_args()
    main(args.project, args.overrides)
