"""The generation pipeline: ordered stages, then writers, into a staged output folder.

Data flows one way: the validated config goes through each stage in turn;
each stage reads the grids made before it and adds its own grids and metrics
to a shared :class:`Context`; the writers then turn the context into files, and
the report, written last, lists every file with its checksum. Later stages
(vegetation, water, zones) are new entries of :data:`STAGES`; a new format is
a new entry of :data:`OUTPUTS`.
"""

from __future__ import annotations

import platform
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Callable

import numpy as np

from . import _jit
from ._version import __version__
from ._versions import versions
from .analysis.slope_stats import SLOPE_CLASSES, slope_class_index
from .config import LoadedProject
from .config.export import config_to_dict
from .frame import SiteGrid
from .io.atomic import StagedOutput
from .io.exr import write_exr
from .io.png import write_preview
from .io.report import REPORT_FORMAT_VERSION, file_digest, write_report
from .stages.terrain import TerrainStage

STAGES = (TerrainStage(),)

SLOPE_CLASS_COLOURS = ["#2b8a3e", "#8ccf6f", "#f2e394", "#e8913a", "#b0302a"]


@dataclass
class Context:
    """What the stages share: the config, the grid and the named grids made so far."""

    project: LoadedProject
    grid: SiteGrid
    threads: int = 1
    grids: dict[str, np.ndarray] = field(default_factory=dict)     # float64, (rows, cols)
    units: dict[str, str] = field(default_factory=dict)            # grid name -> unit
    metrics: dict[str, dict] = field(default_factory=dict)
    timings_s: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)   # found while generating (not config warnings)

    @property
    def config(self):
        return self.project.config


def _exr_attributes(ctx: Context) -> dict[str, str]:
    c = ctx.config
    g = ctx.grid
    return {
        "fractscape.version": __version__,
        "fractscape.project": c.name,
        "fractscape.seed": str(c.seed),
        "fractscape.config_sha256": ctx.project.sha256,
        "fractscape.cell_size_m": repr(float(g.cell_size_m)),
        "fractscape.width_m": repr(float(g.width_m)),
        "fractscape.depth_m": repr(float(g.depth_m)),
        "fractscape.origin_m": f"{float(g.origin_m[0])!r} {float(g.origin_m[1])!r}",
        "fractscape.crs": c.site.crs,
        "fractscape.units": ";".join(f"{k}={v}" for k, v in ctx.units.items()),
        "fractscape.frame": "x east, y north, origin south-west corner; "
                            "row 0 = north edge; values at cell centres",
    }


def _write_terrain_exr(ctx: Context, path: Path) -> None:
    write_exr(path, {name: ctx.grids[name] for name in ctx.units}, attributes=_exr_attributes(ctx),
              compression=ctx.config.output.exr_compression, threads=ctx.threads)


def _write_height_y_exr(ctx: Context, path: Path) -> None:
    attrs = _exr_attributes(ctx)
    attrs["fractscape.units"] = "Y=m (height)"
    write_exr(path, {"Y": ctx.grids["height"]}, attributes=attrs,
              compression=ctx.config.output.exr_compression, threads=ctx.threads)


def _write_preview(ctx: Context, path: Path) -> None:
    c, m = ctx.config, ctx.metrics["terrain"]
    slope = m["slope_deg"]
    write_preview(
        path, height=ctx.grids["height"], classes=slope_class_index(ctx.grids["slope"]),
        class_labels=[label for _, label in SLOPE_CLASSES], class_colours=SLOPE_CLASS_COLOURS,
        cell_size_m=ctx.grid.cell_size_m,
        title=f"{c.name} — {ctx.grid.width_m:g} × {ctx.grid.depth_m:g} m, cell {ctx.grid.cell_size_m:g} m",
        subtitle=(f"elevation {m['height_m']['min']:.2f}–{m['height_m']['max']:.2f} m · slope p50 "
                  f"{slope['p50']:.1f}°, p95 {slope['p95']:.1f}° · {100 * slope['share_under_8']:.0f} % "
                  f"under 8° · seed {c.seed}"))


@dataclass(frozen=True)
class Output:
    name: str
    role: str
    description: str
    write: Callable[[Context, Path], None]
    enabled: Callable = lambda config: True


