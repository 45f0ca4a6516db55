"""The GIS and CAD outputs: terrain.tif, design.gpkg, design.geojson and design.dxf, placed in the world.

These adapters turn a run's context into the arguments of the format writers
(:mod:`fractscape.io.geotiff`, :mod:`fractscape.io.vector`, :mod:`fractscape.io.dxf`), in world
coordinates through the site's georeference (:class:`fractscape.site.georef.Georef`): eastings and
northings in ``site.crs``, or the site frame shifted by ``site.origin_m`` under a local engineering
CRS when no CRS is given. Heights are the same numbers as in every other output.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ._version import __version__
from .site.georef import Georef
from .site.plan import zone_layer

if TYPE_CHECKING:
    from .pipeline import Context

__all__ = ["site_is_real", "contour_lines", "write_terrain_tif", "write_design_gpkg", "write_design_geojson",
           "write_design_dxf"]



def site_is_real(config) -> bool:
    """Whether the project places a real site: a CRS, existing ground, a plan file or a boundary."""
    s = config.site
    return bool(s.crs or s.ground is not None or s.plan is not None or s.boundary is not None)


def _georef(ctx: Context) -> Georef:
    return Georef.from_site(ctx.config.site)


def _tags(ctx: Context) -> dict:
    g = _georef(ctx)
    return {"TIFFTAG_SOFTWARE": f"fractscape {__version__}", "fractscape_project": ctx.config.name,
            "fractscape_seed": str(ctx.config.seed), "fractscape_origin_m": f"{g.origin_m[0]!r} {g.origin_m[1]!r}",
            "fractscape_rotation_deg": repr(g.rotation_deg)}


def _north_up(ctx: Context, bands: list[tuple[str, np.ndarray]]):
    """The bands on a north-up raster: as they are without rotation, else resampled bilinearly from
    the rotated grid (rasterio's warp with the rotated transform). Returns (bands, transform)."""
    g, grid = _georef(ctx), ctx.grid
    d = grid.cell_size_m
    if not g.rotated:
        return bands, (d, 0.0, g.origin_m[0], 0.0, -d, g.origin_m[1] + grid.depth_m)
    from affine import Affine
    from rasterio.crs import CRS
    from rasterio.warp import Resampling, reproject

    c, s = np.cos(np.radians(g.rotation_deg)), np.sin(np.radians(g.rotation_deg))
    src = Affine(c * d, s * d, g.origin_m[0] - s * grid.depth_m, s * d, -c * d, g.origin_m[1] + c * grid.depth_m)
    corners = np.array([(0, 0), (grid.width_m, 0), (0, grid.depth_m), (grid.width_m, grid.depth_m)])
    e, n = g.to_world(corners[:, 0], corners[:, 1])
    west, north = np.floor(e.min() / d) * d, np.ceil(n.max() / d) * d
    cols = int(np.ceil((e.max() - west) / d))
    rows = int(np.ceil((north - n.min()) / d))
    dst = Affine(d, 0.0, west, 0.0, -d, north)
    crs = CRS.from_wkt(g.crs_wkt())
    out = []
    for name, values in bands:
        target = np.full((rows, cols), np.nan, dtype=np.float32)
        reproject(np.ascontiguousarray(values, dtype=np.float32), target, src_transform=src, src_crs=crs,
                  dst_transform=dst, dst_crs=crs, src_nodata=np.nan, dst_nodata=np.nan,
                  resampling=Resampling.bilinear)
        out.append((name, target))
    return out, tuple(dst)[:6]


def write_terrain_tif(ctx: Context, path) -> dict:
    """terrain.tif: band 1 the proposed ground (m); with existing ground, band 2 the existing ground
    and band 3 the cut/fill depth (proposed − existing: positive = fill)."""
    from .io.geotiff import write_geotiff

    height = ctx.grids["height"]
    bands = [("proposed ground (m)", height)]
    if "existing" in ctx.grids:
        bands += [("existing ground (m)", ctx.grids["existing"]),
                  ("cut/fill depth (m, proposed - existing, + fill)", height - ctx.grids["existing"])]
    bands, transform = _north_up(ctx, bands)
    g = _georef(ctx)
    write_geotiff(path, bands, transform=transform, crs_wkt=g.crs_wkt(), cog=ctx.config.output.cog, tags=_tags(ctx))
    return {"bands": [name for name, _ in bands], "transform": list(transform),
            "crs": g.crs or "local engineering CRS (site frame, metres)", "cog": bool(ctx.config.output.cog),
            "pixel": "is area: the transform's origin is the outer corner, half a cell beyond the first centre",
            "resampled_north_up": g.rotated}


def contour_lines(height: np.ndarray, cell_size_m: float, interval_m: float, major_every: int) -> list:
    """Contours of a grid at multiples of ``interval_m``, in site metres.

    Returns
    -------
    list of (level_m, major, (n, 2) array of site (x, y))
        One entry per line (contourpy's lines through cell centres); ``major`` when the level is a
        multiple of ``major_every`` intervals.
    """
    import contourpy

    rows, cols = height.shape
    x = (np.arange(cols) + 0.5) * cell_size_m
    y = rows * cell_size_m - (np.arange(rows) + 0.5) * cell_size_m
    gen = contourpy.contour_generator(x, y, height, line_type=contourpy.LineType.Separate)
    lo, hi = float(np.nanmin(height)), float(np.nanmax(height))
    out = []
    for k in range(int(np.ceil(lo / interval_m)), int(np.floor(hi / interval_m)) + 1):
        level = k * interval_m
        for line in gen.lines(level):
            if len(line) >= 2:
                out.append((round(level, 6), k % major_every == 0, np.asarray(line)))
    return out


def _world_points(g: Georef, points) -> list:
    p = np.asarray(points, dtype=np.float64)
    e, n = g.to_world(p[:, 0], p[:, 1])
    return list(zip(e.tolist(), n.tolist()))


def _contours(ctx: Context, grid: str) -> list:
    """The contours of grid ``height`` or ``existing``, traced once for design.gpkg and design.dxf."""
    o = ctx.config.output
    return ctx.derived(f"contours_{grid}", lambda: contour_lines(ctx.grids[grid], ctx.grid.cell_size_m,
                                                                 o.contour_interval_m, o.contour_major_every))


def _routes(ctx: Context) -> list[dict]:
    """The path centre lines in site metres (made once for every GIS and CAD file)."""
    return ctx.derived("gis_routes", lambda: _route_lines(ctx))


def _route_lines(ctx: Context) -> list[dict]:
    """Fixed paths as drawn, routed paths through their cells (simplified within a quarter cell)."""
    from shapely.geometry import LineString

    c = ctx.config
    out = [{"name": p.name or f"path_{i + 1}", "kind": "fixed", "width_m": p.width_m or c.design.path_width_m,
            "points": np.asarray(p.points, dtype=np.float64)} for i, p in enumerate(c.paths)]
    paths = ctx.objects.get("paths")
    if paths is None:
        return out
    for zone, spur, route in paths["network"].routes:
        if len(route.cells) < 2:
            continue
        x, y = ctx.grid.cell_centre(route.cells[:, 0], route.cells[:, 1])
        line = LineString(np.column_stack([x, y])).simplify(0.25 * ctx.grid.cell_size_m)
        name = f"to {zone}" if spur is None else f"spur {spur} in {zone}"
        out.append({"name": name, "kind": "routed", "width_m": c.design.path_width_m,
                    "points": np.asarray(line.coords)})
    return out


def _zone_records(ctx: Context) -> list[dict]:
    results = {z["zone"]: z["passed"] for z in ctx.metrics.get("design", {}).get("zones", [])}
    return [{"name": z.name, "function": z.function, "group": z.group or "", "polygon": np.asarray(z.polygon),
             "passed": results.get(z.name)} for z in ctx.config.zones]


def _plants(ctx: Context) -> list[dict]:
    """The plants' records for the GIS and CAD files (made once for all of them)."""
    return ctx.derived("gis_plants", lambda: _plant_records(ctx))


def _plant_records(ctx: Context) -> list[dict]:
    plants = ctx.objects.get("plants")
    if plants is None:
        return []
    out = []
    for i in range(len(plants)):
        v = plants.variants[plants.variant[i]]
        out.append({"id": i + 1, "species": plants.species[i], "kind": plants.species_info[plants.species[i]].kind,
                    "x": float(plants.x[i]), "y": float(plants.y[i]), "z": float(plants.z[i]),
                    "height_m": round(v.height_m, 3), "canopy_radius_m": round(v.canopy_radius_m, 3),
                    "zone": plants.zone[i] or ""})
    return out


def _design_layers(ctx: Context, g: Georef, *, contours: bool = True) -> list:
    """The layers of design.gpkg (and design.geojson) in world coordinates."""
    from shapely.geometry import LineString, Point, Polygon

    from .io.vector import VectorLayer

    c = ctx.config
    layers = []
    if contours:
        grids = [("contours", "height")]
        if "existing" in ctx.grids:
            grids = [("contours_proposed", "height"), ("contours_existing", "existing")]
        for name, grid in grids:
            lines = _contours(ctx, grid)
            layers.append(VectorLayer(name, "LineString", [LineString(_world_points(g, p)) for _, _, p in lines],
                                      {"elevation_m": [level for level, _, _ in lines],
                                       "major": [int(major) for _, major, _ in lines]}))
    zones = _zone_records(ctx)
    layers.append(VectorLayer("zones", "Polygon", [Polygon(_world_points(g, z["polygon"])) for z in zones],
                              {"name": [z["name"] for z in zones], "function": [z["function"] for z in zones],
                               "group": [z["group"] for z in zones],
                               "area_m2": [round(Polygon(z["polygon"]).area, 3) for z in zones],
                               "passed": ["" if z["passed"] is None else ("pass" if z["passed"] else "fail")
                                          for z in zones]}))
    routes = _routes(ctx)
    layers.append(VectorLayer("paths", "LineString", [LineString(_world_points(g, r["points"])) for r in routes],
                              {"name": [r["name"] for r in routes], "kind": [r["kind"] for r in routes],
                               "width_m": [float(r["width_m"]) for r in routes]}))
    buildings = list(c.buildings)
    layers.append(VectorLayer("buildings", "Polygon", [Polygon(_world_points(g, b.polygon)) for b in buildings],
                              {"name": [b.name or f"building_{i + 1}" for i, b in enumerate(buildings)],
                               "kind": [b.kind for b in buildings], "height_m": [float(b.height_m) for b in buildings]}))
    water = (ctx.objects.get("water") or {}).get("bodies", [])
    layers.append(VectorLayer("water", "Polygon", [Polygon(_world_points(g, b["polygon"])) for b in water],
                              {"name": [b["name"] for b in water], "kind": [b["config"].kind for b in water],
                               "level_m": [float(b["level_m"]) for b in water],
                               "area_m2": [round(Polygon(b["polygon"]).area, 3) for b in water]}))
    plants = _plants(ctx)
    xy = _world_points(g, [(p["x"], p["y"]) for p in plants]) if plants else []
    layers.append(VectorLayer("plants", "Point", [Point(e, n) for e, n in xy],
                              {"id": [p["id"] for p in plants], "species": [p["species"] for p in plants],
                               "kind": [p["kind"] for p in plants], "height_m": [p["height_m"] for p in plants],
                               "canopy_radius_m": [p["canopy_radius_m"] for p in plants],
                               "base_m": [round(p["z"], 3) for p in plants], "zone": [p["zone"] for p in plants]}))
    entrances = list(c.entrances)
    layers.append(VectorLayer("entrances", "Point", [Point(*_world_points(g, [e.point])[0]) for e in entrances],
                              {"name": [e.name or f"entrance_{i + 1}" for i, e in enumerate(entrances)]}))
    if c.site.boundary is not None:
        layers.append(VectorLayer("boundary", "Polygon", [Polygon(_world_points(g, c.site.boundary))],
                                  {"name": ["site boundary"]}))
    return layers


def write_design_gpkg(ctx: Context, path) -> dict:
    """design.gpkg: contours, zones, paths, buildings, water, plants, entrances (and the boundary)."""
    from .io.vector import write_layers

    g = _georef(ctx)
    layers = _design_layers(ctx, g)
    write_layers(path, layers, crs_wkt=g.crs_wkt(), driver="GPKG")
    return {"layers": {layer.name: len(layer.geometries) for layer in layers},
            "crs": g.crs or "local engineering CRS (site frame, metres)",
            "contour_interval_m": ctx.config.output.contour_interval_m}


def write_design_geojson(ctx: Context, path) -> dict:
    """design.geojson: the site plan and the plants (no contours) as one RFC 7946 feature collection in
    WGS 84 longitude/latitude, each feature's ``layer`` property naming its design.gpkg layer."""
    import shapely
    from pyproj import Transformer

    from .io.vector import VectorLayer, write_layers

    g = _georef(ctx)
    to_wgs84 = Transformer.from_crs(g.horizontal_crs(), "EPSG:4326", always_xy=True)

    def lonlat(xy):
        lon, lat = to_wgs84.transform(xy[:, 0], xy[:, 1])
        return np.column_stack([lon, lat])

    layers = _design_layers(ctx, g, contours=False)
    keys = ["layer"] + sorted({key for layer in layers for key in layer.fields})
    geometries, fields = [], {key: [] for key in keys}
    for layer in layers:
        geometries.extend(shapely.transform(geom, lonlat) for geom in layer.geometries)
        for key in keys:
            values = [layer.name] * len(layer.geometries) if key == "layer" else layer.fields.get(key)
            fields[key].extend(values if values is not None else [None] * len(layer.geometries))
    # a property some layers lack is null there (a number column: NaN, which GDAL writes as null)
    fields = {key: _nullable(values) for key, values in fields.items()}
    write_layers(path, [VectorLayer("design", "Unknown", geometries, fields)], crs_wkt="EPSG:4326", driver="GeoJSON")
    return {"features": len(geometries), "crs": "WGS 84 longitude/latitude (RFC 7946)"}


def _nullable(values: list) -> list:
    """A property column with its missing values: NaN in a number column, blank in a text one."""
    if None not in values:
        return values
    given = [v for v in values if v is not None]
    if given and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in given):
        return [float("nan") if v is None else float(v) for v in values]
    return ["" if v is None else str(v) for v in values]


