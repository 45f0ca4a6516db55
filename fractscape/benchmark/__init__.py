"""`fractscape bench`: kernel and pipeline timings with baselines measured in the same run.

Every case: a first call timed on its own (it includes JIT compilation or cache loading),
then ``repeats`` timed calls: median, min and max. The slow baselines (the NumPy escape loops,
pure-Python diamond-square and L-system, porespy) take min(``repeats``, 3) timed calls
(:data:`SLOW_BASELINE_REPEATS`; one with ``--quick``), so the ratios against them rest on a median
too, not on one sample of a noisy machine. Ratios are taken between figures of the same run, so
they survive a noisy machine; absolute times do not travel.
"""

from __future__ import annotations

import hashlib
import os
import platform
import statistics
import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["time_pair", "PAPER_ROWS", "Timing", "SLOW_BASELINE_REPEATS", "time_call", "digest", "machine", "vector_width",
           "scaling", "site_project", "site_scaling", "pipeline_timings", "startup", "cold_start",
           "written_array_bytes", "peak_memory", "lsystem_forest", "lsystem_scaling", "box_against_porespy",
           "run_bench", "baselines"]

#: the paper's own figures (Table 3, III.A), on its hardware: i7-12700K, 12 cores / 20 threads
PAPER_ROWS = (("paper: single-threaded 1920×1080", 1.2), ("paper: OpenMP, 12 cores / 20 threads", 0.72))


@dataclass
class Timing:
    name: str
    threads: int
    first_s: float
    median_s: float
    min_s: float
    max_s: float
    repeats: int
    extra: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"name": self.name, "threads": self.threads, "first_call_s": self.first_s,
                "median_s": self.median_s, "min_s": self.min_s, "max_s": self.max_s,
                "repeats": self.repeats, **self.extra}


#: timed calls of each slow baseline in a full run (at most ``repeats``): a median of three
SLOW_BASELINE_REPEATS = 3


def time_pair(name: str, fn, *, threads: int, repeats: int) -> tuple[Timing, Timing, float, object, object]:
    """Time ``fn`` on 1 thread and on ``threads``, alternating call by call.

    Returns
    -------
    (Timing, Timing, float, object, object)
        The 1-thread and N-thread timings, the median over the pairs of t₁/t_N (the scaling ratio:
        a burst of load from elsewhere on the machine slows both calls of a pair, not one side of
        the comparison, as timing all 1-thread calls before the N-thread ones would), and the two
        first calls' results (to check they are equal).
    """
    from .. import _jit

    used = _jit.get_threads()
    counts = (1,) if threads == 1 else (1, threads)
    samples: dict[int, list[float]] = {n: [] for n in counts}
    first, results = {}, {}
    try:
        for n in counts:
            _jit.set_threads(n)
            t0 = time.perf_counter()
            results[n] = fn()
            first[n] = time.perf_counter() - t0
        for _ in range(repeats):
            for n in counts:
                _jit.set_threads(n)
                t0 = time.perf_counter()
                fn()
                samples[n].append(time.perf_counter() - t0)
    finally:
        _jit.set_threads(used)
    one, many = (Timing(name, n, first[n], statistics.median(samples[n]), min(samples[n]), max(samples[n]), repeats)
                 for n in (1, threads))
    ratio = statistics.median(a / b for a, b in zip(samples[1], samples[threads]))
    return one, many, ratio, results[1], results[threads]


def time_call(name: str, fn, *, repeats: int, threads: int) -> tuple[Timing, object]:
    t0 = time.perf_counter()
    result = fn()
    first = time.perf_counter() - t0
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return Timing(name, threads, first, statistics.median(samples), min(samples), max(samples), repeats), result


def digest(array: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(array).tobytes()).hexdigest()[:16]


def machine() -> dict:
    from .. import _jit

    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"cpu": model, "cores": os.cpu_count(), "numba_threads": _jit.max_threads(),
            "threading_layer": _jit.threading_layer(), "python": platform.python_version(),
            "row_schedule": "interleaved (Weyl) row order over prange: every thread's block spans the image"}


