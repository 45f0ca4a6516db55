"""Resource guard: estimate a run's peak memory before allocating, refuse what cannot fit.

The estimate is a conservative model calibrated with tracemalloc (which sees NumPy's and
Numba's allocations) on the shipped communities: a fixed part for the libraries and the
preview figure, a part per grid cell for the grids the stages keep (height, slope, dimension,
splat, normals, material, masks), and one transient part per step that needs more for a
while: the diamond-square lattices, the vegetation, the water, the design layer (routing
and zones), and the writers (preview and mesh). Stages run one after another and free what
they do not keep, so the peak is the kept grids plus the largest transient part, not
their sum. docs/performance.md gives the measurements.
"""

from __future__ import annotations

import math
import os
import re

import numpy as np

from .errors import ResourceError

FIXED_BYTES = 40 * 2 ** 20
GRID_BYTES_PER_CELL = 240
PREVIEW_BYTES_PER_CELL = 160
MESH_BYTES_PER_CELL = 64       # the streamed terrain.glb: its row blocks, the albedo texture and its PNG
LATTICE_BYTES_PER_POINT = 16
CANDIDATE_BYTES = 200          # deviates (8 doubles), position, slope, dimension, species, class, radius…
COVER_BYTES_PER_SUBCELL = 1
ROUTING_BYTES_PER_CELL = 100   # the search's 21 B a cell, its inputs' copies, target masks, reach grids
ZONE_BYTES_PER_CELL = 40       # per zone: inside mask, blend weight, mound field, check masks


def estimate_peak_bytes(config) -> dict:
    """{"total": bytes, and the parts}: the peak memory a run of ``config`` should need,
    ``fixed + grids + max(lattices, vegetation, water, design, preview + mesh)``."""
    from .config.model import SCALE_PRESETS
    from .kernels.diamond_square import lattice_levels

    site = config.site
    cells = site.rows * site.columns
    parts = {"fixed": FIXED_BYTES, "grids": cells * GRID_BYTES_PER_CELL,
             "preview": cells * PREVIEW_BYTES_PER_CELL if config.output.preview else 0,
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
    parts["design"] = (cells * (ROUTING_BYTES_PER_CELL if config.entrances else 0)
                       + cells * ZONE_BYTES_PER_CELL * len(config.zones))
    transient = max(parts["lattices"], parts["vegetation"], parts["water"], parts["design"],
                    parts["preview"] + parts["mesh"])
    parts["total"] = parts["fixed"] + parts["grids"] + transient
    return parts


def vegetation_bytes(config) -> int:
    """Candidates of the placement lattice and the canopy-cover raster (the grown plants are small)."""
    from .plants import resolved_species
    from .stages.vegetation import COVER_SUBSAMPLE, MAX_COVER_SUBCELLS, candidate_pitch_m

    site = config.site
    species = [s for s in resolved_species(config.vegetation) if s.kind in ("arbor", "shrub")]
    if not species:
        return 0
    r_min = min(math.sqrt(s.canopy_m2[0] / math.pi) for s in species)
    pitch = candidate_pitch_m(site.width_m, site.depth_m, r_min, 1.0 - config.vegetation.canopy_overlap)
    candidates = math.ceil(site.width_m / pitch) * math.ceil(site.depth_m / pitch)
    cells = site.rows * site.columns
    subcells = min(cells * COVER_SUBSAMPLE ** 2, max(cells, MAX_COVER_SUBCELLS))
    return candidates * CANDIDATE_BYTES + subcells * COVER_BYTES_PER_SUBCELL + cells * 8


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
    from .shoreline import (BAND_SIGMA_SHARE, DEFAULT_ROUGHNESS_SHARE, MAX_LEVELS, MIN_LEVELS, ROUGHNESS_STEPS,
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
