"""The generation pipeline: ordered stages, then writers, into a staged output folder.

Data flows one way: the validated config goes through each stage in turn; each
stage reads the grids made before it and adds its own grids and metrics to a
shared :class:`Context`, through a view that holds only what its spec declares
(:mod:`fractscape.stage_spec`); the writers of :mod:`fractscape.outputs` then turn
the context into files, and the report, written last, lists every file with its
checksum. A new stage is a new entry of :data:`STAGES`; a new format is a new
entry of :data:`fractscape.outputs.OUTPUTS`.
"""

from __future__ import annotations

import gc
import platform
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Callable

import numpy as np

from . import _jit
from ._version import __version__
from ._versions import versions
from .config import LoadedProject
from .config.export import resolved_parameters
from .design.checks import DesignChecksStage
from .design.paths import PathsStage
from .design.shaping import ZonesStage
from .errors import OutputError
from .io.atomic import StagedOutput
from .io.report import REPORT_FORMAT_VERSION, file_digest, write_report
from .materials.stage import MaterialsStage
from .memory import check_memory
from .outputs import planned_outputs
from .site.frame import SiteGrid
from .site.stage import SiteStage
from .stage_spec import declared_view
from .terrain.stage import TerrainStage
from .vegetation.stage import VegetationStage
from .water.stage import WaterStage

__all__ = ["STAGES", "REPORT_NAME", "Context", "Progress", "RunResult", "generate", "planned_steps", "run_stages",
           "build_report"]

#: the stages in run order; each declares what it reads and writes (``stage.spec``)
STAGES = (SiteStage(), TerrainStage(), ZonesStage(), WaterStage(), PathsStage(), MaterialsStage(), VegetationStage(),
          DesignChecksStage())
REPORT_NAME = "report.json"



@dataclass
class Context:
    """What the stages share: the config, the grid and the named grids made so far."""

    project: LoadedProject
    grid: SiteGrid
    threads: int = 1
    # (rows, cols[, k]): fields in float64; 0/1 masks and class indices in an unsigned int type
    grids: dict[str, np.ndarray] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)            # grid name -> unit
    metrics: dict[str, dict] = field(default_factory=dict)
    timings_s: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)   # found while generating (not config warnings)
    objects: dict = field(default_factory=dict)         # non-grid results (the placed plants)
    run: dict = field(default_factory=dict)             # run metadata for the report (not compared by check)
    _derived: dict = field(default_factory=dict)

    def __post_init__(self):
        # the project's inputs are the first grids: the existing ground (an EXR channel, m) and
        # the distance inside the site boundary (0 outside it, where nothing is planted)
        inputs = getattr(self.project, "site_inputs", None)
        if inputs is None:
            return
        if inputs.existing is not None:
            self.grids.setdefault("existing", inputs.existing)
            self.units.setdefault("existing", "m")
            self.metrics.setdefault("ground", dict(inputs.ground))
        if inputs.distance_m is not None:
            self.grids.setdefault("boundary_distance", inputs.distance_m)
            self.grids.setdefault("exclusion", (inputs.distance_m <= 0.0).astype(np.uint8))

    def derived(self, key: str, make: Callable[[], object]):
        """A value several writers need (albedo, quantised height), computed once."""
        if key not in self._derived:
            self._derived[key] = make()
        return self._derived[key]

    @property
    def config(self):
        return self.project.config


def planned_steps(config) -> tuple[list, list]:
    """The stages a run of ``config`` runs and the outputs it writes (report excluded), in order:
    what :func:`fractscape.memory.estimate_peak_bytes` sums up."""
    return [s for s in STAGES if s.enabled(config)], planned_outputs(config)


def run_stages(ctx: Context, names=None) -> Context:
    """Run the enabled stages of :data:`STAGES` named in ``names`` (all: None) on ``ctx``, in
    pipeline order, each on its declared view: what :func:`generate` does before its writers, for
    tools and tests that want the grids and metrics without the files."""
    for stage in STAGES:
        if (names is None or stage.name in names) and stage.enabled(ctx.config):
            stage.run(declared_view(ctx, stage))
            ctx.units.update(stage.channels)
    return ctx