def vector_width() -> str:
    """Which SIMD registers the block escape-time loop compiles to (a fresh, uncached compile)."""
    import re

    import numba

    from ..kernels import escape_time as et

    fresh = numba.njit(et._escape_block_row.py_func)
    buffers = [np.empty(et.BLOCK) for _ in range(4)]
    fresh(np.empty((1, et.BLOCK)), 0, 0, 0, 1, et.BLOCK, -0.75, 0.0, 3.0, 8, 4.0, False, *buffers)
    asm = "".join(fresh.inspect_asm().values())
    if re.search(r"%zmm", asm):
        return "AVX-512 (zmm: 8 doubles)"
    if re.search(r"%ymm", asm):
        return "AVX2 (ymm: 4 doubles)"
    if re.search(r"mulpd", asm):
        return "SSE2 (xmm: 2 doubles)"
    return "scalar"


def scaling(*, threads: int, size=(1920, 1080), n_max: int = 300, repeats: int = 3,
            factors=(0.25, 1.0, 4.0, 16.0), progress=lambda line: None) -> dict:
    """Terrain cost against pixel count: time per pixel and the fitted exponent of time ∝ pixels^k."""
    from .. import _jit
    from ..kernels.escape_time import escape_time

    _jit.set_threads(threads)
    points = []
    for factor in factors:
        cols, rows = (max(1, int(round(v * factor ** 0.5))) for v in size)
        timing, _ = time_call(f"escape time {cols}×{rows}", lambda: escape_time(
            (rows, cols), centre=(-0.75, 0.0), width=3.5, n_max=n_max, smooth=True), repeats=repeats, threads=threads)
        points.append({"pixels": rows * cols, "median_s": timing.median_s,
                       "ns_per_pixel": 1e9 * timing.median_s / (rows * cols)})
        progress(f"  {cols}×{rows}: {timing.median_s * 1e3:.1f} ms, {points[-1]['ns_per_pixel']:.1f} ns/pixel")
    exponent = float(np.polyfit(np.log([p["pixels"] for p in points]), np.log([p["median_s"] for p in points]), 1)[0])
    return {"points": points, "exponent": exponent}


def site_project(width_m: float, depth_m: float, cell_m: float = 0.5) -> str:
    """A project of the given size with a layered terrain, a basin, vegetation and a site plan whose
    zones, building and entrance scale with the site (for the pipeline-against-area curve)."""
    def box(x0, y0, x1, y1):
        return f"[[{x0 * width_m:g}, {y0 * depth_m:g}], [{x1 * width_m:g}, {y0 * depth_m:g}], " \
               f"[{x1 * width_m:g}, {y1 * depth_m:g}], [{x0 * width_m:g}, {y1 * depth_m:g}]]"
    return f"""name: site scaling {width_m:g} x {depth_m:g} m
seed: 5
site: {{width_m: {width_m:g}, depth_m: {depth_m:g}, cell_size_m: {cell_m:g}}}
terrain:
  method: layered
  h_min_m: 0.3
  h_max_m: 3.0
  layers:
    - {{method: mandelbrot, scale: macro}}
    - {{method: perlin, scale: meso, weight: 2.0}}
  post:
    - {{op: thermal, talus_deg: 30}}
water:
  frames: false
  bodies:
    - {{name: pond, area_m2: {0.02 * width_m * depth_m:g}}}
vegetation:
  species: [{{name: camphor, weight: 2}}, {{name: ginkgo}}, {{name: zelkova}}, {{name: nandina}}, {{name: azalea}},
            {{name: zoysia_lawn}}]
buildings:
  - {{name: block, polygon: {box(0.55, 0.75, 0.9, 0.9)}}}
entrances:
  - {{name: gate, point: [{0.5 * width_m:g}, 0]}}
zones:
  - {{name: play, function: leisure, group: children, polygon: {box(0.05, 0.05, 0.45, 0.45)}}}
  - {{name: wild, function: ecological, polygon: {box(0.55, 0.05, 0.95, 0.7)}}}
  - {{name: square, function: social, polygon: {box(0.05, 0.55, 0.45, 0.95)}}}
"""


