"""Materials stage: a material per cell from height and slope (thesis 3.2.2), with splat weights.

Weights per cell (each a smooth step of width ``blend`` around its threshold):

    stone = max(step(slope; stone_slope_deg), step(height share; stone_height_share))
    grass = (1 − stone) · (1 − step(slope; grass_slope_deg)) · (1 − step(height share; grass_height_share))
    soil  = 1 − stone − grass
    sand  = 1 on water and fading out over 1.5 m of shore (when there is water), the others × (1 − sand)

so they sum to one by construction; the class of a cell is the largest weight. Height shares
run from the lowest point over max(relief, 0.1 m), so a nearly flat site has no "high ground".
"""

from __future__ import annotations

import numpy as np

from ..colour import albedo_srgb_u8, encode_normals_u8, quantise_weights_u8
from ..kernels.surface import surface_normals
from ..stage_spec import StageSpec
from .palette import ALBEDO_LINEAR, MATERIALS

__all__ = [ "smooth_step", "MIN_RELIEF_M", "material_weights", "SHORE_SAND_M",
           "add_shore_sand", "MaterialsStage"]

def smooth_step(value: np.ndarray, threshold: float, width: float) -> np.ndarray:
    """0 below threshold − width/2, 1 above threshold + width/2, smoothstep between (a hard step for width 0).

    Parameters
    ----------
    value : float array
        Values to step (degrees of slope, height shares).
    threshold : float
        Centre of the step, in ``value``'s unit.
    width : float
        Width of the transition, in ``value``'s unit; ≤ 0 gives a hard step.

    Returns
    -------
    float64 array of ``value``'s shape
        Weights in [0, 1]; for a hard step 1 where ``value`` > ``threshold``, else 0.

    Notes
    -----
    With t = clip((value − (threshold − width/2)) / width, 0, 1) the weight is t²·(3 − 2t).
    """
    if width <= 0:
        return (value > threshold).astype(np.float64)
    t = np.clip((value - (threshold - 0.5 * width)) / width, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


#: height shares are taken over at least this relief, so that a nearly flat site does not
#: turn its last centimetres into "high ground"
MIN_RELIEF_M = 0.1


def material_weights(height: np.ndarray, slope_deg: np.ndarray, config) -> np.ndarray:
    """Splat weights, shape (rows, cols, 4) in MATERIALS order, summing to 1 per cell.

    Parameters
    ----------
    height : (rows, cols) float array
        Terrain height in metres.
    slope_deg : (rows, cols) float array
        Slope in degrees.
    config : MaterialsConfig
        Thresholds and blend widths.

    Returns
    -------
    (rows, cols, 4) float64 array
        Weights of grass, soil, stone and sand (MATERIALS order), summing to 1 per cell; sand is 0
        here (:func:`add_shore_sand` adds it).

    Notes
    -----
    As the module docstring gives them (thesis 3.2.2): stone = max(step(slope; stone_slope_deg),
    step(share; stone_height_share)), grass = (1 − stone) · (1 − step(slope; grass_slope_deg)) ·
    (1 − step(share; grass_height_share)), soil = 1 − stone − grass, each step a
    :func:`smooth_step` of width blend_deg or blend_share, with the height share
    (h − min h) / max(relief, MIN_RELIEF_M).
    """
    lo, hi = float(height.min()), float(height.max())
    share = (height - lo) / max(hi - lo, MIN_RELIEF_M)
    stone = np.maximum(smooth_step(slope_deg, config.stone_slope_deg, config.blend_deg),
                       smooth_step(share, config.stone_height_share, config.blend_share))
    gentle = 1.0 - smooth_step(slope_deg, config.grass_slope_deg, config.blend_deg)
    low = 1.0 - smooth_step(share, config.grass_height_share, config.blend_share)
    grass = (1.0 - stone) * gentle * low
    soil = 1.0 - stone - grass
    sand = np.zeros_like(height)
    return np.stack([grass, soil, stone, sand], axis=-1)


#: sand on the shore: the beds and a strip of this width outside the waterline
SHORE_SAND_M = 1.5


def add_shore_sand(weights: np.ndarray, water_mask: np.ndarray, cell_size_m: float) -> np.ndarray:
    """Sand weight 1 on water cells, fading to 0 over SHORE_SAND_M outside them.

    Parameters
    ----------
    weights : (rows, cols, 4) float array
        Splat weights in MATERIALS order (:func:`material_weights`).
    water_mask : (rows, cols) array
        Water where ≥ 0.5 (the water stage's uint8 ``water_mask``).
    cell_size_m : float
        Cell edge in metres.

    Returns
    -------
    (rows, cols, 4) float64 array
        A new array: sand = clip(1 − d / SHORE_SAND_M, 0, 1), d the distance in metres to the nearest
        water cell, and the other weights scaled by (1 − sand), so the four still sum to one (the
        sand channel of ``weights`` is replaced).
    """
    from scipy.ndimage import distance_transform_edt

    distance = distance_transform_edt(water_mask < 0.5) * cell_size_m
    sand = np.clip(1.0 - distance / SHORE_SAND_M, 0.0, 1.0)
    out = weights * (1.0 - sand)[..., None]
    out[..., 3] = sand
    return out


class MaterialsStage:
    """Adds the grid ``material`` (class index into MATERIALS, uint8) and the maps the writers
    need, in the types the files store them in: ``splat`` (rows, cols, 4) uint8 weights summing
    to 255 (splat.png), ``albedo`` (rows, cols, 3) 8-bit sRGB base colour (albedo.png and
    terrain.glb's texture), ``normal_map`` (rows, cols, 3) uint8 (normal.png) and ``normals``
    (rows, cols, 3: east, north, up) float32 (terrain.glb's vertex normals).

    Each is computed here from the float64 weights and normals, exactly as the writers computed
    it, and only when an enabled output needs it; the float64 grids (32 and 24 B a cell) are not
    kept to the end of the run (docs/performance-history.md, "Memory per cell").
    """

    name = "materials"
    channels = {"material": "index (0 grass, 1 soil, 2 stone, 3 sand)"}
    spec = StageSpec(config=("materials", "output"), reads=("height", "slope", "water_mask"),
                     writes=("material", "splat", "albedo", "normals", "normal_map"), writes_metrics=("materials",),
                     kind="stencil")

    def enabled(self, config) -> bool:
        return True

    def peak_bytes(self, config) -> int:
        """Its float64 weights and normals are temporaries of the kept part (fractscape.memory)."""
        return 0

    def run(self, ctx) -> None:
        weights = material_weights(ctx.grids["height"], ctx.grids["slope"], ctx.config.materials)
        if "water_mask" in ctx.grids:
            weights = add_shore_sand(weights, ctx.grids["water_mask"], ctx.grid.cell_size_m)
        classes = np.argmax(weights, axis=-1)
        ctx.grids["material"] = classes.astype(np.uint8)
        counts = np.bincount(classes.ravel(), minlength=len(MATERIALS))
        ctx.metrics["materials"] = {
            "share": {name: float(counts[i] / classes.size) for i, name in enumerate(MATERIALS)},
            "mean_weight": {name: float(weights[..., i].mean()) for i, name in enumerate(MATERIALS)},
        }
        del classes
        output = ctx.config.output
        if output.maps:
            ctx.grids["splat"] = quantise_weights_u8(weights)
        if output.maps or output.mesh:
            ctx.grids["albedo"] = albedo_srgb_u8(weights, ALBEDO_LINEAR)
        del weights
        if output.maps or output.mesh:
            normals = surface_normals(ctx.grids["height"], ctx.grid.cell_size_m)
            if output.maps:
                ctx.grids["normal_map"] = encode_normals_u8(normals)
            if output.mesh:
                ctx.grids["normals"] = normals.astype(np.float32)
