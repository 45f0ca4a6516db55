"""Resource guard: estimate a run's peak memory before allocating, refuse what cannot fit.

The estimate is a conservative model calibrated with tracemalloc (which sees NumPy's and
Numba's allocations) on communities A and C at 0.5 and 0.25 m cells, so that its per-cell
constants are the slopes between two grid sizes, not one project's total: a fixed part (the
preview's canvas, the grown plant variants and their mesh buffers), a part per grid cell for
what the stages keep for the writers (height, slope, dimension, the class and mask grids, the
maps in their stored types, the layout's masks, the reach grid), and one transient part per
step that needs more for a while: the diamond-square lattices, the vegetation, the water, the
design layer (zones and routing), and the largest writer. Stages and writers run one after
another and free what they do not keep, so the peak is the kept part plus the largest
transient part, not their sum. docs/performance.md ("The resource estimate, refitted") gives
the measurements (``python bench/memory_stages.py CONFIG [--set site.cell_size_m=0.25]``).
"""

from __future__ import annotations

import math
import os
import re

import numpy as np

from .errors import ResourceError

#: the preview's figure and canvas (16.7–20.2 MiB above its grid on A and C), the grown variants
#: (4–8.6 MiB kept) and vegetation.glb's buffers (12.3 MiB on A, 23.7 on C, whatever the cell)
FIXED_BYTES = 40 * 2 ** 20
#: kept to the end of the stages: measured 94.8 (A) and 107.3 (C) B a cell
GRID_BYTES_PER_CELL = 112
#: the preview's images: matplotlib's copy of each RGBA image, its masks and resampling (45.6–45.8)
PREVIEW_BYTES_PER_CELL = 48
#: terrain.exr's float32 copy of each channel (4 B a channel; measured 36 B on C's 9 channels)
EXR_BYTES_PER_CHANNEL = 4
#: the streamed terrain.glb: a block of rows and the texture's PNG (1.6–1.9 MiB at both cell sizes)
MESH_BYTES_PER_CELL = 8
LATTICE_BYTES_PER_POINT = 16
CANDIDATE_BYTES = 80           # position, slope, dimension, species, class, radius, a block's deviates
COVER_BYTES_PER_SUBCELL = 1
VEGETATION_BYTES_PER_CELL = 24  # the stage's per-cell grids beside the cover raster (38 B a cell with it)
#: the zones stage and the design checks: zone masks and blend weights, the search's 21 B a cell,
#: its inputs' copies, target masks, reach grids (measured 89–104 B a cell on A and C, 4 and 6 zones)
DESIGN_BYTES_PER_CELL = 96
ZONE_BYTES_PER_CELL = 2        # per zone: its inside mask and check mask


def estimate_peak_bytes(config) -> dict:
    """{"total": bytes, and the parts}: the peak memory a run of ``config`` should need,
    ``fixed + grids + max(lattices, vegetation, water, design, writers)``, where ``writers`` is
    the largest of the preview, terrain.exr and the mesh."""
    from .config.model import SCALE_PRESETS
    from .kernels.diamond_square import lattice_levels

    site = config.site
    cells = site.rows * site.columns
    parts = {"fixed": FIXED_BYTES, "grids": cells * GRID_BYTES_PER_CELL,
             "preview": cells * PREVIEW_BYTES_PER_CELL if config.output.preview else 0,
             "exr": cells * EXR_BYTES_PER_CHANNEL * exr_channels(config),
             "mesh": cells * MESH_BYTES_PER_CELL if config.output.mesh else 0, "lattices": 0}
    if config.terrain.method == "layered":
        for layer in config.terrain.layers:
            if layer.method != "diamond_square":
                continue
            wavelength = layer.wavelength_m or SCALE_PRESETS[layer.scale]["wavelength_m"]
            k_r, levels = lattice_levels(site.depth_m, wavelength, site.cell_size_m)
            k_c, _ = lattice_levels(site.width_m, wavelength, site.cell_size_m)
            points = (k_r * 2 ** levels + 1) * (k_c * 2 ** levels + 1)
            parts["lattices"] = max(parts["lattices"], points * LATTICE_BYTES_PER_POINT)
    parts["vegetation"] = vegetation_bytes(config) if config.vegetation.enabled else 0
    parts["water"] = water_bytes(config) if config.water.bodies else 0
    parts["design"] = (cells * (DESIGN_BYTES_PER_CELL + ZONE_BYTES_PER_CELL * len(config.zones))
                       if config.zones or config.entrances else 0)
    transient = max(parts["lattices"], parts["vegetation"], parts["water"], parts["design"],
                    parts["preview"], parts["exr"], parts["mesh"])
    parts["total"] = parts["fixed"] + parts["grids"] + transient
    return parts


def exr_channels(config) -> int:
    """terrain.exr's channels: height, slope, dimension and material, and zone, path, vegetation,
    water mask and depth where the project has them."""
    return (4 + (1 if config.zones else 0) + (1 if config.entrances else 0) + (1 if config.vegetation.enabled else 0)
            + (2 if config.water.bodies else 0))