def site_scaling(*, threads: int, sizes=((50, 40), (100, 80), (200, 160)), repeats: int = 1,
                 progress=lambda line: None) -> dict:
    """The whole pipeline (every stage and file) against site area at 0.5 m cells: time per cell and
    the fitted exponent of time ∝ area^k."""
    import tempfile
    from pathlib import Path

    from ..project import parse_project
    from ..pipeline import generate

    points = []
    with tempfile.TemporaryDirectory(prefix="fractscape-bench-") as tmp:
        for width, depth in sizes:
            project = parse_project(site_project(width, depth), f"site_{width}x{depth}.yaml")
            timing, result = time_call(f"generate {width}×{depth} m", lambda: generate(
                project, Path(tmp) / f"o{width}", threads=threads, force=True), repeats=repeats, threads=threads)
            cells = project.config.site.rows * project.config.site.columns
            stages = {k: v for k, v in result.report["timings_s"].items() if not k.startswith("write ")}
            points.append({"area_m2": width * depth, "cells": cells, "median_s": timing.median_s,
                           "us_per_cell": 1e6 * timing.median_s / cells, "stages_s": stages})
            progress(f"  site {width}×{depth} m ({cells:,} cells): {timing.median_s:.2f} s, "
                     f"{points[-1]['us_per_cell']:.1f} µs/cell")
    areas = np.log([p["area_m2"] for p in points])
    exponent = float(np.polyfit(areas, np.log([p["median_s"] for p in points]), 1)[0])
    # each stage's own exponent (stages that ran at every size and took a measurable time)
    per_stage = {}
    for name in points[0]["stages_s"]:
        times = [p["stages_s"].get(name, 0.0) for p in points]
        if name != "total" and min(times) > 1e-4:
            per_stage[name] = float(np.polyfit(areas, np.log(times), 1)[0])
    if per_stage:
        progress("  exponents per stage: " + ", ".join(f"{k} {v:.2f}" for k, v in per_stage.items()))
    return {"points": points, "exponent": exponent, "stage_exponents": per_stage}


def pipeline_timings(configs, *, threads: int, repeats: int = 3, progress=lambda line: None) -> list[dict]:
    """Whole `generate` runs (all outputs) of each project file, into a temporary folder."""
    import tempfile
    from pathlib import Path

    from ..project import load_project
    from ..pipeline import generate

    out = []
    for path in configs:
        project = load_project(path)
        with tempfile.TemporaryDirectory(prefix="fractscape-bench-") as tmp:
            timing, _ = time_call(f"generate {Path(path).name}", lambda: generate(project, Path(tmp) / "o", threads=threads),
                                  repeats=repeats, threads=threads)
        site = project.config.site
        out.append({**timing.as_dict(), "cells": site.rows * site.columns})
        progress(f"  generate {Path(path).name:<24} {threads} thr  median {timing.median_s:.2f} s "
                 f"(first run {timing.first_s:.2f} s)")
    return out


def startup(config, *, repeats: int = 3, progress=lambda line: None) -> dict:
    """Process start-up of `generate` (wall time minus the pipeline's own total) and of `--help`,
    beside `python -c "import numpy, numba"` and `python -c "import click"` measured alike."""
    import json
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    def wall(args):
        t0 = time.perf_counter()
        subprocess.run(args, check=True, capture_output=True, timeout=600)
        return time.perf_counter() - t0

    import compileall

    # an installed package has its bytecode (pip compiles it); a source checkout run with
    # PYTHONDONTWRITEBYTECODE would compile every module in every process and measure that instead
    compileall.compile_dir(str(Path(__file__).resolve().parents[1]), quiet=1)
    with tempfile.TemporaryDirectory(prefix="fractscape-bench-") as tmp:
        command = [sys.executable, "-m", "fractscape", "generate", str(config), "-o", str(Path(tmp) / "o"), "-q"]
        wall(command)                                         # warm the cache
        samples = []
        for _ in range(repeats):
            seconds = wall(command)
            report = json.loads((Path(tmp) / "o" / "report.json").read_text())
            samples.append((seconds, report["timings_s"]["total"], report["run"]["kernels"]))
    imports = statistics.median(wall([sys.executable, "-c", "import numpy, numba"]) for _ in range(repeats))
    click_import = statistics.median(wall([sys.executable, "-c", "import click"]) for _ in range(repeats))
    help_s = statistics.median(wall([sys.executable, "-m", "fractscape", "--help"]) for _ in range(repeats))
    start = statistics.median(w - total for w, total, _ in samples)
    out = {"generate_startup_s": start, "import_numpy_numba_s": imports,
           "startup_vs_import_numpy_numba": start / imports, "help_s": help_s, "import_click_s": click_import,
           "kernels_second_run": samples[-1][2]}
    progress(f"  start-up of generate {start:.2f} s = {out['startup_vs_import_numpy_numba']:.2f}× `import numpy, numba` "
             f"({imports:.2f} s); --help {help_s:.2f} s vs `import click` {click_import:.2f} s; "
             f"warm run kernels {samples[-1][2]}")
    return out