@contextmanager
def _step_garbage_freed():
    """Yield ``free``, to call after each stage and writer: it frees what the step left in
    reference cycles (trimesh's meshes and matplotlib's figures are full of them) before the next
    step allocates, where CPython's collector would wait for thousands more allocations. It costs
    only the objects made since the last call: survivors are moved out of the collector's sight
    (gc.freeze) until the run ends, then handed back (gc.unfreeze). A caller that froze objects
    itself keeps its state, and ``free`` does nothing."""
    if gc.get_freeze_count() or not gc.isenabled():
        yield lambda: None
        return

    def free() -> None:
        gc.collect()
        gc.freeze()

    gc.freeze()
    try:
        yield free
    finally:
        gc.unfreeze()


def _last_writer(stages, output) -> int:
    """Index of the last of ``stages`` that writes a grid, object or metrics section ``output``
    declares it reads (``Output.reads``); the last stage where it declares nothing."""
    if output.reads is None:
        return len(stages) - 1
    grids, objects, metrics = (set(x) for x in output.reads)
    last = -1
    for i, stage in enumerate(stages):
        spec = stage.spec
        if grids & set(spec.writes) or objects & set(spec.writes_objects) or metrics & set(spec.writes_metrics):
            last = i
    return last


@contextmanager
def _stopping(helper, stop):
    """Stop the compile-ahead helper when the stages and writers are done, or fail."""
    try:
        yield
    finally:
        stop(helper)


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
             force: bool = False, progress: Progress | None = None,
             max_memory_bytes: int | None = None, cache=None, early=()) -> RunResult:
    """Run every enabled stage on ``project`` and write its outputs into ``out_dir``.

    Parameters
    ----------
    project : LoadedProject
        A validated project (:func:`fractscape.project.load_project`).
    out_dir : str or Path
        The output folder; created if needed.
    threads : int, optional
        Threads for the parallel kernels (default: all Numba may use). Outputs are byte-identical
        for any count.
    force : bool
        Write into a folder that holds files fractscape did not write (it deletes none of them).
    progress : Progress, optional
        Receives the start and end of every stage and writer.
    max_memory_bytes : int, optional
        Refuse the run when its estimated peak exceeds this (default: the memory available).
    cache : fractscape.stage_cache.StageCache, optional
        Reuse the stages whose key it holds and store the others (:mod:`fractscape.stage_cache`);
        the outputs are byte-identical to a run without it. The report's ``run.stage_cache`` says
        which stages were reused.
    early : sequence of str
        Outputs written as soon as the stages that make what they read have run (``Output.reads``)
        and put into ``out_dir`` at once, when it holds a previous fractscape result
        (``fractscape watch``'s preview.png, which needs no design checks); the rest of the folder
        follows as one. The report lists the outputs in their usual order.

    Returns
    -------
    RunResult
        The folder, the report (as written to report.json), the output records and the warnings
        found while generating.

    Raises
    ------
    ResourceError
        Before anything is allocated, when the estimate does not fit.
    OutputError
        When a file cannot be written; no output is changed then.

    Notes
    -----
    Nothing in ``out_dir`` changes unless the whole run succeeds: the files are staged beside it
    and moved in together (:class:`fractscape.io.atomic.StagedOutput`).
    """
    progress = progress or Progress()
    config = project.config
    stages, outputs = planned_steps(config)
    memory = check_memory(config, stages, outputs, limit_bytes=max_memory_bytes)
    threads_used = _jit.set_threads(threads)
    staged = StagedOutput(out_dir, [o.name for o in outputs], report=REPORT_NAME, force=force)
    from .compile_ahead import start as start_helper, stop as stop_helper

    helper = start_helper(project)          # a first run: later stages' kernels compile beside this one
    started = time.perf_counter()
    ctx = Context(project=project, grid=SiteGrid.from_site(config.site), threads=threads_used)
    ctx.run["estimated_peak_bytes"] = memory["total"]
    ctx.run["compile_ahead"] = helper is not None
    total = len(stages) + len(outputs) + 1
    step = 0
    if cache is not None:
        from .stage_cache import input_provenance, run_cached

        provenance = input_provenance(ctx)
        ctx.run["stage_cache"] = {"where": cache.description, "stages": {}}
    records = []
    order = {o.name: i for i, o in enumerate(outputs)}
    # an early output is written as soon as the last stage that writes what it reads has run
    early_after = {o.name: _last_writer(stages, o) for o in outputs if o.name in early}

    def write_output(output) -> None:
        nonlocal step
        progress.start(f"write {output.name}", step, total)
        t0 = time.perf_counter()
        path = staged.path(output.name)
        try:
            info = output.write(ctx, path)
        except OSError as exc:      # a full disk, a quota, an I/O error: say which file
            raise OutputError(f"cannot write {output.name}: {exc.strerror or exc} "
                              "(no output was changed)") from None
        free_garbage()
        size, sha = file_digest(path)
        record = {"path": output.name, "role": output.role, "description": output.description,
                  "bytes": size, "sha256": sha}
        if info:
            record["info"] = info
        records.append(record)
        if output.name in early:
            staged.publish_early(output.name)
        ctx.timings_s[f"write {output.name}"] = time.perf_counter() - t0
        progress.done(f"write {output.name}", ctx.timings_s[f"write {output.name}"])
        step += 1

    with staged, _step_garbage_freed() as free_garbage, _stopping(helper, stop_helper):
        for index, stage in enumerate(stages):
            progress.start(stage.name, step, total)
            t0 = time.perf_counter()
            if cache is None:
                stage.run(declared_view(ctx, stage))
            else:
                ctx.run["stage_cache"]["stages"][stage.name] = run_cached(stage, declared_view, ctx, cache, provenance)
            free_garbage()
            ctx.units.update(stage.channels)
            ctx.timings_s[stage.name] = time.perf_counter() - t0
            progress.done(stage.name, ctx.timings_s[stage.name])
            step += 1
            for output in outputs:
                if early_after.get(output.name) == index:
                    write_output(output)
        stop_helper(helper)                  # the writers need little it could compile
        written = {r["path"] for r in records}
        for output in outputs:
            if output.name not in written:
                write_output(output)
        records.sort(key=lambda r: order[r["path"]])
        progress.start(f"write {REPORT_NAME}", step, total)
        ctx.timings_s["total"] = time.perf_counter() - started
        report = build_report(ctx, records, threads_used)
        write_report(staged.path(REPORT_NAME), report)
        progress.start("commit", step, total)     # the last chance to stop before outputs change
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
        "project": {"name": c.name, "file": ctx.project.file, "sha256": ctx.project.sha256,
                    **({"inputs": ctx.project.site_inputs.files} if ctx.project.site_inputs is not None else {})},
        "seed": c.seed,
        "parameters": resolved_parameters(c),
        "overrides": ctx.project.overrides,
        "warnings": [w.format(severity="warning") for w in ctx.project.warnings]
                    + [f"warning: {w}" for w in ctx.warnings],
        "grid": {
            "rows": g.rows, "columns": g.columns, "cell_size_m": g.cell_size_m,
            "width_m": g.width_m, "depth_m": g.depth_m, "origin_m": list(g.origin_m),
            "crs": c.site.crs, "vertical_crs": c.site.vertical_crs, "rotation_deg": c.site.rotation_deg,
            "world_from_site": "E = E0 + x cos(r) - y sin(r), N = N0 + x sin(r) + y cos(r), (E0, N0) = origin_m, "
                               "r = rotation_deg; heights unchanged",
            "frame": "x east, y north, origin south-west corner; row 0 north; values at cell centres",
        },
        "channels": dict(ctx.units),
        "metrics": ctx.metrics,
        "timings_s": {k: round(v, 6) for k, v in ctx.timings_s.items()},
        "run": {
            "threads": threads,
            "threading_layer": _jit.threading_layer(),
            "numba_cache_dir": _jit.CACHE_DIR,
            "kernels": _jit.kernel_cache_stats(),
            "platform": platform.platform(),
            **ctx.run,
        },
        "versions": versions(),
        "outputs": outputs,
    }
