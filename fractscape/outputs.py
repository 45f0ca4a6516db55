"""The registry of outputs: which file each writer makes, from which grids and objects.

In the style of trimesh's exchange modules: :data:`OUTPUTS` lists every file a run can write,
each an :class:`Output` with its name, role (the report's ``outputs[].role``), description, the
condition that enables it and the adapter that turns the run's context into the arguments of a
format writer in :mod:`fractscape.io` (which knows nothing of fractals). A new format is a new
entry here; the pipeline writes :func:`planned_outputs` in order, then the report.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from ._version import __version__
from .analysis.slope_stats import SLOPE_CLASSES, slope_class_index
from .config.model import UNITY_SIZES, UNREAL_SIZES
from .gis_outputs import (site_is_real, write_design_dxf, write_design_geojson, write_design_gpkg,
                          write_terrain_tif)
from .io.exr import write_exr
from .io.png import write_png8, write_png16
from .io.preview import write_preview
from .io.raw import quantise_u16, quantised_samples, smallest_covering, unreal_scales, write_r16
from .io.terrain_gltf import terrain_mesh, write_terrain_glb
from .materials.palette import ALBEDO_LINEAR, MATERIALS
from .water.ripple import frame_count

if TYPE_CHECKING:
    from .pipeline import Context

__all__ = ["OUTPUTS", "Output", "planned_outputs", "ripple_outputs"]

#: writers' peaks (fractscape.memory): the preview's grids (the hillshade's float64 intensity, its
#: RGBA bytes, the class colours and the path overlay: about 30 B a cell; its Pillow images are
#: sized by the picture, at most 2 × 720 × 960 pixels a map, not by the grid), terrain.exr's float32 copy of each channel
#: (4 B a channel; 36 B a cell on C's 9), the streamed terrain.glb (a block of rows and the
#: texture's PNG: 1.6–1.9 MiB at both cell sizes)
PREVIEW_BYTES_PER_CELL = 48
EXR_BYTES_PER_CHANNEL = 4
MESH_BYTES_PER_CELL = 8
#: terrain.tif: a float32 copy per band (three at most) and the cut/fill difference in float64
GEOTIFF_BYTES_PER_CELL = 3 * 4 + 8


def _cells(config) -> int:
    return config.site.rows * config.site.columns


def _gis(config, flag) -> bool:
    """A GIS output's switch: as set, or (null) on for a real site."""
    return site_is_real(config) if flag is None else bool(flag)


def exr_channels(config) -> int:
    """terrain.exr's channels: height, slope, dimension and material, and zone, path, vegetation,
    water mask and depth where the project has them."""
    return (4 + (1 if config.zones else 0) + (1 if config.entrances else 0) + (1 if config.vegetation.enabled else 0)
            + (2 if config.water.bodies else 0))


SLOPE_CLASS_COLOURS = ["#2b8a3e", "#8ccf6f", "#f2e394", "#e8913a", "#b0302a"]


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
        **({"fractscape.vertical_crs": c.site.vertical_crs} if c.site.vertical_crs else {}),
        **({"fractscape.rotation_deg": repr(float(c.site.rotation_deg))} if c.site.rotation_deg else {}),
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


def _preview_plants(ctx: Context) -> dict | None:
    plants = ctx.objects.get("plants")
    if plants is None:
        return None
    colour = {name: s.leaf_colour for name, s in plants.species_info.items()}
    return {"x": plants.x, "y": plants.y, "radius": [plants.variants[v].canopy_radius_m for v in plants.variant],
            "colour": [colour[n] for n in plants.species],
            "legend": {f"{n} ({plants.species.count(n)})": colour[n] for n in colour if n in set(plants.species)}}


def _preview_water(ctx: Context) -> list | None:
    water = ctx.objects.get("water")
    return None if water is None else [b["polygon"] for b in water["bodies"]]


def _preview_site_plan(ctx: Context) -> dict:
    """The site plan layers of the preview: zones, buildings, paths, entrances."""
    c = ctx.config
    if not (c.zones or c.buildings or c.entrances):
        return {"boundary": np.asarray(c.site.boundary)} if c.site.boundary is not None else {}
    return {
        "zones": [{"name": z.name, "function": z.function, "group": z.group, "polygon": np.asarray(z.polygon)}
                  for z in c.zones] or None,
        "buildings": [np.asarray(b.polygon) for b in c.buildings if b.kind == "building"] or None,
        "hard_areas": [np.asarray(b.polygon) for b in c.buildings if b.kind == "hard"] or None,
        "paths": (ctx.grids["path"] > 0.5) if "path" in ctx.grids else None,
        "entrances": [(e.name or f"entrance_{i + 1}", e.point[0], e.point[1]) for i, e in enumerate(c.entrances)]
                     or None,
        "boundary": np.asarray(c.site.boundary) if c.site.boundary is not None else None,
    }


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
                  f"under 8° · seed {c.seed}"), plants=_preview_plants(ctx), water=_preview_water(ctx),
        **_preview_site_plan(ctx))