def vegetation_bytes(config) -> int:
    """Candidates of the placement lattice and the canopy-cover raster (the grown plants are small)."""
    from .vegetation.species import resolved_species
    from .vegetation.stage import COVER_SUBSAMPLE, MAX_COVER_SUBCELLS, candidate_pitch_m

    site = config.site
    species = [s for s in resolved_species(config.vegetation) if s.kind in ("arbor", "shrub")]
    if not species:
        return 0
    r_min = min(math.sqrt(s.canopy_m2[0] / math.pi) for s in species)
    pitch = candidate_pitch_m(site.width_m, site.depth_m, r_min, 1.0 - config.vegetation.canopy_overlap)
    candidates = math.ceil(site.width_m / pitch) * math.ceil(site.depth_m / pitch)
    cells = site.rows * site.columns
    subcells = min(cells * COVER_SUBSAMPLE ** 2, max(cells, MAX_COVER_SUBCELLS))
    return candidates * CANDIDATE_BYTES + subcells * COVER_BYTES_PER_SUBCELL + cells * VEGETATION_BYTES_PER_CELL


def water_bytes(config) -> int:
    """The shoreline lattice of the largest body ((2^L + 1)² points, L from the body's square,
    widened by its widest band, over ``shoreline_detail``): the fBm field that F is built in
    (8 B a point), the first pass of the band w(x) over the outline's columns (at most 8 B) and the
    outline's nearest-edge codes from which s is recomputed (1 B up to 128 vertices); then the
    ripple field's lattice and the water grids (a height copy, the slope, the depth). Community C's
    water stage measured +16.6 MiB at 0.5 m and +64.0 MiB at 0.25 m (``python
    bench/memory_stages.py configs/community_c.yaml [--set site.cell_size_m=0.25]``) against 72 and
    84 MiB from this formula (its widest band takes L = 11 at both)."""
    from .kernels.polygon import edge_code_dtype
    from .water.shoreline import (BAND_SIGMA_SHARE, DEFAULT_ROUGHNESS_SHARE, MAX_LEVELS, MIN_LEVELS, ROUGHNESS_STEPS,
                            polygon_area, shoreline_detail)

    site = config.site
    largest = 0
    for body in config.water.bodies:
        if body.outline is not None:
            xs, ys = zip(*body.outline)
            size = max(max(xs) - min(xs), max(ys) - min(ys))
            radius = max(0.5 * size, math.sqrt(abs(polygon_area(np.asarray(body.outline, dtype=float))) / math.pi))
        else:
            radius = math.sqrt(body.area_m2 / math.pi)
            size = 2 * radius
        band = body.roughness_m or ROUGHNESS_STEPS[-1] * DEFAULT_ROUGHNESS_SHARE * radius
        side = size + 2 * band * (2 + 3 * BAND_SIGMA_SHARE)          # the band lies outside, 2w wide
        detail = shoreline_detail(body.dimension, site.cell_size_m)
        levels = min(MAX_LEVELS, max(MIN_LEVELS, math.ceil(math.log2(side / detail))))
        vertices = len(body.outline) if body.outline is not None else 48     # basin_outline's
        per_point = 8 + 8 + edge_code_dtype(vertices).itemsize                # F, w(x)'s first pass, s's codes
        largest = max(largest, ((1 << levels) + 1) ** 2 * per_point)
    ripple_side = (1 << max(1, math.ceil(math.log2(max(site.rows, site.columns))))) + 1
    return largest + ripple_side ** 2 * 8 + site.rows * site.columns * 8 * 3


def available_bytes() -> int | None:
    """MemAvailable from /proc/meminfo (Linux), else free physical pages; None if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def parse_size(text: str) -> int:
    """'512M', '4G', '1.5GiB', '2000000' → bytes (binary multiples)."""
    match = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*([kKmMgGtT]?)(i?[bB])?\s*", text)
    if not match:
        raise ValueError(f"expected a size such as 512M or 4G, got {text!r}")
    factor = 1024 ** " kmgt".index(match.group(2).lower() or " ")
    return int(float(match.group(1)) * factor)


def format_bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if n < 1024 or unit == "TiB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024
    return f"{n:.1f} TiB"


def check_memory(config, *, limit_bytes: int | None = None) -> dict:
    """Raise :class:`ResourceError` (exit 2) when the estimate exceeds ``limit_bytes`` or the
    memory available; return the estimate otherwise."""
    estimate = estimate_peak_bytes(config)
    available = available_bytes()
    limit, source = (limit_bytes, "--max-memory") if limit_bytes is not None else (available, "available")
    if limit is not None and estimate["total"] > limit:
        site = config.site
        biggest = max((k for k in estimate if k not in ("total", "fixed")), key=lambda k: estimate[k])
        factor = math.sqrt(estimate["total"] / max(limit, 1))
        raise ResourceError(
            f"this run needs an estimated {format_bytes(estimate['total'])} of memory for a "
            f"{site.rows} × {site.columns} grid (most of it: {biggest}), more than the "
            f"{format_bytes(limit)} {source}; raise site.cell_size_m to about "
            f"{site.cell_size_m * factor:.3g} m (memory falls with its square)"
            + (", or set output.mesh=false / output.preview=false" if config.output.mesh or config.output.preview else ""))
    return estimate