def cold_start(config, *, cache_dir=None, out_dir=None, progress=lambda line: None) -> dict:
    """A first `generate` of ``config`` with an empty kernel cache (a fresh NUMBA_CACHE_DIR), as after
    installing: the process wall time, the kernels it compiled and its pipeline's own time.

    ``cache_dir`` and ``out_dir`` (both empty or absent; default: temporary folders) keep the
    compiled kernels and the outputs, so a caller can run again on the warm cache."""
    import json
    import os
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory(prefix="fractscape-cold-") as tmp:
        cache = Path(cache_dir) if cache_dir is not None else Path(tmp) / "cache"
        out = Path(out_dir) if out_dir is not None else Path(tmp) / "o"
        if cache.exists() and any(cache.iterdir()):
            raise ValueError(f"cache_dir {cache} is not empty: a cold start needs an empty kernel cache")
        env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
        command = [sys.executable, "-m", "fractscape", "generate", str(config), "-o", str(out), "-q"]
        t0 = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True, timeout=1200, env=env)
        wall = time.perf_counter() - t0
        report = json.loads((out / "report.json").read_text())
    out = {"config": str(config), "wall_s": wall, "pipeline_s": report["timings_s"]["total"],
           "kernels": report["run"]["kernels"], "target_s": 60.0, "within_target": wall <= 60.0}
    progress(f"  cold first run of {Path(config).name}: {wall:.1f} s (target ≤ 60 s), kernels {out['kernels']}")
    return out


def written_array_bytes(out_dir) -> dict[str, int]:
    """Bytes of the arrays a run wrote, uncompressed at their stored types, per file kind: EXR
    channels (their pixel type), PNG rasters (mode's bytes per pixel), raw .r16 heightmaps and glTF
    binary chunks (vertex, index and texture buffers; scene.glb repeats the other three's)."""
    import os
    from pathlib import Path

    import OpenEXR
    from PIL import Image

    from ..io.scene_gltf import _read_glb

    bytes_per_pixel = {"1": 1, "L": 1, "P": 1, "LA": 2, "RGB": 3, "RGBA": 4, "I;16": 2, "I": 4, "F": 4}
    out: dict[str, int] = {}
    for path in sorted(Path(out_dir).iterdir()):
        kind = path.suffix.lstrip(".")
        if kind == "exr":
            size = sum(ch.pixels.nbytes for ch in OpenEXR.File(str(path)).channels().values())
        elif kind == "png":
            with Image.open(path) as image:
                size = image.size[0] * image.size[1] * bytes_per_pixel[image.mode]
        elif kind == "r16":
            size = path.stat().st_size
        elif kind == "glb":
            with open(path, "rb") as stream:        # the headers and JSON chunk only, not the BIN
                _, binary = _read_glb(stream, os.fstat(stream.fileno()).st_size, path.name)
            size = binary.length if binary is not None else 0
        else:
            continue
        out[kind] = out.get(kind, 0) + size
    return out


