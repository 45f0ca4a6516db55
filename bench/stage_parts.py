"""Two parts of a run timed in one process: the preview's drawing and the routing's searches.

    python bench/stage_parts.py configs/community_c.yaml --repeats 3

Runs the stages of the project once (warm kernels), then:
- times ``write_preview`` on the run's arguments ``--repeats`` times (the median and all);
- reruns the paths stage with every Dijkstra search counted: how many, their time, and how many
  cells each reached (route searches, with a target; reach searches, with a limit).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from fractscape.pipeline import Context, run_stages  # noqa: E402
from fractscape.project import load_project  # noqa: E402
from fractscape.site.frame import SiteGrid  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("project", type=Path)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    import fractscape.design.routing as routing
    import fractscape.outputs as outputs

    project = load_project(args.project)
    ctx = run_stages(Context(project=project, grid=SiteGrid.from_site(project.config.site)))
    with tempfile.TemporaryDirectory() as tmp:
        times = []
        for _ in range(args.repeats + 1):                       # the first call loads the fonts
            t0 = time.perf_counter()
            outputs._write_preview(ctx, Path(tmp) / "preview.png")
            times.append(time.perf_counter() - t0)
    print(f"preview.png: median {statistics.median(times[1:]):.3f} s over {args.repeats} "
          f"({', '.join(f'{t:.3f}' for t in times[1:])}; first {times[0]:.3f} s)")
    searches = []
    search = routing._search

    def counted(*a, **k):
        t0 = time.perf_counter()
        out = search(*a, **k)
        searches.append((time.perf_counter() - t0, int(np.isfinite(out[0]).sum()), k.get("stop") is not None))
        return out

    routing._search = counted
    try:
        t0 = time.perf_counter()
        run_stages(ctx, ["paths"])
        total = time.perf_counter() - t0
    finally:
        routing._search = search
    routes = [s for s in searches if s[2]]
    reach = [s for s in searches if not s[2]]
    print(f"paths stage {total:.3f} s: {len(routes)} route searches in {sum(s[0] for s in routes):.3f} s "
          f"(mean {np.mean([s[1] for s in routes]):,.0f} cells reached of {ctx.grid.rows * ctx.grid.columns:,}), "
          f"{len(reach)} reach searches in {sum(s[0] for s in reach):.3f} s")


if __name__ == "__main__":
    main()
