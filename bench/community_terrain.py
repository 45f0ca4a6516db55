"""The communities' terrain: the shipped layered configs against the paper's pure Mandelbrot model.

    python bench/community_terrain.py

For each of configs/community_{a,b,c}.yaml it generates the terrain twice, as
shipped and with the paper's model alone (method mandelbrot, no layers, no
post-processing), and prints the slope statistics at the paper's thresholds
and the measured dimension. docs/science.md quotes its output.
"""

from __future__ import annotations

from pathlib import Path

from fractscape.project import load_project
from fractscape.site.frame import SiteGrid
from fractscape.pipeline import Context, run_stages

ROOT = Path(__file__).resolve().parent.parent
PURE = ["terrain.method=mandelbrot", "terrain.layers=[]", "terrain.post=[]"]


def measure(path: Path, overrides) -> dict:
    project = load_project(path, overrides)
    ctx = run_stages(Context(project=project, grid=SiteGrid.from_site(project.config.site)), ["site", "terrain"])
    return ctx.metrics["terrain"]


def main() -> None:
    print("| project | terrain | slope p50 | p95 | max | < 5° | < 8° | > 25° | relief (m) | profile D (variogram) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for path in sorted((ROOT / "configs").glob("community_*.yaml")):
        for label, overrides in (("paper: Mandelbrot only", PURE), ("shipped: layered", [])):
            m = measure(path, overrides)
            s, h, d = m["slope_deg"], m["height_m"], m["dimension"]
            print(f"| {path.stem[-1].upper()} | {label} | {s['p50']:.2f}° | {s['p95']:.1f}° | {s['max']:.1f}° "
                  f"| {100 * s['share_under_5']:.0f} % | {100 * s['share_under_8']:.0f} % "
                  f"| {100 * s['share_over_25']:.1f} % | {h['min']:.2f}–{h['max']:.2f} | {d['profile_d']:.2f} |")


if __name__ == "__main__":
    main()