def peak_memory(config, *, overrides=(), progress=lambda line: None) -> dict:
    """Peak memory of a whole `generate` of ``config`` above the interpreter's, in a separate process:
    tracemalloc's peak (it sees NumPy's and Numba's allocations) and the process's maximum RSS, beside
    two sizes of what it outputs: its grids (every terrain.exr channel as the float64 array the
    stages hold) and every array it wrote (:func:`written_array_bytes`). ``overrides`` are ``--set``
    assignments (e.g. ``["grid.cell_size_m=0.25"]`` to measure how the peak grows with the grid)."""
    import json
    import subprocess
    import sys

    script = f"""
import json, resource, tempfile, tracemalloc
from pathlib import Path
from fractscape.benchmark import written_array_bytes
from fractscape.project import load_project
from fractscape.pipeline import generate
project = load_project({str(config)!r}, {list(overrides)!r})
with tempfile.TemporaryDirectory() as tmp:
    generate(project, Path(tmp) / "warm")               # libraries, kernels and caches in place first
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    result = generate(project, Path(tmp) / "o")
    peak = tracemalloc.get_traced_memory()[1] - base
    tracemalloc.stop()
    written = written_array_bytes(Path(tmp) / "o")
grid = result.report["grid"]
cells = grid["rows"] * grid["columns"]
arrays = 8 * cells * len(result.report["channels"])
print(json.dumps({{"peak_bytes": peak, "output_grid_bytes": arrays, "cells": cells, "written_array_bytes": written,
                   "max_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}}))
"""
    done = subprocess.run([sys.executable, "-c", script], check=True, capture_output=True, text=True, timeout=1200)
    out = json.loads(done.stdout.strip().splitlines()[-1])
    written = sum(out["written_array_bytes"].values())
    out["ratio"] = out["peak_bytes"] / out["output_grid_bytes"]
    out["ratio_to_written_arrays"] = out["peak_bytes"] / written
    out["target_ratio"] = 4.0
    mib = lambda n: f"{n / 2**20:.1f} MiB"   # noqa: E731
    setting = "".join(f" --set {o}" for o in overrides)
    progress(f"  peak memory of generate {config}{setting}: {mib(out['peak_bytes'])} above the interpreter (tracemalloc) "
             f"= {out['ratio']:.1f}× its {mib(out['output_grid_bytes'])} of output grids, "
             f"{out['ratio_to_written_arrays']:.1f}× the {mib(written)} of arrays it wrote "
             f"({', '.join(f'{k} {mib(v)}' for k, v in out['written_array_bytes'].items())}) "
             f"(target ≤ 4×); max RSS {out['max_rss_bytes'] / 2**20:.0f} MiB")
    return out


def lsystem_forest(plants: int, iterations: int):
    """Derive and interpret a forest: ``plants`` stochastic fractal plants (two weighted variants of
    X's production, a seed each) at ``iterations``; returns the turtle geometry."""
    from ..vegetation.lsystem import PLANAR, LSystem, derive_many, interpret_many

    system = LSystem("X", ["X -(1)-> F+[[X]-X]-F[-FX]+X", "X -(1)-> F-[[X]+X]+F[+FX]-X", "F -> FF"],
                     name="stochastic fractal plant")
    strings = derive_many([system], np.zeros(plants, np.int64), np.full(plants, iterations), np.arange(plants))
    return interpret_many(strings, step=1.0, angle_deg=25.0, frame=PLANAR)


def lsystem_scaling(*, threads: int, repeats: int = 3, progress=lambda line: None) -> dict:
    """L-system cost against plant count (16 … 256 at 6 iterations) and iterations (4 … 7, 16 plants):
    fitted exponents of time ∝ plants^k and time per segment."""
    from .. import _jit

    _jit.set_threads(threads)
    out = {}
    for label, cases in (("plants", [(p, 6) for p in (16, 64, 256)]), ("iterations", [(16, i) for i in (4, 5, 6, 7)])):
        points = []
        for plants, iterations in cases:
            timing, g = time_call(f"L-system {plants} plants × {iterations} it",
                                  lambda: lsystem_forest(plants, iterations), repeats=repeats, threads=threads)
            segments = int(g.seg_start.shape[0])
            points.append({"plants": plants, "iterations": iterations, "segments": segments,
                           "median_s": timing.median_s, "ns_per_segment": 1e9 * timing.median_s / segments})
            progress(f"  L-system {plants:4d} plants × {iterations} iterations: {segments:,} segments, "
                     f"{timing.median_s * 1e3:.1f} ms, {points[-1]['ns_per_segment']:.1f} ns/segment")
        x = [p[label] for p in points] if label == "plants" else [p["segments"] for p in points]
        out[label] = {"points": points, "exponent": float(np.polyfit(np.log(x), np.log([p["median_s"] for p in points]), 1)[0]),
                      "exponent_of": "plants" if label == "plants" else "segments"}
    return out