OUTPUTS = (
    Output("terrain.exr", "heightmap",
           "32-bit float EXR, one named channel per grid (height m, slope deg)", _write_terrain_exr),
    Output("height_y.exr", "heightmap_y",
           "32-bit float EXR with the height alone in channel Y, for tools that read only Y/RGBA",
           _write_height_y_exr),
    Output("preview.png", "preview", "hillshaded elevation and slope classes", _write_preview,
           enabled=lambda config: config.output.preview),
)
REPORT_NAME = "report.json"


def planned_outputs(config) -> list[Output]:
    """The files a run of ``config`` writes, report excluded."""
    return [o for o in OUTPUTS if o.enabled(config)]


class Progress:
    """Receives stage events; the CLI shows them, the library prints nothing."""

    def start(self, step: str, index: int, total: int) -> None:  # pragma: no cover - interface
        pass

    def done(self, step: str, seconds: float) -> None:  # pragma: no cover - interface
        pass


@dataclass
class RunResult:
    out_dir: Path
    report: dict
    outputs: list[dict]
    warnings: list[str]       # found while generating


def generate(project: LoadedProject, out_dir: str | Path, *, threads: int | None = None,
             force: bool = False, progress: Progress | None = None) -> RunResult:
    """Run every enabled stage on ``project`` and write its outputs into ``out_dir``.

    Nothing in ``out_dir`` changes unless the whole run succeeds.
    """
    progress = progress or Progress()
    config = project.config
    threads_used = _jit.set_threads(threads)
    outputs = planned_outputs(config)
    staged = StagedOutput(out_dir, [o.name for o in outputs], report=REPORT_NAME, force=force)
    started = time.perf_counter()
    ctx = Context(project=project, grid=SiteGrid.from_site(config.site), threads=threads_used)
    stages = [s for s in STAGES if s.enabled(config)]
    total = len(stages) + len(outputs) + 1
    step = 0
    with staged:
        for stage in stages:
            progress.start(stage.name, step, total)
            t0 = time.perf_counter()
            stage.run(ctx)
            ctx.units.update(stage.channels)
            ctx.timings_s[stage.name] = time.perf_counter() - t0
            progress.done(stage.name, ctx.timings_s[stage.name])
            step += 1
        records = []
        for output in outputs:
            progress.start(f"write {output.name}", step, total)
            t0 = time.perf_counter()
            path = staged.path(output.name)
            output.write(ctx, path)
            size, sha = file_digest(path)
            records.append({"path": output.name, "role": output.role, "description": output.description,
                            "bytes": size, "sha256": sha})
            ctx.timings_s[f"write {output.name}"] = time.perf_counter() - t0
            progress.done(f"write {output.name}", ctx.timings_s[f"write {output.name}"])
            step += 1
        progress.start(f"write {REPORT_NAME}", step, total)
        ctx.timings_s["total"] = time.perf_counter() - started
        report = build_report(ctx, records, threads_used)
        write_report(staged.path(REPORT_NAME), report)
        staged.commit()
        progress.done(f"write {REPORT_NAME}", 0.0)
    return RunResult(out_dir=Path(out_dir), report=report, outputs=records, warnings=list(ctx.warnings))


def build_report(ctx: Context, outputs: list[dict], threads: int) -> dict:
    """The report dictionary (format: fractscape/data/report.schema.json)."""
    c = ctx.config
    g = ctx.grid
    return {
        "report_format": REPORT_FORMAT_VERSION,
        "fractscape_version": __version__,
        "generated_at": datetime.now(timezone.utc).replace(microsecond=0).isoformat().replace("+00:00", "Z"),
        "project": {"name": c.name, "file": ctx.project.file, "sha256": ctx.project.sha256},
        "seed": c.seed,
        "parameters": config_to_dict(c),
        "overrides": ctx.project.overrides,
        "warnings": [w.format(severity="warning") for w in ctx.project.warnings]
                    + [f"warning: {w}" for w in ctx.warnings],
        "grid": {
            "rows": g.rows, "columns": g.columns, "cell_size_m": g.cell_size_m,
            "width_m": g.width_m, "depth_m": g.depth_m, "origin_m": list(g.origin_m),
            "crs": c.site.crs,
            "frame": "x east, y north, origin south-west corner; row 0 north; values at cell centres",
        },
        "channels": dict(ctx.units),
        "metrics": ctx.metrics,
        "timings_s": {k: round(v, 6) for k, v in ctx.timings_s.items()},
        "run": {
            "threads": threads,
            "threading_layer": _jit.threading_layer(),
            "numba_cache_dir": _jit.CACHE_DIR,
            "platform": platform.platform(),
        },
        "versions": versions(),
        "outputs": outputs,
    }
