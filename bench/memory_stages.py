"""Peak memory of each pipeline stage (tracemalloc, which sees NumPy's and Numba's allocations).

    python bench/memory_stages.py configs/community_c.yaml

One warm run first (kernels loaded), then a traced run: per stage, the peak above what was
allocated when the stage started, and what the stage keeps (grids and objects later stages use);
then the whole run's peak above the start. docs/performance.md quotes it beside issue 8's target.
"""

from __future__ import annotations

import sys
import tempfile
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import fractscape.pipeline as pipeline  # noqa: E402
from fractscape.config import load_project  # noqa: E402


def main(path: str) -> None:
    project = load_project(path)
    with tempfile.TemporaryDirectory() as tmp:
        pipeline.generate(project, Path(tmp) / "o")
    peaks = {}
    for stage in pipeline.STAGES:
        def traced(ctx, _run=stage.run, _name=stage.name):
            tracemalloc.reset_peak()
            before = tracemalloc.get_traced_memory()[0]
            _run(ctx)
            current, peak = tracemalloc.get_traced_memory()
            peaks[_name] = (peak - before, current - before)
        stage.run = traced
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    with tempfile.TemporaryDirectory() as tmp:
        pipeline.generate(project, Path(tmp) / "o")
        whole = tracemalloc.get_traced_memory()[1] - base
    tracemalloc.stop()
    print("| stage | peak above its start (MiB) | kept (MiB) |")
    print("|---|---|---|")
    for name, (peak, kept) in peaks.items():
        print(f"| {name} | {peak / 2**20:.1f} | {kept / 2**20:.1f} |")
    print(f"whole run: peak {whole / 2**20:.1f} MiB above the start")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "configs" / "community_c.yaml"))