def box_against_porespy(at, threads: int, checks: dict, ratios: dict, *, side: int = 2048, reps: int = 1,
                        progress=lambda line: None) -> None:
    """Boundary-mode box counting on a side² binary image (a thresholded fBm field, a fractal
    boundary) against porespy's ``metrics.boxcount`` on its own box sizes: the same counts, and
    the speed ratio of the kernel (1 and N threads) to that call."""
    from ..kernels.box_counting import box_counts
    from ..kernels.noise import fractal_noise

    try:
        import porespy
    except ImportError:
        progress("  (porespy not installed: pip install '.[bench]' to compare box counting with porespy)")
        return
    porespy.settings.tqdm["disable"] = True
    mask = fractal_noise((side, side), cell_size_m=1.0, wavelength_m=side / 4, seed=3, octaves=8) > 0.5
    t_ps, result = at(1, f"porespy metrics.boxcount {side}² (boundary)", lambda: porespy.metrics.boxcount(mask),
                      reps=reps)
    sizes = np.asarray(result.size, dtype=np.int64)
    mine1, counts = at(1, f"box counting {side}² (boundary, porespy sizes)",
                       lambda: box_counts(mask, sizes, mode="boundary"))
    minen, counts_n = at(threads, f"box counting {side}² (boundary, porespy sizes)",
                         lambda: box_counts(mask, sizes, mode="boundary"))
    checks["box counts equal porespy's metrics.boxcount"] = bool(
        np.array_equal(counts, np.asarray(result.count)) and np.array_equal(counts, counts_n))
    ratios["box counting: N threads vs porespy"] = t_ps.median_s / minen.median_s
    ratios["box counting per thread: fractscape vs porespy"] = t_ps.median_s / mine1.median_s


