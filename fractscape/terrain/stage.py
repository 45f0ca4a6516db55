"""Terrain stage: one Mandelbrot field (paper II.B) or a stack of fractal layers (III.B.1),
mapped to elevation by eq. (5), post-processed, then measured (slope eq. (6), dimension).

Every layer gives a field fᵢ ∈ [0, 1] (N/N_max for Mandelbrot, the normalised octave sum
for noise, the normalised lattice for diamond-square). Layer i has amplitude
aᵢ = (λᵢ/λ₀)^H · wᵢ, with λ₀ the largest wavelength, H = 2 − D from the target dimension
D and wᵢ its weight; the blend F = Σ aᵢ·(½ + mᵢ·(fᵢ − ½)) / Σ aᵢ (mᵢ the layer's mask,
so a layer is flat at its mid level outside it) stays in [0, 1], so eq. (5), H = H_min + k_e · F · (H_max − H_min), keeps H_min ≤ H ≤ H_max.
A single Mandelbrot field is the one-layer case, F = N/N_max: eq. (5) exactly.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..analysis.dimension import hurst_from_variogram, local_dimension_map
from ..analysis.slope_stats import height_statistics, slope_statistics
from ..config.model import SCALE_PRESETS, LayerConfig
from ..site.rasterise import polygon_mask
from ..kernels.diamond_square import diamond_square
from ..kernels.escape_time import escape_time
from ..kernels.noise import fractal_noise
from ..kernels.relax import terrace, thermal_relax
from ..kernels.slope import slope_deg
from ..stage_spec import StageSpec

__all__ = ["MAX_AUTO_OCTAVES", "LATTICE_BYTES_PER_POINT", "ResolvedLayer", "auto_octaves", "layers_of",
           "resolve_layers", "layer_field", "apply_post", "TerrainStage"]

MAX_AUTO_OCTAVES = 8
#: peak memory of a diamond-square lattice per point (fractscape.memory)
LATTICE_BYTES_PER_POINT = 16


@dataclass(frozen=True)
class ResolvedLayer:
    """A layer with every derived value filled in (recorded in the report)."""

    index: int
    method: str
    scale: str | None
    wavelength_m: float
    weight: float
    amplitude: float          # aᵢ = (λᵢ/λ₀)^H · wᵢ
    octaves: int | None = None
    lacunarity: float | None = None
    gain: float | None = None
    fractal: str | None = None
    roughness: float | None = None
    n_max: int | None = None
    window: tuple | None = None  # (centre_re, centre_im, width)
    invert: bool = False
    masked: bool = False

    def report(self, a_sum: float, relief_m: float) -> dict:
        out = {k: v for k, v in self.__dict__.items() if v is not None}
        if self.window is not None:
            out["window"] = {"centre": [self.window[0], self.window[1]], "width": self.window[2]}
        out["amplitude_share"] = self.amplitude / a_sum
        out["amplitude_m"] = relief_m * self.amplitude / a_sum
        return out


def auto_octaves(wavelength_m: float, cell_size_m: float, lacunarity: float) -> int:
    """As many octaves as have a wavelength of at least two cells (Nyquist), 1 … 8.

    Parameters
    ----------
    wavelength_m : float
        Wavelength λ of the first octave in metres.
    cell_size_m : float
        Cell edge Δ in metres.
    lacunarity : float
        Frequency ratio between octaves, > 1.

    Returns
    -------
    int
        1 + ⌊log_lacunarity(λ / 2Δ)⌋, within 1 … MAX_AUTO_OCTAVES (8); 1 if λ ≤ 2Δ.
    """
    if wavelength_m <= 2 * cell_size_m:
        return 1
    return max(1, min(MAX_AUTO_OCTAVES, int(math.floor(math.log(wavelength_m / (2 * cell_size_m), lacunarity))) + 1))


def layers_of(terrain, grid) -> list[LayerConfig]:
    """The layer records of a terrain section; ``method: mandelbrot`` is one Mandelbrot layer.

    Parameters
    ----------
    terrain : TerrainConfig
        The terrain section.
    grid : SiteGrid
        The site frame.

    Returns
    -------
    list of LayerConfig
        ``terrain.layers`` for ``method: layered``; else one Mandelbrot layer of wavelength the site's
        width with the section's n_max, window and invert.
    """
    if terrain.method == "layered":
        return list(terrain.layers)
    return [LayerConfig(method="mandelbrot", wavelength_m=grid.width_m, n_max=terrain.n_max,
                        window=terrain.window, invert=terrain.invert)]


def resolve_layers(terrain, grid) -> list[ResolvedLayer]:
    """Fill in every derived value: wavelength, amplitude aᵢ, octaves, gain, roughness, N_max, window.

    Parameters
    ----------
    terrain : TerrainConfig
        The terrain section; its ``dimension`` D gives H = 2 − D.
    grid : SiteGrid
        The site frame.

    Returns
    -------
    list of ResolvedLayer
        One per layer of :func:`layers_of`, in order.

    Notes
    -----
    A layer's wavelength λᵢ is its wavelength_m, else its scale preset's, else (a Mandelbrot layer)
    the site's width; its amplitude aᵢ = (λᵢ/λ₀)^H · wᵢ (module docstring, paper III.B.1), λ₀ the
    largest λ and wᵢ its weight. Unset values: a Mandelbrot layer's N_max from its scale preset,
    else the section's, and the section's window; noise octaves from :func:`auto_octaves` and gain
    lacunarity^(−H); diamond-square roughness 2^(−H).
    """
    hurst = 2.0 - terrain.dimension
    raw = layers_of(terrain, grid)
    wavelengths = []
    for layer in raw:
        if layer.wavelength_m is not None:
            wavelengths.append(layer.wavelength_m)
        elif layer.scale is not None:
            wavelengths.append(SCALE_PRESETS[layer.scale]["wavelength_m"])
        else:  # a Mandelbrot layer without either: the site's width
            wavelengths.append(grid.width_m)
    reference = max(wavelengths)
    resolved = []
    for index, (layer, wavelength) in enumerate(zip(raw, wavelengths)):
        amplitude = (wavelength / reference) ** hurst * layer.weight
        common = dict(index=index, method=layer.method, scale=layer.scale, wavelength_m=wavelength,
                      weight=layer.weight, amplitude=amplitude, invert=layer.invert,
                      masked=layer.mask is not None)
        if layer.method == "mandelbrot":
            n_max = layer.n_max or (SCALE_PRESETS[layer.scale]["n_max"] if layer.scale else terrain.n_max)
            window = layer.window or terrain.window
            resolved.append(ResolvedLayer(**common, n_max=n_max,
                                          window=(window.centre[0], window.centre[1], window.width)))
        elif layer.method in ("perlin", "simplex"):
            octaves = layer.octaves or auto_octaves(wavelength, grid.cell_size_m, layer.lacunarity)
            gain = layer.gain if layer.gain is not None else layer.lacunarity ** (-hurst)
            resolved.append(ResolvedLayer(**common, octaves=octaves, lacunarity=layer.lacunarity,
                                          gain=gain, fractal=layer.fractal))
        else:
            roughness = layer.roughness if layer.roughness is not None else 2.0 ** (-hurst)
            resolved.append(ResolvedLayer(**common, roughness=roughness))
    return resolved


def layer_field(layer: ResolvedLayer, terrain, grid, seed: int) -> np.ndarray:
    """fᵢ ∈ [0, 1] of one resolved layer on the whole grid, before ``invert``.

    Parameters
    ----------
    layer : ResolvedLayer
        The layer (:func:`resolve_layers`).
    terrain : TerrainConfig
        The terrain section; its ``smooth`` and ``bailout_radius`` apply to Mandelbrot layers.
    grid : SiteGrid
        The site frame.
    seed : int
        The project's seed; noise and diamond-square fields are keyed by it and the layer's index.

    Returns
    -------
    (rows, cols) float64 array
        fᵢ in [0, 1], before ``invert`` and the layer's mask: N/N_max of the escape counts
        (eq. (1)–(4)) for Mandelbrot, the normalised octave sum for perlin and simplex, the
        normalised lattice for diamond-square.
    """
    if layer.method == "mandelbrot":
        counts = escape_time(grid.shape, centre=layer.window[:2], width=layer.window[2], n_max=layer.n_max,
                             smooth=terrain.smooth, bailout_radius=terrain.bailout_radius)
        field = counts / float(layer.n_max)
    elif layer.method in ("perlin", "simplex"):
        field = fractal_noise(grid.shape, cell_size_m=grid.cell_size_m, wavelength_m=layer.wavelength_m,
                              seed=seed, layer=layer.index, basis=layer.method, fractal=layer.fractal,
                              octaves=layer.octaves, lacunarity=layer.lacunarity, gain=layer.gain)
    else:
        field = diamond_square(grid.shape, cell_size_m=grid.cell_size_m, wavelength_m=layer.wavelength_m,
                               roughness=layer.roughness, seed=seed, layer=layer.index)
    return field


def apply_post(height: np.ndarray, post, grid, *, base_m: float,
               warn=lambda message: None) -> tuple[np.ndarray, list[dict]]:
    """Apply the post operations in order; returns the height and one record per operation.

    Parameters
    ----------
    height : (rows, cols) float array
        Terrain height in metres.
    post : sequence of PostConfig
        The operations (thermal relaxation or terraces), in order.
    grid : SiteGrid
        The site frame.
    base_m : float
        Base height of the terraces in metres (the stage passes H_min).
    warn : callable, optional
        Receives a line (str) for every operation that could not reach its goal.

    Returns
    -------
    height : (rows, cols) float64 array
        The height after every operation, in metres.
    records : list of dict
        One per operation: ``op`` and its settings, for thermal the sweeps done, whether it
        converged and ``max_slope_deg_after``; ``masked`` for an operation with a mask.

    Notes
    -----
    An operation with a mask replaces h by h + m·(op(h) − h), m the mask's weights
    (:func:`fractscape.site.rasterise.polygon_mask`).
    """
    records = []
    cell_size_m = grid.cell_size_m
    for index, op in enumerate(post):
        if op.op == "thermal":
            result, sweeps, converged = thermal_relax(height, cell_size_m=cell_size_m, talus_deg=op.talus_deg,
                                                      iterations=op.iterations)
            record = {"op": "thermal", "talus_deg": op.talus_deg, "sweeps": sweeps, "converged": converged}
        else:
            result = terrace(height, base_m=base_m, step_m=op.step_m, riser=op.riser)
            record = {"op": "terrace", "step_m": op.step_m, "riser": op.riser}
        if op.mask is not None:
            weight = polygon_mask(grid, op.mask.polygon, feather_m=op.mask.feather_m, invert=op.mask.invert)
            result = height + weight * (result - height)
            record["masked"] = True
        height = result
        if op.op == "thermal":
            steepest = float(slope_deg(height, cell_size_m).max())
            record["max_slope_deg_after"] = steepest
            if not converged:
                warn(f"terrain.post[{index}]: thermal relaxation stopped after {sweeps} sweeps with slopes up "
                     f"to {steepest:.2f}° > talus_deg {op.talus_deg:g}°; raise iterations")
        records.append(record)
    return height, records


def on_existing_ground(fractal: np.ndarray, existing: np.ndarray, distance_m: np.ndarray | None,
                       ground) -> tuple[np.ndarray, dict]:
    """The fractal terrain as an offset on the existing ground, tied in along the boundary.

    The offset is the fractal height less its mean over the site (inside the boundary; the whole
    grid without one), o = h − mean(h), so the relief ``h_max_m − h_min_m`` is centred on the
    existing ground and cut and fill roughly balance; it is tied in by
    :func:`fractscape.site.ground.tie_in` (faded over ``site.ground.tie_in_m``, never steeper than
    ``site.ground.tie_in_grade`` from the boundary; zero outside it).

    Returns
    -------
    height : (rows, cols) float64 array
        The proposed ground.
    record : dict
        The offset's statistics for the report (``metrics.terrain.ground``).
    """
    from ..site.ground import tie_in

    inside = distance_m > 0.0 if distance_m is not None else np.ones(existing.shape, dtype=bool)
    offset = fractal - float(fractal[inside].mean())
    proposed = existing + offset
    if distance_m is not None:
        proposed = tie_in(proposed, existing, distance_m, band_m=ground.tie_in_m, grade=ground.tie_in_grade)
    depth = proposed - existing
    return proposed, {"offset_m": {"min": float(depth.min()), "mean": float(depth[inside].mean()),
                                   "max": float(depth.max())},
                      "tie_in_m": ground.tie_in_m if distance_m is not None else None,
                      "tie_in_grade": ground.tie_in_grade if distance_m is not None else None}


class TerrainStage:
    """Adds grids ``height`` (m), ``slope`` (deg) and ``dimension`` (local profile D),
    and the ``terrain`` metrics."""

    name = "terrain"
    #: grids this stage adds, with their units (each becomes an EXR channel)
    channels = {"height": "m", "slope": "deg", "dimension": "1"}
    spec = StageSpec(config=("seed", "site", "terrain", "zones"), reads=("existing", "boundary_distance"),
                     writes=("height", "slope", "dimension"), reads_objects=("layout",), writes_metrics=("terrain",),
                     kind="non-local")

    def enabled(self, config) -> bool:
        return True

    def peak_bytes(self, config) -> int:
        """The largest diamond-square lattice (16 B a point: the lattice and its midpoint pass)."""
        from ..kernels.diamond_square import lattice_levels

        site, largest = config.site, 0
        for layer in config.terrain.layers if config.terrain.method == "layered" else ():
            if layer.method != "diamond_square":
                continue
            wavelength = layer.wavelength_m or SCALE_PRESETS[layer.scale]["wavelength_m"]
            k_r, levels = lattice_levels(site.depth_m, wavelength, site.cell_size_m)
            k_c, _ = lattice_levels(site.width_m, wavelength, site.cell_size_m)
            largest = max(largest, (k_r * 2 ** levels + 1) * (k_c * 2 ** levels + 1) * LATTICE_BYTES_PER_POINT)
        return largest

    def run(self, ctx) -> None:
        t = ctx.config.terrain
        grid = ctx.grid
        layers = resolve_layers(t, grid)
        a_sum = sum(layer.amplitude for layer in layers)   # > 0: validation requires a positive weight
        blend = np.zeros(grid.shape)
        inside_share = None
        zone_n_max = []
        if ctx.config.zones:
            layout = ctx.objects["layout"]            # the site stage's: the zones stage shapes with it
            zone_n_max = [(w, z.n_max) for z, w in zip(layout.zones, layout.weight) if z.n_max is not None]
        for layer, raw in zip(layers, layers_of(t, grid)):
            field = layer_field(layer, t, grid, ctx.config.seed)
            if layer.method == "mandelbrot":
                # a zone with its own N_max (the leisure template's 120 iterations, paper IV.A.1) gets the
                # field iterated to it, blended in over the zone's band
                for weight, n_max in zone_n_max:
                    if n_max != layer.n_max:
                        own = layer_field(dataclasses.replace(layer, n_max=n_max), t, grid, ctx.config.seed)
                        field = field + weight * (own - field)
            if layer.method == "mandelbrot" and inside_share is None:
                inside_share = float(np.count_nonzero(field >= 1.0) / field.size)   # N = N_max
            if layer.invert:
                field = 1.0 - field
            if raw.mask is not None:
                # outside its mask a layer is flat at its mid level: it loses its detail, not its height
                weight = polygon_mask(grid, raw.mask.polygon, feather_m=raw.mask.feather_m, invert=raw.mask.invert)
                field = 0.5 + weight * (field - 0.5)
            blend += (layer.amplitude / a_sum) * field
        relief_m = t.elevation_coefficient * (t.h_max_m - t.h_min_m)
        height = t.h_min_m + relief_m * np.clip(blend, 0.0, 1.0)
        height, post_records = apply_post(height, t.post, grid, base_m=t.h_min_m, warn=ctx.warnings.append)
        ground = None
        if "existing" in ctx.grids:
            height, ground = on_existing_ground(height, ctx.grids["existing"], ctx.grids.get("boundary_distance"),
                                                ctx.config.site.ground)
        slope = slope_deg(height, grid.cell_size_m)
        dimension_map = local_dimension_map(height)
        global_d = hurst_from_variogram(height)
        ctx.grids["height"] = height
        ctx.grids["slope"] = slope
        ctx.grids["dimension"] = dimension_map
        metrics = {
            "method": t.method,
            "height_m": height_statistics(height),
            "slope_deg": slope_statistics(slope),
            "dimension": {
                "hurst": global_d.hurst,
                "profile_d": global_d.profile_dimension,
                "surface_d": global_d.surface_dimension,
                "r2": global_d.r2,
                "lags_m": [float(global_d.lags[0] * grid.cell_size_m), float(global_d.lags[-1] * grid.cell_size_m)],
                "target_profile_d": t.dimension if t.method == "layered" else None,
                "local_profile_d": {"min": float(dimension_map.min()), "mean": float(dimension_map.mean()),
                                    "max": float(dimension_map.max())},
            },
            "layers": [layer.report(a_sum, relief_m) for layer in layers],
            "post": post_records,
        }
        if inside_share is not None:
            metrics["escape"] = {"inside_share": inside_share}
        if ground is not None:
            metrics["ground"] = ground
        ctx.metrics["terrain"] = metrics
