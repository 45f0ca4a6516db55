"""The project-file model: one frozen dataclass per section.

Every field is declared once, with its kind, default, limits, recommended range
and documentation (:mod:`fractscape.config.fields`). ``docs/config-reference.md``
and ``fractscape/data/project.schema.json`` are generated from these classes
(``python -m fractscape.config.export``); a test fails if either drifts.

Later stages add their sections (``vegetation``, ``water``, ``zones``) here as
new optional fields; existing files stay valid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

from .fields import option, optional_section, rule, section, section_list

__all__ = ["MAX_GRID_CELLS", "MIN_GRID_SIDE", "MAX_DS_WAVELENGTH_FACTOR", "SiteConfig", "WindowConfig",
           "SCALE_PRESETS", "MaskConfig", "GROUND_KINDS", "COORDINATES", "DXF_UNITS", "GroundConfig", "PlanLayerConfig", "PlanConfig", "LayerConfig", "PostConfig", "TerrainConfig", "MaterialsConfig",
           "SPECIES_KINDS", "PAPER_RANGES", "PLANT_KINDS", "SpeciesConfig", "VegetationConfig", "RIPPLE_RANGES",
           "WaterBodyConfig", "WaterConfig", "ZONE_FUNCTIONS", "POPULATION_GROUPS", "PERCENTILES",
           "LOWER_PERCENTILES", "ZoneConfig", "BuildingConfig", "EntranceConfig", "PathConfig", "DesignConfig",
           "UNITY_SIZES", "UNREAL_SIZES", "DxfLayersConfig", "OutputConfig", "ProjectConfig"]

MAX_GRID_CELLS = 64_000_000  # 8000 x 8000; beyond it, and below it, fractscape.memory checks the estimate
MIN_GRID_SIDE = 4            # cells per side: the smallest grid slope and dimension estimates work on
MAX_DS_WAVELENGTH_FACTOR = 2.0  # diamond-square λ ≤ 2 × the longer site side (its lattice grows as λ²)


ZONE_FUNCTIONS = ("leisure", "ecological", "social")
POPULATION_GROUPS = ("children", "elderly", "youth")
GROUND_KINDS = ("raster", "points")
COORDINATES = ("site", "world")
DXF_UNITS = ("m", "cm", "mm", "km", "in", "ft", "us_ft", "yd")


@dataclass(frozen=True)
class GroundConfig:
    """The existing ground: a raster (bilinear at the cell centres) or survey points (a linear TIN)."""

    file: str = option("str", "The file, relative to the project file: a raster GDAL reads (.tif, .asc, .vrt, "
                       "…), survey points as CSV (header x, y, z and an optional code) or LAS/LAZ (ground class "
                       "2 only).")
    kind: str = option("choice", "raster or points; null: from the file's extension (.csv, .las, .laz: points).",
                       default=None, nullable=True, choices=GROUND_KINDS)
    coordinates: str = option("choice", "Survey points' frame: site metres or world (site.crs). A raster is "
                              "placed by its own georeference. Null: world when site.crs is given.",
                              default=None, nullable=True, choices=COORDINATES)
    band: int = option("int", "Raster band holding the heights.", default=1, minimum=1)
    reproject: bool = option("bool", "Accept a raster (or LAS file) in another CRS than site.crs and sample it "
                             "through the transformation (heights unchanged); otherwise a mismatch is an error.",
                             default=False)
    breaklines: str = option("str", "Breaklines for the TIN, relative to the project file: a GeoPackage, GeoJSON "
                             "or DXF of 3D polylines (kerbs, walls, ridges) the triangulation keeps as edges "
                             "(a constrained Delaunay triangulation). Null: none.", default=None, nullable=True)
    max_gap_m: float = option("float", "Survey points: a site cell farther than this from every point is "
                              "an error (the survey is too sparse there). Null: the larger of 20 m and 20 cells.",
                              default=None, nullable=True, unit="m", exclusive_minimum=0.0)
    tie_in_m: float = option("float", "Width of the band inside the boundary over which the design's offset "
                             "on the existing ground fades to zero.", default=5.0, unit="m", minimum=0.0,
                             maximum=500.0)
    tie_in_grade: float = option("float", "Steepest cut or fill slope (rise/run) at the tie-in: the offset "
                                 "never exceeds this times the distance to the boundary.", default=1 / 3,
                                 exclusive_minimum=0.0, maximum=10.0, recommended=(0.0, 0.5),
                                 source="earthworks practice: 1:3 for mown banks, 1:2 for stable unmown fill")


@dataclass(frozen=True)
class PlanLayerConfig:
    """Which features of the plan file make one kind of site-plan item, and which attributes hold its keys."""

    layer: str = option("str", "Layer name (GeoPackage, GeoJSON: the layer; DXF: the layer of the closed "
                        "LWPOLYLINEs, polylines or POINTs).")
    name_field: str = option("str", "Attribute with the item's name (DXF: the TEXT or MTEXT on the layer inside "
                             "the outline, or at the point). Missing: <layer>_<n>.", default="name")
    function: str = option("choice", "Zones: the function of every feature of the layer (a DXF layer per "
                           "function); null: the attribute function_field.", default=None, nullable=True,
                           choices=ZONE_FUNCTIONS)
    function_field: str = option("str", "Zones: attribute with the function.", default="function")
    group: str = option("choice", "Zones: the population group of every feature; null: the attribute "
                        "group_field (empty: everyone).", default=None, nullable=True, choices=POPULATION_GROUPS)
    group_field: str = option("str", "Zones: attribute with the group.", default="group")
    kind: str = option("choice", "Buildings: building or hard for every feature; null: the attribute "
                       "kind_field (missing: building).", default=None, nullable=True, choices=("building", "hard"))
    kind_field: str = option("str", "Buildings: attribute with the kind.", default="kind")
    height_field: str = option("str", "Buildings: attribute with the height in metres.", default="height_m")
    width_field: str = option("str", "Paths: attribute with the width in metres.", default="width_m")


@dataclass(frozen=True)
class PlanConfig:
    """A site plan drawn in GIS or CAD. Each kind reads the layers its list names; an empty list reads the
    layer of fractscape's own design files (zones, buildings, entrances, paths, water, boundary; DXF: the
    L-SITE-… layers of design.dxf), when the file has it."""

    file: str = option("str", "GeoPackage (.gpkg), GeoJSON (.geojson, .json) or DXF (.dxf), relative to the "
                       "project file.")
    coordinates: str = option("choice", "The plan's frame: site metres or world (site.crs). Null: world when "
                              "site.crs is given.", default=None, nullable=True, choices=COORDINATES)
    units: str = option("choice", "DXF drawing units when the file's $INSUNITS is unset (0); null: the file's "
                        "own.", default=None, nullable=True, choices=DXF_UNITS)
    reproject: bool = option("bool", "Accept a GIS file in another CRS than site.crs and transform its "
                             "coordinates; otherwise a mismatch is an error.", default=False)
    zones: tuple = section_list(PlanLayerConfig, "Layers of zones (polygons).", max_items=16)
    buildings: tuple = section_list(PlanLayerConfig, "Layers of buildings and hard areas (polygons).",
                                    max_items=16)
    entrances: tuple = section_list(PlanLayerConfig, "Layers of entrances (points).", max_items=16)
    paths: tuple = section_list(PlanLayerConfig, "Layers of fixed paths (lines: centre lines).", max_items=16)
    water: tuple = section_list(PlanLayerConfig, "Layers of water outlines (polygons; a water body each, "
                                "with the water section's defaults).", max_items=16)
    boundary: tuple = section_list(PlanLayerConfig, "The layer of the site boundary (one polygon).",
                                   max_items=1)


@dataclass(frozen=True)
class SiteConfig:
    """The site: a rectangle in metres, x east and y north from its south-west corner."""

    width_m: float = option(
        "float", "Site extent along x (east), in metres.", unit="m",
        exclusive_minimum=0.0, recommended=(10.0, 2000.0),
        source="residential sites; the paper's projects are 8,200–22,400 m² (Table 2)")
    depth_m: float = option(
        "float", "Site extent along y (north), in metres.", unit="m",
        exclusive_minimum=0.0, recommended=(10.0, 2000.0),
        source="residential sites; the paper's projects are 8,200–22,400 m² (Table 2)")
    cell_size_m: float = option(
        "float", "Edge of one grid cell in metres; values sit at cell centres. "
        "width_m and depth_m must be whole multiples of it.", default=0.5, unit="m",
        exclusive_minimum=0.0, recommended=(0.1, 1.0),
        source="paper II.B: 1 pixel = 1 m at 1:100")
    origin_m: tuple = option(
        "vec2", "Georeference: world coordinates (easting, northing) in site.crs of the site frame's origin, "
        "its south-west corner. GeoTIFF, GeoPackage, GeoJSON and DXF are written in world coordinates; "
        "glTF and EXR stay in the site frame (float32 cannot hold eastings to the centimetre) and record "
        "this offset. Heights are never offset.", default=(0.0, 0.0), unit="m")
    crs: str = option(
        "str", "Georeference: the projected CRS (in metres) of origin_m, as 'EPSG:<code>' (e.g. 'EPSG:25832'). "
        "Empty: no georeference; GIS outputs carry a local engineering CRS in metres (never none).",
        default="")
    vertical_crs: str = option(
        "str", "Georeference: the vertical CRS of the heights, as 'EPSG:<code>' (e.g. 'EPSG:7837' DHHN2016); "
        "GIS outputs then carry the compound CRS. Needs crs.", default="")
    rotation_deg: float = option(
        "float", "Georeference: the site's x axis measured counter-clockwise from east (a grid laid along a "
        "street). GeoTIFF output is resampled to north-up (bilinear); vector outputs are rotated exactly.",
        default=0.0, unit="deg", minimum=-180.0, maximum=180.0)
    boundary: tuple = option(
        "points", "The site boundary [x, y] in site metres, inside the grid: the design (zones, shaping, planting, "
        "paths) stays inside it and outside it the ground is the existing ground, unchanged. The grid covers "
        "the boundary plus a margin. Null: the whole grid is the site (or the plan's boundary layer).",
        default=None, nullable=True, unit="m", max_items=5_000)
    ground: GroundConfig = optional_section(
        GroundConfig, "Existing ground from a raster (GeoTIFF or any format GDAL reads) or from survey points "
        "(CSV, LAS/LAZ); the design becomes an offset on it. Null: fractal terrain only.")
    plan: PlanConfig = optional_section(
        PlanConfig, "The site plan from a GIS or CAD file (GeoPackage, GeoJSON, DXF): zones, buildings, "
        "entrances, fixed paths, water outlines and the boundary, combined with the ones this file gives.")

    @rule("crs", "vertical_crs")
    def _vertical_needs_horizontal(v):
        if v.vertical_crs and not v.crs:
            return [(("vertical_crs",), "needs site.crs: a compound CRS is a horizontal plus a vertical one")]
        return []

    @rule("boundary", "width_m", "depth_m")
    def _boundary_on_grid(v):
        from .polygons import holds_a_cell_centre, polygon_problems

        if v.boundary is None:
            return []
        problems = [(("boundary",), message) for message in polygon_problems(v.boundary, v.width_m, v.depth_m)]
        if not problems and not holds_a_cell_centre(v.boundary, v.cell_size_m, v.depth_m):
            problems.append((("boundary",), f"holds no cell centre of the {v.cell_size_m:g} m grid; the site "
                                            "inside it would be empty"))
        return problems

    @rule("width_m", "depth_m", "cell_size_m")
    def _whole_cells(v):
        out = []
        counts = []
        for key, extent in (("width_m", v.width_m), ("depth_m", v.depth_m)):
            cells = extent / v.cell_size_m
            if not math.isfinite(cells) or cells > MAX_GRID_CELLS:
                return [((key,), f"{extent:g} m in cells of {v.cell_size_m:g} m is more than "
                                 f"{MAX_GRID_CELLS:,} cells; raise cell_size_m or split the site")]
            counts.append(round(cells))
            if abs(cells - round(cells)) > 1e-6 * max(1.0, cells) or round(cells) < MIN_GRID_SIDE:
                n = max(MIN_GRID_SIDE, round(cells))
                out.append(((key,), f"{extent:g} m is not a whole multiple (≥ {MIN_GRID_SIDE}) of "
                             f"cell_size_m = {v.cell_size_m:g} m; try {n * v.cell_size_m:g}"))
        if not out and counts[0] * counts[1] > MAX_GRID_CELLS:
            out.append(((), f"grid of {counts[0]} × {counts[1]} = {counts[0] * counts[1]:,} cells "
                         f"exceeds {MAX_GRID_CELLS:,}; raise cell_size_m or split the site"))
        return out

    @property
    def columns(self) -> int:
        return int(round(self.width_m / self.cell_size_m))

    @property
    def rows(self) -> int:
        return int(round(self.depth_m / self.cell_size_m))


@dataclass(frozen=True)
class WindowConfig:
    """The window of the complex plane that the site maps onto (the paper's "scaling ratio")."""

    centre: tuple = option(
        "vec2", "Complex number (re, im) at the centre of the site. Re grows east, Im grows north.",
        default=(-0.75, 0.0))
    width: float = option(
        "float", "Width of the window along the real axis; its height follows the grid's "
        "aspect ratio (square pixels). Smaller is a deeper zoom.",
        default=3.0, exclusive_minimum=0.0, maximum=100.0)


#: The paper's three scales (III.B.1) as presets: drawing scale, feature wavelength and
#: the Mandelbrot iteration count that goes with it (mid-range of the paper's ranges).
#: 1:100 is "1 pixel = 1 m" (II.B); a feature spans about ten pixels at its scale.
SCALE_PRESETS = {
    "macro": {"drawing_scale": "1:1000", "wavelength_m": 100.0, "n_max": 75, "n_max_range": (50, 100)},
    "meso": {"drawing_scale": "1:100", "wavelength_m": 10.0, "n_max": 150, "n_max_range": (100, 200)},
    "micro": {"drawing_scale": "1:10", "wavelength_m": 1.0, "n_max": 350, "n_max_range": (200, 500)},
}


@dataclass(frozen=True)
class MaskConfig:
    """Where a layer applies: inside a polygon of the site frame, with a soft edge."""

    polygon: tuple = option(
        "points", "Polygon vertices [x, y] in site metres (x east, y north from the south-west "
        "corner); closed automatically. It must lie on the site and not cross itself.",
        unit="m", max_items=5_000)
    feather_m: float = option(
        "float", "Width of the soft edge outside the polygon over which the layer fades to zero.",
        default=0.0, unit="m", minimum=0.0, maximum=10_000.0)
    invert: bool = option("bool", "Apply the layer outside the polygon instead.", default=False)


@dataclass(frozen=True)
class LayerConfig:
    """One layer of a terrain stack (paper III.B.1): a method, a scale and a weight.

    Fields of the other methods are ignored (FastNoiseLite's flat record).
    """

    method: str = option(
        "choice", "Generator of this layer.", choices=("mandelbrot", "perlin", "simplex", "diamond_square"))
    scale: str = option(
        "choice", "The paper's scale (III.B.1) as a preset: macro (1:1000, wavelength 100 m, "
        "N_max 75), meso (1:100, 10 m, N_max 150), micro (1:10, 1 m, N_max 350). Give "
        "wavelength_m (and for Mandelbrot n_max) to override.",
        default=None, nullable=True, choices=("macro", "meso", "micro"))
    wavelength_m: float = option(
        "float", "Feature size λ of the layer in metres: the first octave's lattice cell (noise), "
        "the coarse square (diamond-square), the amplitude reference (all). Null: from scale.",
        default=None, nullable=True, unit="m", exclusive_minimum=0.0, maximum=1e6)
    weight: float = option(
        "float", "Multiplier on the amplitude (λ/λ₀)^H that the terrain's dimension gives the layer.",
        default=1.0, minimum=0.0, maximum=1000.0)
    fractal: str = option(
        "choice", "Octave sum of perlin/simplex layers (thesis 3.1.1).", default="fbm",
        choices=("fbm", "ridged", "billow", "none"))
    octaves: int = option(
        "int", "Octaves of perlin/simplex layers. Null: as many as fit above two cells "
        "(finest wavelength λ/lacunarity^(octaves−1) ≥ 2 · cell_size_m), at most 8.",
        default=None, nullable=True, minimum=1, maximum=16)
    lacunarity: float = option(
        "float", "Frequency ratio between octaves.", default=2.0, exclusive_minimum=1.0, maximum=8.0,
        recommended=(1.5, 3.0), source="thesis 3.1.1 (2) and common practice")
    gain: float = option(
        "float", "Amplitude ratio between octaves. Null: lacunarity^(−H) with H = 2 − dimension, "
        "so the octaves follow the same spectrum as the layers.",
        default=0.5, nullable=True, exclusive_minimum=0.0, exclusive_maximum=1.0)
    roughness: float = option(
        "float", "Diamond-square displacement multiplier per level (thesis: 0.6). Null: 2^(−H) "
        "with H = 2 − dimension.", default=None, nullable=True,
        exclusive_minimum=0.0, exclusive_maximum=1.0)
    n_max: int = option(
        "int", "Mandelbrot N_max. Null: from scale, else terrain.n_max.", default=None,
        nullable=True, minimum=1, maximum=100_000, recommended=(50, 500),
        source="paper III.B.1 (50–500 across scales)")
    window: WindowConfig = optional_section(
        WindowConfig, "Mandelbrot window; null: terrain.window.")
    invert: bool = option(
        "bool", "Mandelbrot: the set's interior low instead of high; noise: upside down.",
        default=False)
    mask: MaskConfig = optional_section(MaskConfig, "Limit the layer to a polygon; null: everywhere.")

    @rule("method", "scale", "wavelength_m")
    def _wavelength_known(v):
        if v.scale is None and v.wavelength_m is None and v.method != "mandelbrot":
            return [(("wavelength_m",), f"a {v.method} layer needs wavelength_m or scale")]
        return []

    @rule("method", "octaves", "roughness", "n_max", "window")
    def _fields_of_the_method(v):
        owner = {"octaves": ("perlin", "simplex"), "roughness": ("diamond_square",),
                 "n_max": ("mandelbrot",), "window": ("mandelbrot",)}
        return [((name,), f"applies to {' and '.join(owner[name])} layers only, not {v.method}")
                for name in owner
                if getattr(v, name) is not None and v.method not in owner[name]]


@dataclass(frozen=True)
class PostConfig:
    """A post-processing operation on the finished terrain (thesis 2.3, "potential correction")."""

    op: str = option(
        "choice", "thermal: slope-limited relaxation that moves material downhill until no slope "
        "exceeds talus_deg; terrace: flat treads of step_m with risers.", choices=("thermal", "terrace"))
    talus_deg: float = option(
        "float", "thermal: the steepest slope (eq. (6)) left after relaxation.", default=30.0,
        unit="deg", exclusive_minimum=0.0, exclusive_maximum=90.0)
    iterations: int = option(
        "int", "thermal: most relaxation sweeps (stops earlier once no slope exceeds talus_deg).",
        default=5000, minimum=1, maximum=100_000)
    step_m: float = option(
        "float", "terrace: height of one step.", default=0.5, unit="m", exclusive_minimum=0.0, maximum=1000.0)
    riser: float = option(
        "float", "terrace: share of each step taken by the riser (1: no terracing, small: sharp steps).",
        default=0.2, exclusive_minimum=0.0, maximum=1.0)
    mask: MaskConfig = optional_section(
        MaskConfig, "Apply the operation only inside a polygon (blended over the feather); null: everywhere.")


@dataclass(frozen=True)
class TerrainConfig:
    """Terrain: Mandelbrot escape time (paper II.B, eq. (1)–(6)) or a stack of fractal layers (III.B.1)."""

    method: str = option(
        "choice", "mandelbrot: the paper's model with the keys below; layered: the stack in "
        "layers (each Mandelbrot layer takes its unset keys from this section).",
        default="mandelbrot", choices=("mandelbrot", "layered"))
    n_max: int = option(
        "int", "Maximum iteration count N_max of eq. (1)–(4).", default=300,
        minimum=1, maximum=100_000, recommended=(50, 500),
        source="paper II.B (200–300 at 1920×1080) and III.B.1 (50–500 across scales)")
    h_min_m: float = option(
        "float", "Minimum elevation H_min of eq. (5), in metres.", default=0.0, unit="m",
        minimum=-500.0, maximum=9000.0, recommended=(0.0, 0.5), source="paper eq. (5)")
    h_max_m: float = option(
        "float", "Maximum elevation H_max of eq. (5), in metres.", default=3.0, unit="m",
        minimum=-500.0, maximum=9000.0, recommended=(2.0, 5.0),
        source="paper eq. (5), residential landscape")
    elevation_coefficient: float = option(
        "float", "Relief multiplier k_e: H = H_min + k_e · F · (H_max − H_min) with F = N/N_max "
        "(or the layer blend). 1 is eq. (5) as written; the paper uses 0.4 for leisure zones.",
        default=1.0, exclusive_minimum=0.0, maximum=1.0)
    smooth: bool = option(
        "bool", "Use the continuous (normalised) iteration count, so elevation has no "
        "terraces. false gives the paper's integer N exactly (see docs/science.md).",
        default=True)
    bailout_radius: float = option(
        "float", "Escape radius used when smooth is true (the integer count always uses "
        "|z|² > 4 as eq. (4) says). Smooth counts are only continuous with a large radius.",
        default=1024.0, minimum=2.0, maximum=1e30, recommended=(256.0, 1e6),
        source="continuity of the normalised count (docs/science.md)")
    invert: bool = option(
        "bool", "Map N_max to H_min instead of H_max, so the set's interior becomes the "
        "lowest ground instead of the highest plateau.", default=False)
    window: WindowConfig = section(WindowConfig, "Window of the complex plane.")
    dimension: float = option(
        "float", "Target profile dimension D of a layered terrain: layer i gets amplitude "
        "(λᵢ/λ₀)^H · weight with H = 2 − D (docs/science.md).", default=1.5,
        exclusive_minimum=1.0, exclusive_maximum=2.0, recommended=(1.2, 1.8), source="paper III.B.1")
    layers: tuple = section_list(LayerConfig, "The layers of a layered terrain, largest scale first.")
    post: tuple = section_list(PostConfig, "Operations applied in order to the finished terrain.")

    @rule("h_min_m", "h_max_m")
    def _h_order(v):
        if v.h_max_m <= v.h_min_m:
            return [(("h_max_m",), f"must be greater than h_min_m ({v.h_min_m:g} m), got {v.h_max_m:g} m")]
        return []

    @rule("method", "layers")
    def _layers_match_method(v):
        if v.method == "layered" and not v.layers:
            return [(("layers",), "method: layered needs at least one layer")]
        if v.method == "mandelbrot" and v.layers:
            return [(("method",), "layers are given: set method: layered (or remove layers)")]
        if v.layers and not any(layer.weight > 0 for layer in v.layers):
            return [(("layers",), "every layer has weight 0; give at least one a positive weight")]
        return []


@dataclass(frozen=True)
class MaterialsConfig:
    """Material per cell from height and slope (thesis 3.2.2): stone on high or steep ground,
    grass on low and gentle ground, soil between, sand on banks once water exists."""

    stone_slope_deg: float = option(
        "float", "Ground steeper than this is stone.", default=30.0, unit="deg",
        exclusive_minimum=0.0, exclusive_maximum=90.0)
    stone_height_share: float = option(
        "float", "Ground above this share of the terrain's height range (0 lowest, 1 highest) is stone.",
        default=0.98, minimum=0.0, maximum=1.0)
    grass_slope_deg: float = option(
        "float", "Grass grows on ground gentler than this (and low enough).", default=15.0, unit="deg",
        exclusive_minimum=0.0, exclusive_maximum=90.0)
    grass_height_share: float = option(
        "float", "Grass grows below this share of the height range (and gently sloped).",
        default=0.9, minimum=0.0, maximum=1.0)
    blend_deg: float = option(
        "float", "Width of the soft transition around each slope threshold (splat weights).",
        default=4.0, unit="deg", minimum=0.0, maximum=45.0)
    blend_share: float = option(
        "float", "Width of the soft transition around each height threshold, as a share of the range.",
        default=0.05, minimum=0.0, maximum=1.0)

    @rule("stone_slope_deg", "grass_slope_deg", "stone_height_share", "grass_height_share")
    def _grass_below_stone(v):
        out = []
        if v.grass_slope_deg >= v.stone_slope_deg:
            out.append((("grass_slope_deg",), f"must be below stone_slope_deg ({v.stone_slope_deg:g}°), "
                                              f"got {v.grass_slope_deg:g}°"))
        if v.grass_height_share > v.stone_height_share:
            out.append((("grass_height_share",), f"must not exceed stone_height_share "
                                                 f"({v.stone_height_share:g}), got {v.grass_height_share:g}"))
        return out



SPECIES_KINDS = ("arbor", "shrub", "lawn", "groundcover")
#: recommended parameter ranges (arbor, shrub): the paper's (II.C, eq. (7)–(10)), except the shrub
#: trunk and twig lengths it does not give (ours); outside them is a warning at run time
PAPER_RANGES = {
    "l0_m": ((2.0, 4.0), (0.3, 1.5)), "r": ((0.6, 0.8), (0.6, 0.8)), "lmin_m": ((0.1, 0.2), (0.05, 0.2)),
    "theta0_deg": ((30.0, 60.0), (45.0, 75.0)), "delta_deg": ((5.0, 15.0), (5.0, 15.0)),
    "m0": ((2, 4), (2, 4)), "beta": ((0.1, 0.3), (0.1, 0.3)), "canopy_m2": ((5.0, 15.0), (1.0, 3.0)),
}
PLANT_KINDS = ("arbor", "shrub")        # individuals; lawn and ground cover are areas


def _range(doc, unit="", **limits):
    return option("vec2", doc + " A range [low, high]; each variant draws its value from it. "
                  "Null: the library's.", default=None, nullable=True, unit=unit, **limits)


@dataclass(frozen=True)
class SpeciesConfig:
    """A plant species (the paper's "basic database", Table 1). A name from the shipped library
    (docs/vegetation.md) takes its values from there; keys given here override them. A new
    name must give every key of its kind."""

    name: str = option("str", "Species name, e.g. 'ginkgo'; a library name or a new one.")
    weight: float = option(
        "float", "Relative abundance among the species of its kind that may grow on a cell.",
        default=1.0, minimum=0.0, maximum=1e6)
    kind: str = option("choice", "arbor and shrub are individual plants grown by the L-system; lawn and "
                       "groundcover are areas.", default=None, nullable=True, choices=SPECIES_KINDS)
    botanical_name: str = option("str", "Latin name, for the planting schedule.", default=None, nullable=True)
    drought_tolerant: bool = option(
        "bool", "May grow on slopes above vegetation.steep_slope_deg (paper III.B.2).",
        default=None, nullable=True)
    l0_m: tuple = _range("Trunk length L₀ of eq. (7) (paper: 2–4 m for arbors).", "m",
                         exclusive_minimum=0.0, maximum=50.0)
    r: tuple = _range("Length ratio r of eq. (7), L_k = L₀·r^k (paper: 0.6–0.8).",
                      exclusive_minimum=0.0, exclusive_maximum=1.0)
    lmin_m: tuple = _range("Minimum branch length L_min: growth stops below it (paper: 0.1–0.2 m).", "m",
                           exclusive_minimum=0.0, maximum=10.0)
    theta0_deg: tuple = _range("Base branching angle θ₀ of eq. (8) (paper: arbors 30–60°, shrubs 45–75°).",
                               "deg", minimum=0.0, maximum=120.0)
    delta_deg: tuple = _range("Perturbation amplitude δ of eq. (8), θ = θ₀ + δ·ξ (paper: 5–15°).", "deg",
                              minimum=0.0, maximum=45.0)
    m0: tuple = _range("Branches on the trunk M₀ of eq. (9) (paper: 2–4); rounded to whole branches.",
                       minimum=1.0, maximum=12.0)
    beta: tuple = _range("Growth coefficient β of eq. (9), M_k = M₀·(1 + k·β) (paper: 0.1–0.3).",
                         minimum=0.0, maximum=2.0)
    m_max: int = option("int", "Most branches per node, M_k ≤ M_max (paper: 8–12). Null: the library's.",
                        default=None, nullable=True, minimum=1, maximum=32)
    canopy_m2: tuple = _range("Horizontal canopy projection S_i of eq. (10) (paper: arbors 5–15 m², shrubs "
                              "1–3 m²) the species should grow: each grown plant's measured crown is checked "
                              "against it (a warning outside); spacing and coverage use the measured crown.",
                              "m²", exclusive_minimum=0.0, maximum=1000.0)
    ideal_slope_deg: float = option(
        "float", "Ideal slope α₀ of eq. (14) (paper: 10° for arbors). Null: the library's.",
        default=None, nullable=True, unit="deg", minimum=0.0, maximum=60.0)
    tip_radius_m: float = option(
        "float", "Radius of the finest twigs; thicker branches follow the pipe model. Null: the library's.",
        default=None, nullable=True, unit="m", exclusive_minimum=0.0, maximum=1.0)
    leaf_size_m: float = option(
        "float", "Edge of one leaf card (a cluster of leaves at a twig tip); 0: leafless. Null: the library's.",
        default=None, nullable=True, unit="m", minimum=0.0, maximum=5.0)
    bark_colour: str = option("str", "Bark colour, sRGB hex '#rrggbb'. Null: the library's.",
                              default=None, nullable=True)
    leaf_colour: str = option("str", "Leaf (or lawn) colour, sRGB hex '#rrggbb'. Null: the library's.",
                              default=None, nullable=True)

    @rule("l0_m", "r", "lmin_m", "theta0_deg", "delta_deg", "m0", "beta", "canopy_m2")
    def _ranges_ordered(v):
        return [((key,), f"the range must be [low, high], got [{lo:g}, {hi:g}]")
                for key in PAPER_RANGES for lo, hi in [getattr(v, key) or (0, 0)] if lo > hi]

    @rule("bark_colour", "leaf_colour")
    def _hex_colours(v):
        import re

        return [((key,), f"expected an sRGB colour '#rrggbb', got {getattr(v, key)!r}")
                for key in ("bark_colour", "leaf_colour")
                if getattr(v, key) is not None and not re.fullmatch(r"#[0-9a-fA-F]{6}", getattr(v, key))]


@dataclass(frozen=True)
class VegetationConfig:
    """Vegetation: the paper's L-system arbors and shrubs (II.C, eq. (7)–(10), (14)), placed by
    slope class (III.B.2) with blue-noise spacing, up to a coverage target."""

    enabled: bool = option("bool", "Grow and place vegetation.", default=True)
    species: tuple = section_list(
        SpeciesConfig, "Species to plant (library names, overrides or new species). Empty: every "
        "library species.", max_items=64)
    coverage: float = option(
        "float", "Target vegetation coverage C (eq. (10)) over the site: the share of the ground under "
        "canopies, overlaps counted once. Placement stops when it is reached.", default=0.35,
        minimum=0.0, maximum=1.0, recommended=(0.1, 0.6),
        source="paper IV.A: leisure < 30 %, youth 40 %")
    canopy_overlap: float = option(
        "float", "How far neighbouring canopies may overlap: plants stand at least (1 − overlap) · (rᵢ + rⱼ) "
        "apart, rᵢ the canopy radius √(Sᵢ/π).", default=0.2, minimum=0.0, maximum=0.9)
    flat_slope_deg: float = option(
        "float", "Below this slope: lawn and arbors (paper III.B.2: 10°).", default=10.0, unit="deg",
        minimum=0.0, maximum=90.0)
    steep_slope_deg: float = option(
        "float", "Above this slope: drought-tolerant shrubs only (paper III.B.2: 25°). Between the two the "
        "shrub share rises linearly from flat_shrub_share to 1.", default=25.0, unit="deg",
        minimum=0.0, maximum=90.0)
    flat_shrub_share: float = option(
        "float", "Share of shrubs among the plants on flat ground (the paper's rule: 0).", default=0.0,
        minimum=0.0, maximum=1.0)
    k_slope: float = option(
        "float", "Adaptation coefficient k of eq. (14), θ = θ₀ + k·(α − α₀).", default=0.15,
        minimum=0.0, maximum=2.0, recommended=(0.1, 0.2), source="paper II.E")
    k_eco_deg: float = option(
        "float", "Ecological coefficient k_eco of eq. (8-1), θ_eco = θ + k_eco·(D_terrain − 1.3).",
        default=6.5, unit="deg", minimum=0.0, maximum=30.0, recommended=(5.0, 8.0), source="paper II.C (8-1)")
    variants: int = option(
        "int", "Distinct grown plants (meshes) per species and angle class; plants share them.",
        default=3, minimum=1, maximum=16)
    angle_step_deg: float = option(
        "float", "Width of the angle classes: plants whose eq. (8-1) + (14) adjustment falls in one class "
        "share its variants (grown at the class centre).", default=2.0, unit="deg",
        exclusive_minimum=0.0, maximum=45.0)
    max_symbols: int = option(
        "int", "Cap on L-system modules of all variants together; growth beyond it is an error naming the "
        "species and iteration.", default=20_000_000, minimum=1000, maximum=500_000_000)
    exclude: tuple = section_list(
        MaskConfig, "Areas where nothing is planted (paths, buildings, open social space).", max_items=256)

    @rule("flat_slope_deg", "steep_slope_deg")
    def _slope_order(v):
        if v.steep_slope_deg < v.flat_slope_deg:
            return [(("steep_slope_deg",), f"must not be below flat_slope_deg ({v.flat_slope_deg:g}°)")]
        return []



#: the paper's ripple ranges per waterscape kind (II.D, eq. (11)): amplitude m, frequency Hz
RIPPLE_RANGES = {"static": {"amplitude_m": (0.02, 0.05), "frequency_hz": (0.5, 1.0)},
                 "dynamic": {"amplitude_m": (0.05, 0.1), "frequency_hz": (1.0, 2.0)}}


@dataclass(frozen=True)
class WaterBodyConfig:
    """A pond or pool (paper II.D): an outline, or a basin placed at low ground, whose shoreline
    is given a target box-counting dimension (eq. (13)) and whose surface ripples (eq. (11))."""

    name: str = option("str", "Name in the report and the glb; null: water_1, water_2 …", default=None,
                       nullable=True)
    outline: tuple = option(
        "points", "Rough outline [x, y] in site metres: the water covers it, and the natural shoreline "
        "wanders up to about 2 × roughness_m outside it (with the default roughness the water comes out "
        "1.3–2.7 × the outline's area: draw it smaller). Null: place a basin of area_m2 at the lowest ground.", default=None, nullable=True, unit="m",
        max_items=5_000)
    area_m2: float = option(
        "float", "Automatic placement: a basin of about this area at the lowest ground of the site "
        "(only without outline).", default=None, nullable=True, unit="m²", exclusive_minimum=0.0)
    dimension: float = option(
        "float", "Target box-counting dimension D of the shoreline (eq. (13)), met within ±0.05 "
        "(docs/water.md). Default: a natural shoreline; the paper uses 1.5–1.7.",
        default=1.3, minimum=1.1, maximum=1.7, recommended=(1.2, 1.7),
        source="paper II.D: 1.5–1.7 (Project C: 1.5 → 1.7); real shorelines measure about 1.2–1.3")
    roughness_m: float = option(
        "float", "How far the shoreline may wander from the outline: w, the band outside it (2w wide) "
        "in which the shoreline is a contour of the fBm field alone, narrowed where the outline is "
        "narrow. Null: 20 % of the outline's equivalent radius, widened to 32 % and 50 % if the target "
        "is not met.", default=None, nullable=True,
        unit="m", exclusive_minimum=0.0, maximum=1000.0)
    level_m: float = option(
        "float", "Water level. Null: the median ground height on the shoreline minus the middle of bank_m.",
        default=None, nullable=True, unit="m", minimum=-500.0, maximum=9000.0)
    bank_m: tuple = option(
        "vec2", "Allowed bank height [low, high]: the ground one cell outside the shoreline minus the "
        "water level (paper III.B.2: 0.3–0.8 m). The terrain is shaped to keep it.",
        default=(0.3, 0.8), unit="m", minimum=0.0, maximum=20.0)
    depth_m: float = option("float", "Depth of the bed below the level, reached shelf_m from the shore.",
                            default=1.0, unit="m", exclusive_minimum=0.0, maximum=100.0)
    shelf_m: float = option("float", "Width of the shelf over which the bed deepens from the shore.",
                            default=2.0, unit="m", exclusive_minimum=0.0, maximum=1000.0)
    kind: str = option("choice", "static (ponds, pools) or dynamic (fountains, streams) waterscape; sets "
                       "the ripple ranges (paper II.D).", default="static", choices=("static", "dynamic"))
    amplitude_m: float = option(
        "float", "Ripple amplitude A of eq. (11). Null: the middle of the kind's range (static "
        "0.02–0.05 m, dynamic 0.05–0.1 m; a warning outside).", default=None, nullable=True, unit="m",
        minimum=0.0, maximum=5.0)
    frequency_hz: float = option(
        "float", "Ripple frequency f of eq. (11). Null: the middle of the kind's range (static "
        "0.5–1 Hz, dynamic 1–2 Hz; a warning outside).", default=None, nullable=True, unit="Hz",
        minimum=0.0, maximum=50.0)
    ripple_hurst: float = option(
        "float", "Hurst exponent H of the ripple field B_H (eq. (12)); larger is smoother.", default=0.65,
        exclusive_minimum=0.0, exclusive_maximum=1.0, recommended=(0.5, 0.8), source="paper II.D")
    transparency: float = option(
        "float", "The paper's water transparency (Table 1): 0 opaque … 1 clear; alpha = 1 − transparency.",
        default=0.55, minimum=0.0, maximum=1.0)
    colour: str = option("str", "Water colour, sRGB '#rrggbb'.", default="#2f6f8f")

    @rule("outline", "area_m2")
    def _outline_or_area(v):
        if (v.outline is None) == (v.area_m2 is None):
            return [((), "give either outline (a polygon) or area_m2 (automatic placement), not both or neither")]
        return []

    @rule("bank_m")
    def _bank_order(v):
        lo, hi = v.bank_m
        return [(("bank_m",), f"the range must be [low, high], got [{lo:g}, {hi:g}]")] if lo > hi else []

    @rule("colour")
    def _hex(v):
        import re

        return [] if re.fullmatch(r"#[0-9a-fA-F]{6}", v.colour) else \
            [(("colour",), f"expected an sRGB colour '#rrggbb', got {v.colour!r}")]


@dataclass(frozen=True)
class WaterConfig:
    """Water bodies (paper II.D): fBm shorelines, carved banks and beds, ripple frames."""

    bodies: tuple = section_list(WaterBodyConfig, "The water bodies.", max_items=32)
    midpoint: str = option(
        "choice", "Midpoint displacement of the fBm fields (eq. (12)): standard (mean of the neighbours "
        "plus N(0,1)·2^(−H·k)) or paper (its printed 1/√2 · sum of two neighbours; docs/water.md).",
        default="standard", choices=("standard", "paper"))
    frames: bool = option("bool", "Write the ripple frames ripple.0001.exr … (eq. (11)).", default=True)
    duration_s: float = option("float", "Simulated time of the ripple frames.", default=2.0, unit="s",
                               exclusive_minimum=0.0, maximum=60.0, recommended=(0.0, 10.0), source="paper II.D")
    fps: float = option("float", "Frames per second of the ripple sequence.", default=12.0,
                        exclusive_minimum=0.0, maximum=120.0)
    mesh_ripple: bool = option(
        "bool", "Displace water.glb's surface by the first ripple frame (else flat at the level).",
        default=False)


PERCENTILES = ("p90", "p95", "p99", "max")
LOWER_PERCENTILES = ("min", "p5", "p10", "p25", "p50")


def _template(kind: str, doc: str, **kw):
    """A zone key whose null means: the value of the zone's function / group template
    (fractscape/data/templates.yaml, `fractscape presets`)."""
    return option(kind, doc + " Null: the preset's (`fractscape presets`).", default=None, nullable=True, **kw)


@dataclass(frozen=True)
class ZoneConfig:
    """A functional zone of the site plan (paper IV.A): a polygon with a function and optionally a
    population group. Its limits start from the templates of both (the tighter bound wins) and
    every key below overrides them."""

    name: str = option("str", "Zone name, used in the report, the preview and plants.csv.")
    function: str = option("choice", "What the zone is for (paper IV.A.1).", choices=ZONE_FUNCTIONS)
    polygon: tuple = option("points", "Outline [x, y] in site metres; on the site, not crossing itself, "
                            "not overlapping another zone.", unit="m", max_items=5_000)
    group: str = option("choice", "Who it is for (paper IV.A.2); null: everyone.", default=None, nullable=True,
                        choices=POPULATION_GROUPS)
    slope_max_deg: float = _template("float", "Upper slope limit (eq. (6)), checked on `statistic`.", unit="deg",
                                     exclusive_minimum=0.0, exclusive_maximum=90.0)
    slope_min_deg: float = _template("float", "Lower slope limit, checked on `lower_statistic`; shaping adds "
                                     "gentle undulation where the ground is flatter.", unit="deg",
                                     minimum=0.0, exclusive_maximum=90.0)
    relief_max_m: float = _template("float", "Largest elevation difference within the zone: the spread between "
                                    "the `statistic` percentile of its heights and the complementary one "
                                    "(p95: p95 − p5; max: max − min).", unit="m", exclusive_minimum=0.0)
    coverage: float = _template("float", "Vegetation coverage target (eq. (10), union of canopies) in the zone; "
                                "met within ±design.coverage_tolerance.", minimum=0.0, maximum=1.0)
    coverage_max: float = _template("float", "Upper limit on the zone's vegetation coverage.", minimum=0.0,
                                    maximum=1.0)
    arbor_species: tuple = _template("vec2", "Number of arbor species to plant in the zone [low, high].",
                                     minimum=0.0, maximum=64.0)
    shrub_species: tuple = _template("vec2", "Number of shrub species to plant in the zone [low, high].",
                                     minimum=0.0, maximum=64.0)
    theta_range_deg: tuple = _template("vec2", "Range every plant's branching angle θ₀ + Δθ (eq. (8), (14)) must "
                                       "lie in; θ₀ is drawn inside it.", unit="deg", minimum=0.0, maximum=120.0)
    open_space_m2: float = _template("float", "Smallest contiguous open space (no canopy, water or building; "
                                     "slope within the limit) the zone must hold; its interior is kept free of "
                                     "plants.", unit="m²", minimum=0.0)
    n_max: int = _template("int", "N_max of the terrain's Mandelbrot layers inside the zone (eq. (1)–(4)).",
                           minimum=1, maximum=100_000)
    elevation_coefficient: float = _template(
        "float", "Starting relief multiplier k_e inside the zone (eq. (5)): heights are scaled about the zone's "
        "mean, h' = m + k_e·(h − m); shaping bisects it down while a limit fails.", exclusive_minimum=0.0,
        maximum=1.0)
    perturbation: float = _template("float", "Branching perturbation δ of eq. (8) as a share of the species' δ "
                                    "range: δ = δ_low + p·(δ_high − δ_low).", minimum=0.0, maximum=1.0)
    growth_length: float = _template("float", "Trunk length multiplier on L₀ (eq. (7)): taller trunks, the same "
                                     "crown.", exclusive_minimum=0.0, maximum=5.0)
    flat_shrub_share: float = _template("float", "Share of shrubs among the zone's plants on flat ground "
                                        "(vegetation.flat_shrub_share for the zone).", minimum=0.0, maximum=1.0)
    ripple_frequency_hz: float = _template("float", "Ripple frequency f (eq. (11)) of dynamic water bodies in the "
                                           "zone whose frequency_hz is null.", unit="Hz", exclusive_minimum=0.0,
                                           maximum=50.0)
    dynamic_water: bool = _template("bool", "The zone must hold (or border, within design.water_reach_m) a "
                                    "dynamic water body.")
    allow_water: bool = _template("bool", "Water may lie in the zone (leisure: only when declared here).")
    statistic: str = option("choice", "Statistic of the zone's cells that upper limits check.", default="p95",
                            choices=PERCENTILES)
    lower_statistic: str = option("choice", "Statistic of the zone's cells that slope_min_deg checks.",
                                  default="p50", choices=LOWER_PERCENTILES)


@dataclass(frozen=True)
class BuildingConfig:
    """A building footprint or other hard area: a level pad, no planting; buildings block paths."""

    polygon: tuple = option("points", "Footprint [x, y] in site metres.", unit="m", max_items=5_000)
    name: str = option("str", "Name in the report and scene.glb; null: building_1 …", default=None, nullable=True)
    kind: str = option("choice", "building: a closed footprint (scene.glb shows a block of height_m); hard: "
                       "paving (a plaza, a court) that paths may cross.", default="building",
                       choices=("building", "hard"))
    height_m: float = option("float", "Height of the block in scene.glb (buildings only).", default=9.0, unit="m",
                             exclusive_minimum=0.0, maximum=500.0)


@dataclass(frozen=True)
class EntranceConfig:
    """A way into the site: where the path network starts."""

    point: tuple = option("vec2", "Position [x, y] in site metres, on the site's edge (within 1 m).", unit="m")
    name: str = option("str", "Entrance name; null: entrance_1 …", default=None, nullable=True)


@dataclass(frozen=True)
class PathConfig:
    """A fixed path that already exists or is drawn by the designer; routed paths reuse it."""

    points: tuple = option("points", "Centre line [x, y] in site metres (an open polyline).", unit="m",
                           max_items=5_000, min_items=2)
    name: str = option("str", "Path name; null: path_1 …", default=None, nullable=True)
    width_m: float = option("float", "Path width; null: design.path_width_m.", default=None, nullable=True,
                            unit="m", exclusive_minimum=0.0, maximum=50.0)


@dataclass(frozen=True)
class DesignConfig:
    """The design layer's settings: shaping, verification, paths and accessibility (paper IV.A, V.C)."""

    blend_m: float = option("float", "Width of the band outside each zone over which its shaping fades out, so "
                            "no cliff appears at its edge.", default=4.0, unit="m", minimum=0.0, maximum=200.0)
    rounds: int = option("int", "Most verification-and-adjustment rounds of the shaping (each bisects the "
                         "elevation coefficient of the zones still failing).", default=8, minimum=1, maximum=50)
    relax: str = option("choice", "How shaping holds each zone to its upper slope limit, exactly (the "
                        "slope-limited envelope, docs/design-layer.md): balanced: the mean of the cut and the "
                        "fill envelopes (moves ground both ways); cut: lowers ground only; fill: raises it only.",
                        default="balanced", choices=("balanced", "cut", "fill"))
    coverage_tolerance: float = option("float", "How far a zone's coverage may miss its target.", default=0.05,
                                       minimum=0.0, maximum=1.0)
    path_width_m: float = option("float", "Width of routed paths.", default=2.0, unit="m",
                                 exclusive_minimum=0.0, maximum=50.0, recommended=(1.5, 4.0),
                                 source="ADA 2010 §403.5.1 (0.915 m minimum clear width); two people pass at 1.5 m")
    walk_grade: float = option("float", "Steepest running grade of a walk (rise/run).", default=0.05,
                               exclusive_minimum=0.0, maximum=0.5, recommended=(0.0, 0.05),
                               source="ADA 2010 Standards §403.3: 1:20")
    ramp_grade: float = option("float", "Steepest grade a route may use at all (as a ramp with landings).",
                               default=0.0833, exclusive_minimum=0.0, maximum=0.5, recommended=(0.0, 0.0833),
                               source="ADA 2010 Standards §405.2: 1:12")
    reach_m: float = option("float", "A cell is accessible when it lies within this walking distance of a "
                            "path, over ground no steeper than reach_grade.", default=15.0, unit="m",
                            exclusive_minimum=0.0, maximum=1000.0)
    reach_grade: float = option("float", "Steepest open ground (lawn, planting) a person walks on off the paths.",
                                default=0.25, exclusive_minimum=0.0, maximum=2.0, recommended=(0.0, 0.33),
                                source="landscape practice: lawns up to 1:4 are walked, 1:3 is the mowing limit")
    spurs: int = option("int", "Most extra routes per zone that extend the network into it until its path "
                        "coverage is met.", default=16, minimum=0, maximum=100)
    path_coverage_min: float = option("float", "Share of the activity zones' area that must be accessible.",
                                      default=0.9, minimum=0.0, maximum=1.0, source="paper V.C: ≥ 90 %")
    water_reach_m: float = option("float", "How close a dynamic water body must be to a zone that asks for one.",
                                  default=10.0, unit="m", minimum=0.0, maximum=1000.0)
    baseline: bool = option("bool", "Also measure a conventional layout of the same site (flat grading, "
                            "uniform lawn, regular tree rows, same zones and entrances) for comparison.",
                            default=True)

    @rule("walk_grade", "ramp_grade")
    def _grades(v):
        if v.ramp_grade < v.walk_grade:
            return [(("ramp_grade",), f"must not be below walk_grade ({v.walk_grade:g})")]
        return []


@dataclass(frozen=True)
class DxfLayersConfig:
    """design.dxf's layer names (AIA/NCS CAD layer guidelines: discipline, major group, minor group)."""

    contours_major: str = option("str", "Major contours of the proposed ground.", default="C-TOPO-MAJR")
    contours_minor: str = option("str", "Minor contours of the proposed ground.", default="C-TOPO-MINR")
    existing_major: str = option("str", "Major contours of the existing ground.", default="V-TOPO-MAJR")
    existing_minor: str = option("str", "Minor contours of the existing ground.", default="V-TOPO-MINR")
    zones: str = option("str", "Prefix of the zone layers: <prefix>-LEIS, -ECOL, -SOCL, with -CHLD, -ELDR or "
                        "-YUTH for a group (so a CAD drawing carries each zone's function and group).",
                        default="L-ZONE")
    buildings: str = option("str", "Building footprints.", default="A-BLDG-OTLN")
    hard: str = option("str", "Hard areas (paving).", default="L-PAVE-OTLN")
    paths: str = option("str", "Fixed path centre lines (site.plan reads this layer back).", default="L-WALK-CNTR")
    routed_paths: str = option("str", "Routed path centre lines (new work: not read back as fixed paths).",
                               default="L-WALK-CNTR-NEWW")
    path_edges: str = option("str", "Path edges (the centre line offset by half the width each side).",
                             default="L-WALK-EDGE")
    water: str = option("str", "Water outlines.", default="L-WATR-OTLN")
    trees: str = option("str", "Arbor inserts (one block per species, scaled to the canopy).", default="L-PLNT-TREE")
    shrubs: str = option("str", "Shrub inserts.", default="L-PLNT-SHRB")
    entrances: str = option("str", "Entrances (points and labels).", default="L-SITE-ENTR")
    boundary: str = option("str", "The site boundary.", default="L-SITE-BNDY")


UNITY_SIZES = tuple(2 ** n + 1 for n in range(5, 13))            # 33 … 4097 (Unity's heightmap resolutions)
UNREAL_SIZES = (127, 253, 505, 1009, 2017, 4033, 8129)            # Unreal's recommended landscape sizes


@dataclass(frozen=True)
class OutputConfig:
    """Which files to write and how."""

    exr_compression: str = option(
        "choice", "Lossless EXR compression. (Lossy DWAA and half floats are not offered: "
        "they are off by metres on tall terrains.)", default="zip", choices=("zip", "piz", "none"))
    preview: bool = option("bool", "Write preview.png (hillshade and slope classes).", default=True)
    maps: bool = option(
        "bool", "Write splat.png (RGBA material weights), normal.png (tangent-space normals) and "
        "albedo.png (material colours).", default=True)
    mesh: bool = option("bool", "Write terrain.glb (glTF 2.0 binary, Y up, metres, albedo texture).",
                        default=True)
    scene: bool = option("bool", "Write scene.glb: terrain, water, vegetation and buildings in one glTF file "
                         "(needs mesh).", default=True)
    mesh_max_triangles: int = option(
        "int", "Decimate the mesh to at most this many triangles (quadric decimation). Null: the full "
        "grid, 2 · (rows − 1) · (columns − 1) triangles. A warning says when the outline needs more.",
        default=None, nullable=True, minimum=2, maximum=200_000_000)
    heightmap_png16: bool = option(
        "bool", "Write height16.png: 16-bit greyscale, no gamma, 0 = lowest and 65535 = highest point "
        "(range in the report), row 0 north.", default=True)
    heightmap_raw: bool = option(
        "bool", "Write height.r16: the same values as raw little-endian uint16, row 0 north.", default=True)
    unity: bool = option(
        "bool", "Write unity_height.r16 for Unity's terrain import (2ⁿ+1 square, R16, Windows byte "
        "order); the report gives the import settings.", default=True)
    unity_size: int = option(
        "choice", "Unity heightmap resolution; null: the smallest 2ⁿ+1 covering the grid (≤ 4097).",
        default=None, nullable=True, choices=UNITY_SIZES)
    unity_flip: bool = option(
        "bool", "Write the north row first, for importing with Unity's 'Flip Vertically' ticked "
        "(default: south row first, to import with it unticked).", default=False)
    unreal: bool = option(
        "bool", "Write unreal_height.png for Unreal's landscape import (16-bit, recommended size); "
        "the report gives the X/Y/Z scale to enter.", default=True)
    unreal_size: int = option(
        "choice", "Unreal landscape size; null: the smallest recommended size covering the grid.",
        default=None, nullable=True, choices=UNREAL_SIZES)
    geotiff: bool = option(
        "bool", "Write terrain.tif: the proposed ground as a float32 GeoTIFF (tiled, DEFLATE, NaN nodata, north-up) "
        "in site.crs, with the existing ground and the cut/fill depth as bands 2 and 3 when site.ground is given. "
        "Null: when the site is real (site.crs, site.ground, site.plan or site.boundary given).",
        default=None, nullable=True)
    cog: bool = option("bool", "Write terrain.tif as a Cloud-Optimized GeoTIFF (GDAL's COG driver: overviews, "
                       "header first).", default=False)
    gpkg: bool = option(
        "bool", "Write design.gpkg: contours, zones, paths, buildings, water, plants and entrances as GeoPackage "
        "layers in site.crs. Null: when the site is real.", default=None, nullable=True)
    dxf: bool = option(
        "bool", "Write design.dxf: the same in a DXF drawing in metres (contours with elevation, outlines, path "
        "centre lines and edges, a block per species). Null: when the site is real.", default=None, nullable=True)
    geojson: bool = option(
        "bool", "Write design.geojson: the site plan and plants as RFC 7946 GeoJSON (WGS 84 longitude/latitude). "
        "Needs site.crs (site metres in a GeoJSON are read as degrees). Null: when site.crs is given.",
        default=None, nullable=True)
    contour_interval_m: float = option("float", "Vertical interval of the contours in design.gpkg and design.dxf.",
                                       default=0.25, unit="m", exclusive_minimum=0.0, maximum=100.0,
                                       recommended=(0.1, 5.0), source="site plans at 1:200–1:1000")
    contour_major_every: int = option("int", "Every n-th contour is a major one (labelled, heavier).", default=5,
                                      minimum=1, maximum=100)
    dxf_layers: DxfLayersConfig = section(DxfLayersConfig, "design.dxf's layer names.")


@dataclass(frozen=True)
class ProjectConfig:
    """One residential site and the parameters of each generation stage."""

    name: str = option("str", "Project name, used in titles and the report.")
    seed: int = option(
        "int", "Seed of every random choice; same inputs and seed give identical outputs.",
        default=0, minimum=0, maximum=2**63 - 1)
    site: SiteConfig = section(SiteConfig, "Site size and grid.")
    terrain: TerrainConfig = section(TerrainConfig, "Terrain stage.")
    materials: MaterialsConfig = section(MaterialsConfig, "Materials and splat weights.")
    water: WaterConfig = section(WaterConfig, "Water stage.")
    vegetation: VegetationConfig = section(VegetationConfig, "Vegetation stage.")
    zones: tuple = section_list(ZoneConfig, "Functional zones of the site plan (paper IV.A).", max_items=64)
    buildings: tuple = section_list(BuildingConfig, "Building footprints and hard areas.", max_items=256)
    entrances: tuple = section_list(EntranceConfig, "Entrances on the site's edge, where paths start.",
                                    max_items=32)
    paths: tuple = section_list(PathConfig, "Fixed paths (routed paths are added to reach every zone).",
                                max_items=64)
    design: DesignConfig = section(DesignConfig, "Design layer: shaping, verification, paths, accessibility.")
    output: OutputConfig = section(OutputConfig, "Output files.")

    @rule("site", "output")
    def _geojson_needs_a_crs(v):
        if v.output.geojson and not v.site.crs:
            return [(("output", "geojson"), "needs site.crs: GeoJSON is WGS 84 longitude/latitude (RFC 7946), and "
                                            "site metres in it would be read as degrees")]
        return []

    @rule("name")
    def _name_not_blank(v):
        return [(("name",), "must not be empty")] if not v.name.strip() else []

    @rule("site", "terrain", "vegetation", "water", "zones", "buildings")
    def _polygons_are_simple_and_on_site(v):
        from .polygons import polygon_problems

        out = []
        sources = [(("terrain", "layers", i, "mask", "polygon"), layer.mask)
                   for i, layer in enumerate(v.terrain.layers)]
        sources += [(("terrain", "post", i, "mask", "polygon"), op.mask) for i, op in enumerate(v.terrain.post)]
        if v.vegetation is not None:
            sources += [(("vegetation", "exclude", i, "polygon"), m) for i, m in enumerate(v.vegetation.exclude)]
        if v.water is not None:
            sources += [(("water", "bodies", i, "outline"), SimpleNamespace(polygon=b.outline))
                        for i, b in enumerate(v.water.bodies) if b.outline is not None]
        sources += [(("zones", i, "polygon"), z) for i, z in enumerate(v.zones)]
        sources += [(("buildings", i, "polygon"), b) for i, b in enumerate(v.buildings)]
        for path, mask in sources:
            if mask is not None:
                out += [(path, message) for message in polygon_problems(mask.polygon, v.site.width_m, v.site.depth_m)]
        return out

    @rule("site", "terrain")
    def _layer_scales_fit_the_grid(v):
        """Wavelengths between a cell and (for diamond-square) twice the site; octaves above ¼ cell."""
        out = []
        cell = v.site.cell_size_m
        longest = max(v.site.width_m, v.site.depth_m)
        for i, layer in enumerate(v.terrain.layers if v.terrain.method == "layered" else ()):
            wavelength = layer.wavelength_m
            if wavelength is None and layer.scale is not None:
                wavelength = SCALE_PRESETS[layer.scale]["wavelength_m"]
            if wavelength is None:
                continue
            path = ("terrain", "layers", i, "wavelength_m")
            if wavelength < cell:
                out.append((path, f"{wavelength:g} m is below the cell size ({cell:g} m): "
                                  "such a layer is aliasing noise"))
            elif layer.method == "diamond_square" and wavelength > MAX_DS_WAVELENGTH_FACTOR * longest:
                out.append((path, f"{wavelength:g} m exceeds twice the site's longer side ({longest:g} m); "
                                  "a diamond-square lattice grows with the wavelength squared"))
            elif layer.method in ("perlin", "simplex") and layer.octaves is not None:
                finest = wavelength / layer.lacunarity ** (layer.octaves - 1)
                if finest < cell / 4:
                    most = 1 + int(math.floor(math.log(4 * wavelength / cell, layer.lacunarity)))
                    out.append((("terrain", "layers", i, "octaves"),
                                f"{layer.octaves} octaves reach {finest:.3g} m, below a quarter cell; "
                                f"use at most {most}"))
        return out