def run_bench(*, threads: int, size=(1920, 1080), n_max: int = 300, repeats: int = 5,
              quick: bool = False, progress=lambda line: None) -> dict:
    """Run every case; returns the figures (the --json document)."""
    from .. import _jit
    from ..analysis.dimension import box_counting_dimension
    from ..kernels.diamond_square import diamond_square
    from ..kernels.escape_time import escape_time
    from ..kernels.noise import fractal_noise
    from ..kernels.slope import slope_deg
    from . import baselines

    cols, rows = size
    shape = (rows, cols)
    whole = dict(centre=(-0.75, 0.0), width=3.5)
    asymmetric = dict(centre=(-0.75, 0.45), width=3.5)
    timings: list[Timing] = []
    checks: dict[str, bool] = {}
    ratios: dict[str, float] = {}

    slow = 1 if quick else min(repeats, SLOW_BASELINE_REPEATS)       # timed calls of a slow baseline

    def pair(name, fn, reps=repeats):
        """1 thread and N, timed in alternation so that the machine's load falls on both alike;
        the ratio is the median of each pair's 1-thread / N-thread time."""
        one, many, ratio, r1, rn = time_pair(name, fn, threads=threads, repeats=reps)
        timings.extend([one, many])
        for t in (one, many):
            progress(f"  {name:<44} {t.threads} thr  median {t.median_s * 1e3:9.1f} ms "
                     f"(min {t.min_s * 1e3:.1f}, max {t.max_s * 1e3:.1f}; first call {t.first_s * 1e3:.0f} ms)")
        return one, many, ratio, r1, rn

    def at(n, name, fn, reps=repeats):
        _jit.set_threads(n)
        timing, result = time_call(name, fn, repeats=reps, threads=n)
        timings.append(timing)
        progress(f"  {name:<44} {n} thr  median {timing.median_s * 1e3:9.1f} ms "
                 f"(min {timing.min_s * 1e3:.1f}, max {timing.max_s * 1e3:.1f}; first call {timing.first_s * 1e3:.0f} ms)")
        return timing, result

    # Mandelbrot terrain at the paper's setting, 1 thread and N, and the NumPy baselines
    terrain = lambda: escape_time(shape, n_max=n_max, smooth=False, **whole)  # noqa: E731
    t1, tn, ratio, c1, cn = pair("escape time (integer N)", terrain)
    checks["escape time identical for 1 and N threads"] = digest(c1) == digest(cn)
    ratios["escape time: N threads vs 1"] = ratio
    # the default window is symmetric about the real axis: the kernel iterates one row of each
    # conjugate pair and copies it; the same kernel iterating every row, for comparison
    tf, cf = at(threads, "escape time (integer N), every row iterated",
                lambda: escape_time(shape, n_max=n_max, smooth=False, mirror=False, **whole))
    checks["escape time: conjugate rows copied equal every row iterated"] = digest(cf) == digest(cn)
    base_shape = (rows // 4, cols // 4) if quick else shape
    scale = (shape[0] * shape[1]) / (base_shape[0] * base_shape[1])
    b_plain, plain = at(1, "NumPy baseline, active set (no shortcut)",
                        lambda: baselines.numpy_escape_counts(base_shape, n_max=n_max, **whole), reps=slow)
    b_card, _ = at(1, "NumPy baseline, active set + cardioid",
                   lambda: baselines.numpy_escape_counts(base_shape, n_max=n_max, cardioid=True, **whole), reps=slow)
    same = escape_time(base_shape, n_max=n_max, smooth=False, **whole)
    checks["kernel counts equal the NumPy baseline"] = bool(np.array_equal(same, plain))
    ratios["escape time: N threads vs NumPy (no shortcut)"] = b_plain.median_s * scale / tn.median_s
    ratios["escape time: N threads vs NumPy (cardioid)"] = b_card.median_s * scale / tn.median_s
    ratios["escape time, every row iterated: N threads vs NumPy (no shortcut)"] = b_plain.median_s * scale / tf.median_s
    # like for like: both skip the cardioid and period-2 bulb, both iterate every row
    ratios["escape time like for like: N threads vs NumPy (same shortcut, every row)"] = \
        b_card.median_s * scale / tf.median_s
    for label, seconds in PAPER_ROWS:
        ratios[f"escape time: N threads vs {label} (other hardware)"] = seconds / tn.median_s

    # raw throughput without the interior shortcut: the block loop against the plain per-pixel loop
    seahorse = dict(centre=(-0.7435, 0.1314), width=0.01)
    raw = lambda vectorised: escape_time(shape, n_max=n_max, smooth=False, vectorised=vectorised, **seahorse)  # noqa: E731
    v1, counts = at(1, "escape time, boundary window, block loop", lambda: raw(True))
    p1, plain_counts = at(1, "escape time, boundary window, per-pixel loop", lambda: raw(False))
    checks["block loop counts equal the per-pixel loop"] = bool(np.array_equal(counts, plain_counts))
    ratios["raw escape time per thread: block loop vs per-pixel loop"] = p1.median_s / v1.median_s
    v1.extra["iterations_per_s"] = float(counts.sum() / v1.median_s)
    p1.extra["iterations_per_s"] = float(plain_counts.sum() / p1.median_s)
    v1.extra["vector_width"] = vector_width()
    progress(f"  block loop: {v1.extra['iterations_per_s']:.3g} iterations/s per thread, "
             f"{v1.extra['vector_width']}; per-pixel loop {p1.extra['iterations_per_s']:.3g}")

    # load balance on an asymmetric window
    skew = lambda: escape_time(shape, n_max=n_max, smooth=True, **asymmetric)  # noqa: E731
    _, _, ratios["asymmetric window: N threads vs 1"], _, _ = pair("escape time, asymmetric window", skew)

    height = terrain() / n_max * 3.0
    at(threads, "slope eq. (6)", lambda: slope_deg(height, 0.5))
    noise = lambda: fractal_noise(shape, cell_size_m=1.0, wavelength_m=100.0, seed=1, octaves=6)  # noqa: E731
    n1, nn, ratio, f1, fn_ = pair("Perlin fBm, 6 octaves", noise)
    checks["fBm identical for 1 and N threads"] = digest(f1) == digest(fn_)
    ratios["fBm: N threads vs 1"] = ratio
    try:
        from pyfastnoiselite.pyfastnoiselite import FastNoiseLite, FractalType, NoiseType
    except ImportError:
        progress("  (pyfastnoiselite not installed: pip install '.[bench]' to compare with FastNoiseLite)")
    else:
        fnl = FastNoiseLite(1)
        fnl.noise_type = NoiseType.NoiseType_Perlin
        fnl.fractal_type = FractalType.FractalType_FBm
        fnl.fractal_octaves, fnl.fractal_lacunarity, fnl.fractal_gain, fnl.frequency = 6, 2.0, 0.5, 0.01
        ys, xs = np.mgrid[0:rows, 0:cols].astype(np.float32)
        coords = np.stack([xs.ravel(), ys.ravel()])
        f_fnl, _ = at(1, "FastNoiseLite (pyfastnoiselite) Perlin fBm, 6 octaves", lambda: fnl.gen_from_coords(coords))
        ratios["fBm per thread: fractscape vs FastNoiseLite"] = f_fnl.median_s / n1.median_s
    ds_size = 257 if quick else 1025
    # a (ds_size − 1)² site with λ = its side: one coarse square, a ds_size² lattice as in the thesis
    d_fast, _ = at(threads, f"diamond-square {ds_size}² lattice",
                   lambda: diamond_square((ds_size - 1, ds_size - 1), cell_size_m=1.0,
                                          wavelength_m=float(ds_size - 1), roughness=0.6, seed=1))
    d_slow, _ = at(1, f"pure-Python diamond-square {ds_size}² (thesis)",
                   lambda: baselines.python_diamond_square(ds_size, 0.6), reps=slow)
    ratios["diamond-square: kernel vs pure Python"] = d_slow.median_s / d_fast.median_s
    mask = height > 1.0
    at(threads, "box counting (occupied)", lambda: box_counting_dimension(mask))
    at(threads, "box counting (boundary, porespy sizes)", lambda: box_counting_dimension(mask, mode="boundary"))
    box_against_porespy(at, threads, checks, ratios, side=512 if quick else 2048, reps=slow, progress=progress)

    # L-system rewriting + turtle for a forest, 1 and N threads, against Python strings
    plants, iterations = (16, 5) if quick else (64, 6)
    l1, ln, ratio, g1, gn = pair(f"L-system forest: {plants} plants × {iterations} it",
                                 lambda: lsystem_forest(plants, iterations))
    checks["L-system forest identical for 1 and N threads"] = (digest(g1.seg_start) == digest(gn.seg_start)
                                                              and digest(g1.seg_end) == digest(gn.seg_end))
    ratios["L-system forest: N threads vs 1"] = ratio
    ln.extra["segments"] = int(gn.seg_start.shape[0])
    py, segments = at(1, f"pure-Python L-system plant × {iterations} it (one plant)",
                      lambda: baselines.python_lsystem_plant(iterations), reps=slow)
    ratios["L-system forest: N threads vs pure Python strings"] = py.median_s * plants / ln.median_s
    # a ripple frame of eq. (11) over the whole grid, against the NumPy expression
    from ..kernels.ripple import ripple_frame

    rng = np.random.default_rng(1)
    b_h, phase = rng.uniform(-1.0, 1.0, shape), rng.uniform(0.0, 2 * np.pi, shape)
    amp, freq = np.full(shape, 0.05), np.full(shape, 0.75)
    frame = np.empty(shape)

    def ripple():
        ripple_frame(b_h, phase, amp, freq, 0.4, frame)
        return frame.copy()

    r1, rn, ripple_ratio, w1, wn = pair("ripple frame eq. (11)", ripple)
    checks["ripple frame identical for 1 and N threads"] = digest(w1) == digest(wn)
    rnp, wnp = at(1, "NumPy ripple frame (A·sin(2πft + φ)·B)",
                  lambda: amp * np.sin(2 * np.pi * freq * 0.4 + phase) * b_h)
    checks["ripple frame equals the NumPy expression"] = bool(np.allclose(wn, wnp, rtol=0, atol=1e-15))
    ratios["ripple frame: N threads vs NumPy"] = rnp.median_s / rn.median_s
    ratios["ripple frame: N threads vs 1"] = ripple_ratio
    one = lsystem_forest(1, iterations)
    checks["L-system segment count equals the closed form 3/2 (4^n − 2^n)"] = (
        one.seg_start.shape[0] == len(segments) == 3 * (4 ** iterations - 2 ** iterations) // 2)
    _jit.set_threads(threads)
    return {"machine": machine(), "settings": {"size": list(size), "n_max": n_max, "repeats": repeats,
                                               "threads": threads, "quick": quick},
            "timings": [t.as_dict() for t in timings], "ratios": ratios, "checks": checks}