def _write_scene(ctx: Context, path: Path) -> dict:
    """scene.glb: terrain, water and vegetation (already written beside it) and the buildings, in one file."""
    from .site.rasterise import sample_bilinear
    from .io.scene_gltf import merge_glb

    parts = [(name.split(".")[0], path.parent / name) for name in ("terrain.glb", "water.glb", "vegetation.glb")
             if (path.parent / name).is_file()]
    cell = ctx.grid.cell_size_m
    buildings = []
    for i, b in enumerate(ctx.config.buildings):
        if b.kind != "building":
            continue
        poly = np.asarray(b.polygon, dtype=np.float64)
        base = float(sample_bilinear(ctx.grids["height"], poly[:, 0], poly[:, 1], cell).min())
        buildings.append({"name": b.name or f"building_{i + 1}", "polygon": poly, "base_m": base,
                          "height_m": b.height_m})
    return merge_glb(parts, path, extras=_glb_extras(ctx), generator=f"fractscape {__version__}",
                     buildings=buildings or None)


def _height_u16(ctx: Context):
    return ctx.derived("height_u16", lambda: quantise_u16(ctx.grids["height"]))


def _write_splat(ctx: Context, path: Path) -> dict:
    write_png8(path, ctx.grids["splat"])
    return {"channels": dict(zip("RGBA", MATERIALS)), "encoding": "linear weights, 8-bit, R+G+B+A = 255",
            "row_order": "north first"}


def _write_normal_map(ctx: Context, path: Path) -> dict:
    write_png8(path, ctx.grids["normal_map"])
    return {"convention": "tangent space, OpenGL/glTF (+X east = R, +Y north = G, +Z up = B); "
                          "DirectX/Unreal expect green flipped", "row_order": "north first"}


def _write_albedo(ctx: Context, path: Path) -> dict:
    write_png8(path, ctx.grids["albedo"])
    return {"encoding": "sRGB", "materials_linear_rgb": {m: list(c) for m, c in zip(MATERIALS, ALBEDO_LINEAR)}}


def _write_mesh(ctx: Context, path: Path) -> dict:
    budget = ctx.config.output.mesh_max_triangles
    mesh = terrain_mesh(ctx.grids["height"], ctx.grids["normals"], ctx.grid.cell_size_m, ctx.grids["albedo"],
                        max_triangles=budget)
    if budget is not None and mesh.triangle_count > budget:
        ctx.warnings.append(f"output.mesh_max_triangles: decimation stopped at {mesh.triangle_count} triangles, "
                            f"above the budget of {budget} (the outline needs them)")
    write_terrain_glb(path, mesh, extras=_glb_extras(ctx), generator=f"fractscape {__version__}")
    return {"vertices": mesh.vertex_count, "triangles": mesh.triangle_count, "decimated": mesh.decimated,
            "frame": "X east, Y up, Z south (glTF); metres; vertices at cell centres"}


def _height_range(values_lo_hi) -> dict:
    _, lo, hi = values_lo_hi
    return {"height_min_m": lo, "height_max_m": hi, "metres_per_unit": (hi - lo) / 65535.0}


def _write_png16(ctx: Context, path: Path) -> dict:
    q = _height_u16(ctx)
    write_png16(path, q[0])
    return {**_height_range(q), "rows": ctx.grid.rows, "columns": ctx.grid.columns, "row_order": "north first"}


def _write_raw(ctx: Context, path: Path) -> dict:
    q = _height_u16(ctx)
    write_r16(path, q[0])
    return {**_height_range(q), "rows": ctx.grid.rows, "columns": ctx.grid.columns, "row_order": "north first",
            "byte_order": "little-endian", "format": "uint16, no header"}


def _engine_samples(ctx: Context, size: int):
    """The height resampled to size × size engine samples, quantised against the grid's own range."""
    return quantised_samples(ctx.grids["height"], (size, size))