def write_design_dxf(ctx: Context, path) -> dict:
    """design.dxf: contours as LWPOLYLINEs with elevation on major and minor layers; zones, buildings,
    hard areas, water and the boundary as closed polylines (zones labelled); path centre lines and
    edges; plants as one block per species with attributes, scaled to the canopy; entrances."""
    from shapely.geometry import LineString, Polygon

    from .io.dxf import DxfBlock, DxfDrawing, DxfLayerStyle, write_dxf

    c, names = ctx.config, ctx.config.output.dxf_layers
    g = _georef(ctx)
    drawing = DxfDrawing(header={"$PROJECTNAME": c.name})
    styles = {names.contours_major: (8, 35, "proposed ground, major contours"),
              names.contours_minor: (9, 18, "proposed ground, minor contours"),
              names.buildings: (7, 50, "building footprints"), names.hard: (8, 25, "hard areas (paving)"),
              names.paths: (1, 25, "fixed path centre lines"), names.routed_paths: (1, 25, "routed path centre lines"),
              names.path_edges: (8, 25, "path edges"),
              names.water: (5, 35, "water outlines"), names.trees: (3, 18, "trees (blocks per species)"),
              names.shrubs: (92, 18, "shrubs (blocks per species)"), names.entrances: (6, 35, "entrances")}
    grids = [("height", names.contours_major, names.contours_minor)]
    if "existing" in ctx.grids:
        styles[names.existing_major] = (252, 35, "existing ground, major contours")
        styles[names.existing_minor] = (253, 13, "existing ground, minor contours")
        grids.append(("existing", names.existing_major, names.existing_minor))
    if c.site.boundary is not None:
        styles[names.boundary] = (1, 70, "site boundary")
        drawing.polylines.append((names.boundary, _world_points(g, c.site.boundary), True, None))
    counts = {"contours": 0}
    for grid, major_layer, minor_layer in grids:
        for level, major, points in _contours(ctx, grid):
            closed = len(points) > 3 and np.allclose(points[0], points[-1])
            pts = _world_points(g, points[:-1] if closed else points)
            drawing.polylines.append((major_layer if major else minor_layer, pts, closed, level))
            counts["contours"] += 1
    for z in c.zones:
        layer = zone_layer(names.zones, z.function, z.group)
        styles.setdefault(layer, (3 if z.function == "ecological" else 30 if z.function == "leisure" else 4, 35,
                                  f"zones: {z.function}" + (f", {z.group}" if z.group else "")))
        drawing.polylines.append((layer, _world_points(g, z.polygon), True, None))
        label = Polygon(z.polygon).representative_point()
        drawing.labels.append((layer, _world_points(g, [(label.x, label.y)])[0], z.name, 1.0))
    for i, b in enumerate(c.buildings):
        layer = names.buildings if b.kind == "building" else names.hard
        drawing.polylines.append((layer, _world_points(g, b.polygon), True, None))
        if b.name:
            label = Polygon(b.polygon).representative_point()
            drawing.labels.append((layer, _world_points(g, [(label.x, label.y)])[0], b.name, 1.0))
    for r in _routes(ctx):
        line = LineString(r["points"])
        layer = names.paths if r["kind"] == "fixed" else names.routed_paths
        drawing.polylines.append((layer, _world_points(g, r["points"]), False, None))
        if r["kind"] == "fixed":
            drawing.labels.append((layer, _world_points(g, r["points"][:1])[0], r["name"], 0.8))
        for side in (0.5, -0.5):
            edge = line.offset_curve(side * r["width_m"])
            parts = getattr(edge, "geoms", [edge])
            for part in parts:
                if not part.is_empty and len(part.coords) >= 2:
                    drawing.polylines.append((names.path_edges, _world_points(g, np.asarray(part.coords)), False,
                                              None))
    for b in (ctx.objects.get("water") or {}).get("bodies", []):
        drawing.polylines.append((names.water, _world_points(g, b["polygon"]), True, float(b["level_m"])))
        label = Polygon(b["polygon"]).representative_point()
        drawing.labels.append((names.water, _world_points(g, [(label.x, label.y)])[0], b["name"], 1.0))
    from .site.rasterise import sample_bilinear

    for i, e in enumerate(c.entrances):
        point = _world_points(g, [e.point])[0]
        z = float(sample_bilinear(ctx.grids["height"], np.array([e.point[0]]), np.array([e.point[1]]),
                                  ctx.grid.cell_size_m)[0])
        drawing.points.append((names.entrances, (point[0], point[1], z)))
        drawing.labels.append((names.entrances, point, e.name or f"entrance_{i + 1}", 1.0))
    plants = _plants(ctx)
    species = sorted({p["species"] for p in plants})
    kinds = {p["species"]: p["kind"] for p in plants}
    for name in species:
        drawing.blocks.append(DxfBlock(name=_block_name(name), layer=names.trees,
                                       attributes=("SPECIES", "HEIGHT", "CANOPY"),
                                       colour=3 if kinds[name] == "arbor" else 92))
    xy = _world_points(g, [(p["x"], p["y"]) for p in plants]) if plants else []
    for p, (e, n) in zip(plants, xy):
        drawing.inserts.append((_block_name(p["species"]), names.trees if p["kind"] == "arbor" else names.shrubs,
                                (e, n, p["z"]), p["canopy_radius_m"],
                                {"SPECIES": p["species"], "HEIGHT": f"{p['height_m']:.2f}",
                                 "CANOPY": f"{p['canopy_radius_m']:.2f}"}))
    drawing.layers = [DxfLayerStyle(name, colour, weight, description)
                      for name, (colour, weight, description) in styles.items()]
    audit = write_dxf(path, drawing)
    return {"units": "metres ($INSUNITS = 6)", "layers": sorted(styles), "contours": counts["contours"],
            "blocks": len(species), "inserts": len(plants), **audit}


def _block_name(species: str) -> str:
    """A DXF block name for a species (letters, digits, _ and -)."""
    return "PLANT-" + "".join(ch if ch.isalnum() or ch in "_-" else "_" for ch in species).upper()
