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
transient part, not their sum. Each stage and each output estimates its own transient part
beside its declaration (``peak_bytes(config)``); this module holds the kept part, adds the
largest step to it and refuses a run that cannot fit. docs/performance-history.md ("The resource estimate, refitted") gives
the measurements (``python bench/memory_stages.py CONFIG [--set site.cell_size_m=0.25]``).
"""

from __future__ import annotations

import math
import os
import re

from .errors import ResourceError

__all__ = ["FIXED_BYTES", "GRID_BYTES_PER_CELL", "INPUT_GRID_BYTES", "estimate_peak_bytes", "available_bytes", "parse_size",
           "format_bytes", "check_memory"]

#: the preview's picture (Pillow's map layers, at most 2 × 720 × 960 pixels each), the grown variants
#: (4–8.6 MiB kept) and vegetation.glb's buffers (12.3 MiB on A, 23.7 on C, whatever the cell)
FIXED_BYTES = 40 * 2 ** 20
#: kept to the end of the stages: measured 94.8 (A) and 107.3 (C) B a cell
GRID_BYTES_PER_CELL = 112
#: a real site's input grid (float64): the existing ground, the distance inside the boundary
INPUT_GRID_BYTES = 8


def estimate_peak_bytes(config, stages, outputs) -> dict:
    """The peak memory a run of ``config`` should need.

    Returns
    -------
    dict
        ``{"total": bytes, "fixed": …, "grids": …, ["inputs": …,] <step name>: …}``, with
        total = fixed + grids + inputs (a real site's existing ground and boundary) + max over the steps.

    Notes
    -----
    Each stage and each output estimates its own transient peak beside its declaration
    (``stage.peak_bytes(config)``, ``Output.peak_bytes(config)``); stages and writers run one after
    another and free what they do not keep, so the guard adds the largest of them to what is kept.
    """
    cells = config.site.rows * config.site.columns
    parts = {"fixed": FIXED_BYTES, "grids": cells * GRID_BYTES_PER_CELL}
    site = config.site
    inputs = (INPUT_GRID_BYTES if site.ground is not None else 0) + (INPUT_GRID_BYTES if site.boundary is not None
                                                                     else 0)
    if inputs:      # the existing ground and the boundary's distance, kept from the start
        parts["inputs"] = cells * inputs
    for step in list(stages) + list(outputs):
        parts[step.name] = int(step.peak_bytes(config))
    transient = max((v for k, v in parts.items() if k not in ("fixed", "grids", "inputs")), default=0)
    parts["total"] = parts["fixed"] + parts["grids"] + parts.get("inputs", 0) + transient
    return parts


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


def check_memory(config, stages, outputs, *, limit_bytes: int | None = None) -> dict:
    """Refuse a run that cannot fit, before it allocates.

    Parameters
    ----------
    config : ProjectConfig
        The run's project.
    limit_bytes : int, optional
        The most the run may use (``--max-memory``); default: the memory available now.
    stages, outputs : sequences
        The enabled stages and planned outputs (:func:`fractscape.pipeline.planned_steps`).

    Returns
    -------
    dict
        The estimate (:func:`estimate_peak_bytes`).

    Raises
    ------
    ResourceError
        When the estimate exceeds the limit: one line with the grid, the largest part and the
        cell size that would fit (memory falls with its square); exit code 2 on the command line.
    """
    estimate = estimate_peak_bytes(config, stages, outputs)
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