def _write_unity(ctx: Context, path: Path) -> dict:
    o, g = ctx.config.output, ctx.grid
    size = o.unity_size or smallest_covering(UNITY_SIZES, max(g.rows, g.columns))
    q = _engine_samples(ctx, size)
    write_r16(path, q[0] if o.unity_flip else q[0][::-1])
    # Unity's raw import reads v/65536 of the terrain height (docs/tools.md), so the height that
    # puts 65535 at the highest point is (hi − lo) · 65536/65535
    return {**_height_range(q), "resolution": size, "depth": "16 bit", "byte_order": "Windows",
            "flip_vertically": bool(o.unity_flip),
            "row_order": "north first" if o.unity_flip else "south first",
            "terrain_size_m": {"x_width": g.width_m, "y_height": (q[2] - q[1]) * 65536.0 / 65535.0,
                               "z_length": g.depth_m},
            "terrain_position_y_m": q[1]}


def _write_unreal(ctx: Context, path: Path) -> dict:
    o, g = ctx.config.output, ctx.grid
    size = o.unreal_size or smallest_covering(UNREAL_SIZES, max(g.rows, g.columns))
    q = _engine_samples(ctx, size)
    write_png16(path, q[0])
    return {**_height_range(q), "size": size, "row_order": "north first (Unreal's +Y points south)",
            **unreal_scales(g.width_m, g.depth_m, size, q[1], q[2])}


def _glb_extras(ctx: Context) -> dict:
    c = ctx.config
    return {"fractscape_version": __version__, "project": c.name, "seed": str(c.seed),
            "config_sha256": ctx.project.sha256, "frame": "X east, Y up, Z south; metres",
            "origin_m": list(ctx.grid.origin_m), "crs": c.site.crs,
            **({"vertical_crs": c.site.vertical_crs} if c.site.vertical_crs else {}),
            **({"rotation_deg": c.site.rotation_deg} if c.site.rotation_deg else {})}


def _write_vegetation_glb(ctx: Context, path: Path) -> dict:
    from .io.vegetation_gltf import plant_buffers, write_vegetation_glb
    from .colour import srgb_hex_to_linear
    from .vegetation.tree import variant_name

    plants = ctx.objects["plants"]

    def variants():
        # one at a time, as the writer asks: it keeps only the distinct buffers it stores
        for v in plants.variants:
            s = plants.species_info[v.params.species]
            mesh = plant_buffers(v.seg_start, v.seg_end, v.radius, v.end_radius, v.leaf_pos, v.leaf_dir, v.leaf_up,
                                 leaf_size_m=v.params.leaf_size_m, bark_rgb_linear=srgb_hex_to_linear(s.bark_colour),
                                 leaf_rgb_linear=srgb_hex_to_linear(s.leaf_colour))
            yield {"name": variant_name(v.params), "mesh": mesh,
                   "material": {"name": v.params.species, "roughness": 0.9, "double_sided": True},
                   "extras": {"species": v.params.species, "seed": str(v.params.seed),
                              "parameters": {k: val for k, val in asdict(v.params).items() if k != "seed"},
                              "height_m": v.height_m, "canopy_area_m2": v.canopy_area_m2,
                              "silhouette_dimension": v.silhouette["dimension"]}}

    table = {
        "variant": plants.variant, "position_m": np.stack([plants.x, plants.y, plants.z], axis=-1),
        "yaw_rad": plants.yaw_rad, "name": [f"plant_{i + 1:05d}" for i in range(len(plants))],
        "extras": [{"id": i + 1, "species": n} for i, n in enumerate(plants.species)]}
    info = write_vegetation_glb(path, variants(), table, extras=_glb_extras(ctx),
                                generator=f"fractscape {__version__}")
    return {**info, "instancing": "plants are nodes sharing one mesh per variant (no EXT_mesh_gpu_instancing)"}


def _ripple_frame(ctx: Context, index: int) -> np.ndarray:
    """Frame ``index`` of eq. (11) (t = index / fps); frame 0 is computed once per run, since
    water.glb's displaced surface and ripple.0001.exr both use it."""
    from .water.ripple import ripple_frame_on_grid

    def make():
        return ripple_frame_on_grid(ctx.objects["water"]["bodies"], ctx.grid.shape, index / ctx.config.water.fps)

    return ctx.derived("ripple_frame_0", make) if index == 0 else make()


def _write_water_glb(ctx: Context, path: Path) -> dict:
    from .site.rasterise import sample_bilinear
    from .colour import srgb_hex_to_linear
    from .io.water_gltf import water_mesh, write_water_glb

    water = ctx.objects["water"]
    displacement = None
    if ctx.config.water.mesh_ripple:
        frame = _ripple_frame(ctx, 0)
        displacement = lambda x, y: sample_bilinear(frame, x, y, ctx.grid.cell_size_m)  # noqa: E731
    bodies = []
    for b in water["bodies"]:
        body = b["config"]
        mesh = water_mesh(b["polygon"], b["level_m"], max_edge_m=2 * ctx.grid.cell_size_m if displacement else None,
                          displacement=displacement)
        bodies.append({"name": b["name"], "mesh": mesh, "colour_linear": tuple(srgb_hex_to_linear(body.colour)),
                       "transparency": body.transparency,
                       "extras": {"level_m": b["level_m"], "kind": body.kind, "target_dimension": body.dimension}})
    return write_water_glb(path, bodies, extras=_glb_extras(ctx), generator=f"fractscape {__version__}")


def _write_ripple_frame(ctx: Context, path: Path, index: int) -> dict:
    t = index / ctx.config.water.fps
    frame = _ripple_frame(ctx, index)
    attrs = _exr_attributes(ctx)
    attrs["fractscape.units"] = "Y=m (ripple height above the water level)"
    attrs["fractscape.time_s"] = repr(t)
    write_exr(path, {"Y": frame}, attributes=attrs, compression=ctx.config.output.exr_compression,
              threads=ctx.threads)
    return {"time_s": t, "frame": index + 1, "max_abs_m": float(np.abs(frame).max())}


PLANT_COLUMNS = ["id", "species", "x_m", "y_m", "z_m", "height_m", "canopy_radius_m", "rotation_deg", "zone",
                 "variant", "slope_deg", "delta_theta_deg"]


#: with a georeference (site.crs), beside the site x/y
WORLD_COLUMNS = ["easting_m", "northing_m"]


def _write_plants_csv(ctx: Context, path: Path) -> dict:
    from .io.tables import write_csv
    from .site.georef import Georef

    rows = ctx.objects["plants"].table()
    columns = PLANT_COLUMNS
    info = {"rows": len(rows), "frame": "site metres: x east, y north; z terrain height at the base",
            "rotation": "degrees counter-clockwise from east, seen from above"}
    georef = Georef.from_site(ctx.config.site)
    if georef.is_real:
        e, n = georef.to_world([r["x_m"] for r in rows], [r["y_m"] for r in rows])
        for row, east, north in zip(rows, np.atleast_1d(e), np.atleast_1d(n)):
            row["easting_m"], row["northing_m"] = round(float(east), 3), round(float(north), 3)
        columns = PLANT_COLUMNS[:4] + WORLD_COLUMNS + PLANT_COLUMNS[4:]
        info["world"] = f"easting_m, northing_m in {georef.crs}"
    write_csv(path, rows, columns)
    return info


def _write_schedule(ctx: Context, path: Path) -> dict:
    from .io.tables import write_csv

    from .vegetation.schedule import SCHEDULE_COLUMNS, planting_schedule

    rows = planting_schedule(ctx.objects["plants"], ctx.objects["species"], ctx.metrics["vegetation"]["areas_m2"])
    write_csv(path, rows, SCHEDULE_COLUMNS)
    return {"rows": len(rows)}


@dataclass(frozen=True)
class Output:
    """One output file: ``write(ctx, path)`` makes it (and may return facts for the report's ``info``)
    when ``enabled(config)``; ``peak_bytes(config)`` is what writing it needs beyond the kept grids."""

    name: str
    role: str
    description: str
    write: Callable[[Context, Path], dict | None]     # may return facts for the report ("info")
    enabled: Callable = lambda config: True
    peak_bytes: Callable = lambda config: 0
    #: (grids, objects, metrics sections) it reads, where declared: an early output
    #: (``generate(early=…)``) is written once the stages writing them have run; None: after all
    reads: tuple | None = None


OUTPUTS = (
    Output("terrain.exr", "heightmap",
           "32-bit float EXR, one named channel per grid (height m, slope deg, dimension, material)",
           _write_terrain_exr, peak_bytes=lambda config: _cells(config) * EXR_BYTES_PER_CHANNEL * exr_channels(config)),
    Output("height_y.exr", "heightmap_y",
           "32-bit float EXR with the height alone in channel Y, for tools that read only Y/RGBA",
           _write_height_y_exr),
    Output("preview.png", "preview", "hillshaded elevation and slope classes", _write_preview,
           enabled=lambda config: config.output.preview,
           peak_bytes=lambda config: _cells(config) * PREVIEW_BYTES_PER_CELL,
           reads=(("height", "slope", "path"), ("plants", "water"), ("terrain",))),
    Output("splat.png", "splat_map", "RGBA material weights (grass, soil, stone, sand), linear",
           _write_splat, enabled=lambda config: config.output.maps),
    Output("normal.png", "normal_map", "tangent-space normal map (OpenGL/glTF convention)",
           _write_normal_map, enabled=lambda config: config.output.maps),
    Output("albedo.png", "albedo", "base colour baked from the material weights (sRGB)",
           _write_albedo, enabled=lambda config: config.output.maps),
    Output("terrain.glb", "mesh", "glTF 2.0 terrain mesh, metres, Y up, albedo texture",
           _write_mesh, enabled=lambda config: config.output.mesh,
           peak_bytes=lambda config: _cells(config) * MESH_BYTES_PER_CELL),
    Output("water.glb", "water_mesh", "glTF 2.0 water surfaces at their levels (alpha blend), metres, Y up",
           _write_water_glb, enabled=lambda config: bool(config.water.bodies)),
    Output("vegetation.glb", "vegetation_mesh",
           "glTF 2.0 plants: one mesh per grown variant, one node per plant (metres, Y up)",
           _write_vegetation_glb, enabled=lambda config: config.vegetation.enabled),
    Output("plants.csv", "plant_table", "one row per plant: species, position, height, canopy, rotation, zone",
           _write_plants_csv, enabled=lambda config: config.vegetation.enabled),
    Output("planting_schedule.csv", "planting_schedule", "count per species per zone, lawn and ground cover areas",
           _write_schedule, enabled=lambda config: config.vegetation.enabled),
    Output("scene.glb", "scene",
           "glTF 2.0 of the whole design: terrain, water, vegetation and buildings in the site frame",
           _write_scene, enabled=lambda config: config.output.mesh and config.output.scene),
    Output("terrain.tif", "geotiff",
           "float32 GeoTIFF of the proposed ground (and existing ground, cut/fill) in site.crs, north-up",
           write_terrain_tif, enabled=lambda config: _gis(config, config.output.geotiff),
           peak_bytes=lambda config: _cells(config) * GEOTIFF_BYTES_PER_CELL),
    Output("design.gpkg", "geopackage",
           "GeoPackage: contours, zones, paths, buildings, water, plants, entrances in site.crs",
           write_design_gpkg, enabled=lambda config: _gis(config, config.output.gpkg)),
    Output("design.geojson", "geojson", "RFC 7946 GeoJSON (WGS 84) of the site plan and plants",
           write_design_geojson, enabled=lambda config: bool(config.site.crs) and config.output.geojson is not False),
    Output("design.dxf", "dxf", "DXF drawing in metres: contours, outlines, paths, plant blocks (world coordinates)",
           write_design_dxf, enabled=lambda config: _gis(config, config.output.dxf)),
    Output("height16.png", "heightmap_png16", "16-bit greyscale heightmap, range in the report",
           _write_png16, enabled=lambda config: config.output.heightmap_png16),
    Output("height.r16", "heightmap_raw", "raw little-endian uint16 heightmap, range in the report",
           _write_raw, enabled=lambda config: config.output.heightmap_raw),
    Output("unity_height.r16", "unity_heightmap", "Unity terrain heightmap (2^n+1, R16, Windows)",
           _write_unity, enabled=lambda config: config.output.unity),
    Output("unreal_height.png", "unreal_heightmap", "Unreal landscape heightmap (16-bit PNG)",
           _write_unreal, enabled=lambda config: config.output.unreal),
)


def ripple_outputs(config) -> list[Output]:
    """ripple.0001.exr …: one EXR per frame of eq. (11) (channel Y, metres), when water has frames."""
    if not (config.water.bodies and config.water.frames):
        return []
    return [Output(f"ripple.{i + 1:04d}.exr", "ripple_frame", f"ripple height at t = {i / config.water.fps:g} s (eq. (11))",
                   lambda ctx, path, i=i: _write_ripple_frame(ctx, path, i))
            for i in range(frame_count(config.water))]


def planned_outputs(config) -> list[Output]:
    """The files a run of ``config`` writes, report excluded."""
    return [o for o in OUTPUTS if o.enabled(config)] + ripple_outputs(config)
