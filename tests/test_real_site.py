"""Real sites: existing ground and plans in from survey, GIS and CAD files; GeoTIFF, GeoPackage,
GeoJSON and DXF out, placed in the world (docs/real-sites.md).

Every output is read back with the libraries GIS and CAD tools are built on: rasterio (GDAL) for
the GeoTIFF, pyogrio (GDAL/OGR) for the GeoPackage and GeoJSON, ezdxf for the DXF. The inputs are
built here in their real formats (tests/real_site.py).
"""

from __future__ import annotations

import csv
import json
import textwrap
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from fractscape.cli import main
from fractscape.errors import ConfigError
from fractscape.project import load_project
from fractscape.site.frame import SiteGrid
from fractscape.site.georef import Georef
from fractscape.site.layout import site_layout
from tests import real_site
from tests.conftest import ROOT

E0, N0 = real_site.ORIGIN


@pytest.fixture(scope="module")
def site_files(tmp_path_factory):
    """The real site's inputs in every format, in a fresh folder."""
    folder = tmp_path_factory.mktemp("real_site_inputs")
    real_site.write_all(folder)
    return folder


def project_text(ground: str | None = "survey.csv", plan: str | None = "plan.gpkg", *, cell: float = 0.5,
                 extra_site: str = "", rest: str = "") -> str:
    """The real site's project: its grid and georeference, the given ground and plan files."""
    site = [f"width_m: {real_site.WIDTH_M}", f"depth_m: {real_site.DEPTH_M}", f"cell_size_m: {cell}",
            f"crs: '{real_site.CRS}'", f"origin_m: [{E0}, {N0}]"]
    if ground:
        site.append(f"ground: {{file: {ground}}}")
    if plan:
        site.append(f"plan: {{file: {plan}}}")
    site += [line for line in extra_site.splitlines() if line.strip()]
    body = "\n".join("  " + line for line in site)
    return (f"name: real site test\nseed: 3\nsite:\n{body}\n"
            "terrain: {method: layered, h_min_m: 0.0, h_max_m: 2.0, elevation_coefficient: 0.6, "
            "layers: [{method: perlin, scale: meso}]}\n" + textwrap.dedent(rest))


def load(folder: Path, text: str, name: str = "p.yaml"):
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return load_project(path)


def generate(folder: Path, text: str, *extra: str):
    (folder / "p.yaml").write_text(text, encoding="utf-8")
    out = folder / "out"
    result = CliRunner().invoke(main, ["generate", str(folder / "p.yaml"), "-o", str(out), "-q", *extra])
    return result, out


# --- the shipped example, read as GIS and CAD tools read it --------------------------------------


@pytest.fixture(scope="module")
def shipped(shipped_runs):
    out, result = shipped_runs["real_site"]
    assert result.exit_code == 0, result.output
    return out, json.loads((out / "report.json").read_text())


def test_shipped_example_writes_the_gis_and_cad_files(shipped):
    out, report = shipped
    for name in ("terrain.tif", "design.gpkg", "design.geojson", "design.dxf"):
        assert (out / name).is_file(), name
    assert report["grid"]["crs"] == "EPSG:25832" and report["grid"]["vertical_crs"] == "EPSG:7837"
    inputs = {i["role"]: i for i in report["project"]["inputs"]}
    import hashlib

    for role, name in (("ground", "survey.csv"), ("plan", "plan.gpkg")):
        assert inputs[role]["sha256"] == hashlib.sha256((ROOT / "configs" / "real_site" / name).read_bytes()).hexdigest()
    assert report["metrics"]["design"]["passed"]


def test_geotiff_is_north_up_area_pixels_in_the_compound_crs(shipped):
    import OpenEXR
    import rasterio

    out, _ = shipped
    with rasterio.open(out / "terrain.tif") as ds:
        assert ds.count == 3 and ds.dtypes == ("float32",) * 3
        assert ds.descriptions[0].startswith("proposed ground") and ds.descriptions[1].startswith("existing")
        # pixel-is-area: the origin is the grid's outer north-west corner, half a cell beyond the first centre
        assert tuple(ds.transform)[:6] == (0.5, 0.0, E0, 0.0, -0.5, N0 + real_site.DEPTH_M)
        assert ds.tags()["AREA_OR_POINT"] == "Area"
        assert ds.crs.to_wkt().startswith("COMPD_CS") and "25832" in ds.crs.to_wkt() and "7837" in ds.crs.to_wkt()
        assert np.isnan(ds.nodata)
        assert ds.block_shapes[0] == (256, 256)
        structure = ds.tags(ns="IMAGE_STRUCTURE")
        assert structure["COMPRESSION"] == "DEFLATE" and structure["PREDICTOR"] == "3"
        row, col = 37, 151
        x, y = SiteGrid(160, 220, 0.5).cell_centre(row, col)
        sampled = next(ds.sample([(E0 + x, N0 + y)], indexes=[1, 2, 3]))
        bands = ds.read()
    with OpenEXR.File(str(out / "terrain.exr")) as f:
        height = f.channels()["height"].pixels
        existing = f.channels()["existing"].pixels
    # a known cell, sampled at its world coordinate, holds the EXR's value: heights are never offset
    assert sampled[0] == height[row, col] and sampled[1] == existing[row, col]
    assert np.allclose(bands[2], bands[0].astype(np.float64) - bands[1], atol=1e-4)


def test_outside_the_boundary_the_ground_is_the_existing_ground(shipped):
    import OpenEXR
    from shapely import contains_xy
    from shapely.geometry import Polygon

    out, report = shipped
    with OpenEXR.File(str(out / "terrain.exr")) as f:
        height = f.channels()["height"].pixels.astype(np.float64)
        existing = f.channels()["existing"].pixels.astype(np.float64)
    grid = SiteGrid(160, 220, 0.5)
    rows, cols = np.mgrid[0:160, 0:220]
    x, y = grid.cell_centre(rows, cols)
    boundary = Polygon(real_site.BOUNDARY)
    inside = contains_xy(boundary, x, y)
    assert np.array_equal(height[~inside], existing[~inside])
    offset = height - existing
    assert np.abs(offset[inside]).max() > 0.1                     # the design is there
    # the tie-in: never steeper than 1:3 from the boundary
    from shapely import distance, points

    d = distance(boundary.exterior, points(x[inside], y[inside]))
    assert np.all(np.abs(offset[inside]) <= 0.3333 * d + 1e-6)
    assert report["metrics"]["terrain"]["ground"]["tie_in_grade"] == pytest.approx(0.3333)


def test_geopackage_layers_crs_counts_and_attributes(shipped):
    import pyogrio

    out, _ = shipped
    layers = dict(pyogrio.list_layers(out / "design.gpkg"))
    assert set(layers) == {"contours_proposed", "contours_existing", "zones", "paths", "buildings", "water",
                           "plants", "entrances", "boundary"}
    for name in layers:
        info = pyogrio.read_info(out / "design.gpkg", layer=name)
        assert "25832" in info["crs"] and "7837" in info["crs"], name
    zones = pyogrio.raw.read(out / "design.gpkg", layer="zones")
    fields = dict(zip(zones[0]["fields"], zones[3]))
    assert sorted(fields["name"]) == ["meadow", "play_lawn", "square"]
    assert set(fields["passed"]) == {"pass"} and all(a > 100 for a in fields["area_m2"])
    contours = pyogrio.raw.read(out / "design.gpkg", layer="contours_proposed")
    levels = dict(zip(contours[0]["fields"], contours[3]))
    assert np.allclose(np.asarray(levels["elevation_m"]) / 0.25, np.round(np.asarray(levels["elevation_m"]) / 0.25))
    major = np.asarray(levels["major"]) == 1
    assert major.any() and np.allclose(np.asarray(levels["elevation_m"])[major] % 1.25, 0.0, atol=1e-6)
    plants = pyogrio.raw.read(out / "design.gpkg", layer="plants")
    with open(out / "plants.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(plants[3][0]) == len(rows) > 50


def test_the_outputs_of_one_run_agree_in_the_world(shipped):
    """A plant's GeoPackage point is its glTF position plus the offset; plants.csv's world columns
    and the GeoJSON's longitude/latitude say the same."""
    import pyogrio
    import shapely
    from pyproj import Transformer

    from fractscape.io.glb import read_glb

    out, report = shipped
    meta, _, geometry, fields = pyogrio.raw.read(out / "design.gpkg", layer="plants", columns=["id"])
    points = shapely.get_coordinates(shapely.from_wkb(geometry))
    ids = np.asarray(fields[0])
    _, gltf = read_glb(out / "vegetation.glb")
    nodes = {n["name"]: n for n in gltf["nodes"] if n.get("name", "").startswith("plant_")}
    extras = gltf["scenes"][0]["extras"]
    assert extras["origin_m"] == [E0, N0] and extras["crs"] == "EPSG:25832"      # glTF stays local
    for k in (0, len(ids) // 2, len(ids) - 1):
        x, up, z = nodes[f"plant_{ids[k]:05d}"]["matrix"][12:15]        # the node's translation
        assert tuple(points[k]) == pytest.approx((E0 + x, N0 - z), abs=1e-3)
    assert report["grid"]["origin_m"] == [E0, N0]
    with open(out / "plants.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for row in rows[:20]:
        assert float(row["easting_m"]) == pytest.approx(E0 + float(row["x_m"]), abs=1e-3)
        assert float(row["northing_m"]) == pytest.approx(N0 + float(row["y_m"]), abs=1e-3)
    geo = json.loads((out / "design.geojson").read_text())
    assert "crs" not in geo                                 # RFC 7946: WGS 84 longitude/latitude only
    plants = [f for f in geo["features"] if f["properties"]["layer"] == "plants"]
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:25832", always_xy=True)
    lon, lat = plants[0]["geometry"]["coordinates"]
    assert 5.0 < lon < 15.0 and 45.0 < lat < 55.0
    e, n = to_utm.transform(lon, lat)
    first = list(ids).index(int(plants[0]["properties"]["id"]))
    assert (e, n) == pytest.approx(tuple(points[first]), abs=0.05)


def test_dxf_audits_clean_in_metres_with_a_block_per_species(shipped):
    import ezdxf

    out, _ = shipped
    doc = ezdxf.readfile(str(out / "design.dxf"))
    auditor = doc.audit()
    assert not auditor.has_errors and len(auditor.fixes) == 0
    assert doc.header["$INSUNITS"] == 6
    msp = doc.modelspace()
    major = [e for e in msp.query("LWPOLYLINE") if e.dxf.layer == "C-TOPO-MAJR"]
    minor = [e for e in msp.query("LWPOLYLINE") if e.dxf.layer == "C-TOPO-MINR"]
    assert major and minor and msp.query("LWPOLYLINE[layer=='V-TOPO-MINR']")
    assert all(abs(e.dxf.elevation / 1.25 - round(e.dxf.elevation / 1.25)) < 1e-6 for e in major)
    inserts = list(msp.query("INSERT"))
    with open(out / "plants.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(inserts) == len(rows)
    species = {r["species"] for r in rows}
    assert {i.dxf.name for i in inserts} == {"PLANT-" + s.upper() for s in species}
    first = inserts[0]
    tags = {a.dxf.tag: a.dxf.text for a in first.attribs}
    assert set(tags) == {"SPECIES", "HEIGHT", "CANOPY"}
    assert first.dxf.xscale == pytest.approx(float(tags["CANOPY"]), abs=0.006)
    assert 512300 < first.dxf.insert.x < 512410 and 5403200 < first.dxf.insert.y < 5403280
    zones = [e for e in msp.query("LWPOLYLINE") if e.dxf.layer.startswith("L-ZONE-")]
    assert len(zones) == 3 and all(e.closed for e in zones)
    assert {e.dxf.layer for e in zones} == {"L-ZONE-ECOL", "L-ZONE-LEIS-CHLD", "L-ZONE-SOCL"}


# --- inputs: the same ground and plan from every format ------------------------------------------


def _plan_grids(project):
    c = project.config
    grid = SiteGrid.from_site(c.site)
    layout = site_layout(c, grid)
    from fractscape.design.network import polyline_cells

    paths = [polyline_cells(grid, p.points, p.width_m or 2.0) for p in c.paths]
    # by name: a CAD plan lists its zones layer by layer, not in the YAML's order
    zones = {z.name: (layout.zone_id == i + 1) for i, z in enumerate(c.zones)}
    return {"zones": zones, "buildings": layout.buildings,
            "hard": layout.hard, "entrances": sorted((e.name, e.point) for e in c.entrances),
            "paths": paths,
            "inside": None if project.site_inputs.distance_m is None else project.site_inputs.distance_m > 0,
            "water": [(b.name, b.outline) for b in c.water.bodies]}


def _yaml_plan() -> str:
    def pts(p):
        return "[" + ", ".join(f"[{x}, {y}]" for x, y in p) + "]"

    lines = ["zones:"] + [f"  - {{name: {z['name']}, function: {z['function']}, polygon: {pts(z['polygon'])}"
                          + (f", group: {z['group']}" if z["group"] else "") + "}" for z in real_site.ZONES]
    lines += ["buildings:"] + [f"  - {{name: {b['name']}, kind: {b['kind']}, height_m: {b['height_m']}, "
                               f"polygon: {pts(b['polygon'])}}}" for b in real_site.BUILDINGS]
    lines += ["entrances:"] + [f"  - {{name: {e['name']}, point: [{e['point'][0]}, {e['point'][1]}]}}"
                               for e in real_site.ENTRANCES]
    lines += ["paths:"] + [f"  - {{name: {p['name']}, width_m: {p['width_m']}, points: {pts(p['points'])}}}"
                           for p in real_site.PATHS]
    lines += ["water:", "  bodies:"] + [f"    - {{name: {w['name']}, outline: {pts(w['outline'])}}}"
                                        for w in real_site.WATER]
    return "\n".join(lines) + "\n"


def _assert_same_plan(a, b):
    for key in ("buildings", "hard", "inside"):
        assert np.array_equal(a[key], b[key]), key
    assert sorted(a["zones"]) == sorted(b["zones"])
    assert all(np.array_equal(a["zones"][name], b["zones"][name]) for name in a["zones"])
    assert [(n, tuple(map(float, p))) for n, p in a["entrances"]] == \
        [(n, tuple(map(float, p))) for n, p in b["entrances"]]
    assert len(a["paths"]) == len(b["paths"]) and all(np.array_equal(p, q) for p, q in zip(a["paths"], b["paths"]))


def test_geopackage_dxf_and_yaml_plans_give_the_same_grids(site_files):
    boundary = "boundary: [" + ", ".join(f"[{x}, {y}]" for x, y in real_site.BOUNDARY) + "]"
    yaml_plan = _plan_grids(load(site_files, project_text(plan=None, extra_site=boundary, rest=_yaml_plan())))
    gpkg = _plan_grids(load(site_files, project_text(plan="plan.gpkg")))
    dxf = _plan_grids(load(site_files, project_text(plan="plan.dxf")))
    _assert_same_plan(yaml_plan, gpkg)
    _assert_same_plan(yaml_plan, dxf)
    assert gpkg["water"] == dxf["water"] == yaml_plan["water"]


def test_design_files_read_back_as_a_plan_give_the_same_grids(shipped, site_files, tmp_path):
    """Round trip: design.gpkg and design.dxf, read back as a project's plan, give the plan's grids
    (routed paths are the design's, not read back; the water comes back as its designed shoreline)."""
    out, _ = shipped
    original = _plan_grids(load(site_files, project_text(plan="plan.gpkg")))
    for name in ("design.gpkg", "design.dxf"):
        (tmp_path / name).write_bytes((out / name).read_bytes())
        (tmp_path / "survey.csv").write_bytes((site_files / "survey.csv").read_bytes())
        back = _plan_grids(load(tmp_path, project_text(plan=name)))
        _assert_same_plan(original, back)
        assert [n for n, _ in back["water"]] == ["pond"]


def test_a_geojson_plan_in_longitude_latitude_is_transformed(site_files, tmp_path):
    """A zones layer from a web map (RFC 7946 GeoJSON, WGS 84) on a site in UTM: refused unless
    reproject, then the same zones as the GeoPackage's."""
    import pyogrio
    import shapely
    from pyproj import Transformer
    from shapely.geometry import Polygon

    to_wgs84 = Transformer.from_crs(real_site.CRS, "EPSG:4326", always_xy=True)
    polygons = [shapely.transform(Polygon(real_site.world(z["polygon"])),
                                  lambda xy: np.column_stack(to_wgs84.transform(xy[:, 0], xy[:, 1])))
                for z in real_site.ZONES]
    pyogrio.raw.write(tmp_path / "zones.geojson", np.array([shapely.to_wkb(p) for p in polygons], dtype=object),
                      [np.array([z[k] or "" for z in real_site.ZONES], dtype=object) for k in ("name", "function", "group")],
                      ["name", "function", "group"], layer="zones", driver="GeoJSON", crs="EPSG:4326",
                      geometry_type="Polygon", layer_options={"RFC7946": "YES"})
    (tmp_path / "survey.csv").write_bytes((site_files / "survey.csv").read_bytes())
    text = project_text(plan="zones.geojson", rest="entrances: [{name: gate, point: [39, 0]}]\n")
    with pytest.raises(ConfigError, match=r"zones.geojson \(layer 'zones'\): site.plan: is in WGS 84"):
        load(tmp_path, text)
    web = _plan_grids(load(tmp_path, text.replace("plan: {file: zones.geojson}",
                                                  "plan: {file: zones.geojson, reproject: true}")))
    gpkg = _plan_grids(load(site_files, project_text(plan="plan.gpkg")))
    for name in gpkg["zones"]:                    # RFC 7946's 7 decimals: about a centimetre
        assert (web["zones"][name] != gpkg["zones"][name]).sum() <= 0.002 * gpkg["zones"][name].sum(), name


def test_raster_and_survey_give_the_same_existing_ground(site_files):
    from_raster = load(site_files, project_text(ground="ground.tif", plan=None)).site_inputs.existing
    from_survey = load(site_files, project_text(ground="survey.csv", plan=None)).site_inputs.existing
    grid = SiteGrid(160, 220, 0.5)
    x, y = grid.cell_centre(*np.mgrid[0:160, 0:220])
    truth = real_site.existing_height(x, y)
    assert np.abs(from_raster - truth).max() < 0.01       # bilinear on a 1 m DEM of a smooth surface
    assert np.abs(from_survey - truth).max() < 0.05       # a linear TIN on 4 m shots
    assert np.abs(from_survey - from_raster).max() < 0.05


def test_las_ground_class_only(site_files, tmp_path):
    import laspy

    with open(site_files / "survey.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    x = np.array([float(r["x"]) for r in rows])
    y = np.array([float(r["y"]) for r in rows])
    z = np.array([float(r["z"]) for r in rows])
    # a canopy return above every second shot: class 5 (high vegetation), 8 m up
    header = laspy.LasHeader(point_format=3, version="1.2")
    header.scales = np.array([0.001, 0.001, 0.001])
    header.offsets = np.array([E0, N0, 200.0])
    las = laspy.LasData(header)
    las.x = np.concatenate([x, x[::2]])
    las.y = np.concatenate([y, y[::2] + 0.3])
    las.z = np.concatenate([z, z[::2] + 8.0])
    las.classification = np.concatenate([np.full(len(x), 2), np.full(len(x[::2]), 5)]).astype(np.uint8)
    las.write(tmp_path / "survey.las")
    from_las = load(tmp_path, project_text(ground="survey.las", plan=None))
    from_csv = load(site_files, project_text(ground="survey.csv", plan=None))
    assert np.abs(from_las.site_inputs.existing - from_csv.site_inputs.existing).max() < 0.002
    assert from_las.site_inputs.ground["points"] == len(x)


def test_breaklines_keep_a_wall_sharp(tmp_path):
    """A 1 m retaining wall at y = 40: survey shots 4 m apart smear it over a triangle; with the wall's
    toe and top as breaklines (pythoncdt's constrained triangulation) it stays sharp."""
    import pyogrio
    import shapely
    from shapely.geometry import LineString

    def wall(y):
        return np.where(y < 40.0, 230.0, 231.0)

    gx, gy = np.meshgrid(np.arange(-2.0, 112.0, 4.0), np.arange(-2.0, 84.0, 4.0) + 1.0)
    lines = ["x,y,z"] + [f"{a},{b},{wall(b)}" for a, b in zip(gx.ravel(), gy.ravel())]
    (tmp_path / "survey.csv").write_text("\n".join(lines) + "\n")
    toe = LineString([(x, 39.95, 230.0) for x in np.arange(-2.0, 113.0, 8.0)])
    top = LineString([(x, 40.05, 231.0) for x in np.arange(-2.0, 113.0, 8.0)])
    pyogrio.raw.write(tmp_path / "wall.gpkg", np.array([shapely.to_wkb(toe), shapely.to_wkb(top)], dtype=object),
                      [np.array(["toe", "top"], dtype=object)], ["name"], layer="breaklines", driver="GPKG",
                      geometry_type="LineString Z", crs="EPSG:25832")
    text = textwrap.dedent("""\
        name: wall
        site: {width_m: 110, depth_m: 80, cell_size_m: 0.5, ground: {file: survey.csv%s}}
        """)
    plain = load(tmp_path, text % "").site_inputs.existing
    sharp = load(tmp_path, text % ", breaklines: wall.gpkg").site_inputs.existing
    grid = SiteGrid(160, 220, 0.5)
    _, y = grid.cell_centre(*np.mgrid[0:160, 0:220])
    away = np.abs(y - 40.0) > 0.5
    truth = wall(y)
    assert np.abs(sharp - truth)[away].max() < 1e-6
    assert np.abs(plain - truth)[away].max() > 0.3


def test_dxf_in_millimetres_or_stated_units(site_files, tmp_path):
    reference = _plan_grids(load(site_files, project_text(plan="plan.dxf")))
    real_site.write_plan_dxf(tmp_path / "plan_mm.dxf", units=4, scale=1000.0)
    (tmp_path / "survey.csv").write_bytes((site_files / "survey.csv").read_bytes())
    _assert_same_plan(reference, _plan_grids(load(tmp_path, project_text(plan="plan_mm.dxf"))))
    real_site.write_plan_dxf(tmp_path / "plan_none.dxf", units=0)
    with pytest.raises(ConfigError, match=r"plan_none.dxf: site.plan.file: the drawing has no units"):
        load(tmp_path, project_text(plan="plan_none.dxf"))
    stated = project_text(plan="plan_none.dxf").replace("plan: {file: plan_none.dxf}",
                                                        "plan: {file: plan_none.dxf, units: m}")
    _assert_same_plan(reference, _plan_grids(load(tmp_path, stated)))


# --- georeference --------------------------------------------------------------------------------


def test_rotated_site_writes_north_up_tiff_and_rotated_vectors(tmp_path):
    """A site laid along a street at 30°: GIS outputs in world coordinates, the GeoTIFF resampled to
    north-up, its values at a cell centre's world position the cell's height."""
    import OpenEXR
    import pyogrio
    import rasterio
    import shapely

    text = textwrap.dedent("""\
        name: rotated
        seed: 2
        site: {width_m: 40, depth_m: 24, cell_size_m: 1.0, crs: 'EPSG:25832', origin_m: [512300, 5403200],
               rotation_deg: 30, boundary: [[4, 4], [36, 4], [36, 20], [4, 20]]}
        terrain: {method: layered, h_min_m: 0, h_max_m: 2, layers: [{method: perlin, wavelength_m: 20}]}
        entrances: [{name: gate, point: [20, 4]}]
        zones: [{name: lawn, function: leisure, polygon: [[8, 8], [30, 8], [30, 17], [8, 17]]}]
        vegetation: {coverage: 0.2}
        output: {mesh: false, preview: false, maps: false}
        """)
    result, out = generate(tmp_path, text)
    assert result.exit_code == 0, result.output
    g = Georef(origin_m=(512300.0, 5403200.0), crs="EPSG:25832", rotation_deg=30.0)
    with rasterio.open(out / "terrain.tif") as ds:
        a, b, _, d, e, _ = tuple(ds.transform)[:6]
        assert b == 0.0 and d == 0.0 and a == 1.0 and e == -1.0          # north-up
        with OpenEXR.File(str(out / "terrain.exr")) as f:
            height = f.channels()["height"].pixels
        grid = SiteGrid(24, 40, 1.0)
        for row, col in ((12, 20), (5, 9), (18, 31)):
            x, y = grid.cell_centre(row, col)
            east, north = g.to_world(x, y)
            value = next(ds.sample([(float(east), float(north))]))[0]
            assert value == pytest.approx(float(height[row, col]), abs=0.05)
    _, _, geometry, _ = pyogrio.raw.read(out / "design.gpkg", layer="entrances")
    point = shapely.get_coordinates(shapely.from_wkb(geometry))[0]
    assert tuple(point) == pytest.approx(tuple(map(float, g.to_world(20.0, 4.0))), abs=1e-6)


def test_without_a_crs_gis_files_carry_a_local_engineering_crs(tmp_path):
    import pyogrio
    import rasterio

    text = textwrap.dedent("""\
        name: local
        site: {width_m: 30, depth_m: 20, cell_size_m: 1.0, origin_m: [1000, 2000],
               boundary: [[3, 3], [27, 3], [27, 17], [3, 17]]}
        terrain: {n_max: 40}
        vegetation: {enabled: false}
        output: {mesh: false, preview: false, maps: false, cog: true}
        """)
    result, out = generate(tmp_path, text)
    assert result.exit_code == 0, result.output
    with rasterio.open(out / "terrain.tif") as ds:
        assert ds.tags(ns="IMAGE_STRUCTURE").get("LAYOUT") == "COG"         # GDAL's COG driver
        assert ds.crs is not None and "LOCAL_CS" in ds.crs.to_wkt()
        assert tuple(ds.transform)[:6] == (1.0, 0.0, 1000.0, 0.0, -1.0, 2020.0)
    assert "LOCAL_CS" in pyogrio.read_info(out / "design.gpkg", layer="contours")["crs"]
    assert not (out / "design.geojson").exists()           # no CRS: no longitude/latitude
    result, _ = generate(tmp_path, text.replace("output: {", "output: {geojson: true, "))
    assert result.exit_code == 2 and "output.geojson: needs site.crs" in result.output


def test_a_site_without_a_real_place_writes_no_gis_files(tmp_path):
    result, out = generate(tmp_path, "name: plain\nsite: {width_m: 20, depth_m: 15, cell_size_m: 1.0}\n"
                                     "terrain: {n_max: 40}\nvegetation: {enabled: false}\n")
    assert result.exit_code == 0, result.output
    assert not any((out / n).exists() for n in ("terrain.tif", "design.gpkg", "design.dxf", "design.geojson"))


# --- bad input: one line naming the file, exit 2, nothing written --------------------------------


def _bad(site_files, tmp_path, text, expected):
    for name in ("survey.csv", "ground.tif", "plan.gpkg", "plan.dxf"):
        target = tmp_path / name
        if not target.exists():
            target.write_bytes((site_files / name).read_bytes())
    result, out = generate(tmp_path, text)
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert any(expected in line for line in lines), result.output
    assert "Traceback" not in result.output
    assert not out.exists()
    return lines


@pytest.mark.parametrize("case, expected", [
    ("missing ground", "missing.tif: site.ground.file: no such file"),
    ("missing plan", "site.plan.file: "),
    ("not a raster", "GDAL cannot read it as a raster"),
    ("crs mismatch", "set site.ground.reproject: true"),
    ("beyond the raster", "the site's grid extends beyond the raster"),
    ("nodata", "the raster has nodata under"),
    ("not projected", "site.crs: EPSG:4326 (WGS 84) is not a projected CRS"),
    ("vertical without crs", "site.vertical_crs: needs site.crs"),
    ("sparse survey", "the survey is too sparse for the 0.5 m grid"),
    ("beyond the hull", "beyond the survey points' hull"),
    ("name twice", "is already the name of zones[0]"),
])
def test_bad_real_site_input(site_files, tmp_path, case, expected):
    text = project_text()
    if case == "missing ground":
        text = project_text(ground="missing.tif")
    elif case == "missing plan":
        text = project_text(plan="nowhere.gpkg")
        expected = "nowhere.gpkg: no such file"
    elif case == "not a raster":
        (tmp_path / "bad.tif").write_text("not a GeoTIFF")
        text = project_text(ground="bad.tif")
    elif case == "crs mismatch":
        real_site.write_ground_tif(tmp_path / "other.tif", crs="EPSG:25833")
        text = project_text(ground="other.tif")
    elif case == "beyond the raster":
        text = project_text(ground="ground.tif").replace("origin_m: [512300.0,", "origin_m: [512390.0,")
        text = text.replace("plan: {file: plan.gpkg}", "")
    elif case == "nodata":
        real_site.write_ground_tif(tmp_path / "holes.tif", nodata_box=(40, 40, 60, 50))
        text = project_text(ground="holes.tif")
    elif case == "not projected":
        text = project_text().replace("crs: 'EPSG:25832'", "crs: 'EPSG:4326'")
    elif case == "vertical without crs":
        text = project_text(plan=None).replace("crs: 'EPSG:25832'", "vertical_crs: 'EPSG:7837'")
    elif case == "sparse survey":
        real_site.write_survey_csv(tmp_path / "sparse.csv", skip_box=(30, 20, 80, 60))
        text = project_text(ground="sparse.csv")
    elif case == "beyond the hull":
        real_site.write_survey_csv(tmp_path / "small.csv")
        text = project_text(ground="small.csv").replace("width_m: 110.0", "width_m: 130.0")
        text = text.replace("plan: {file: plan.gpkg}", "")
    elif case == "name twice":
        text = project_text(rest="zones:\n  - {name: meadow, function: social, polygon: [[86, 50], [96, 50], "
                                 "[96, 58], [86, 58]]}\n")
        expected = "plan.gpkg (layer 'zones', feature 1): zones[1].name: 'meadow' is already the name of zones[0]"
    lines = _bad(site_files, tmp_path, text, expected)
    if case in ("sparse survey",):
        assert any("around site (" in line and "world (" in line for line in lines)


def test_plan_problems_name_the_file_layer_and_feature(site_files, tmp_path):
    # a zone drawn as a bow tie (self-intersecting) in the GeoPackage
    bowtie = [dict(real_site.ZONES[0], polygon=[(14, 14), (44, 36), (44, 13), (14, 36)])] + real_site.ZONES[1:]
    real_site.write_plan_gpkg(tmp_path / "bowtie.gpkg", zones=bowtie)
    lines = _bad(site_files, tmp_path, project_text(plan="bowtie.gpkg"),
                 "bowtie.gpkg (layer 'zones', feature 1): zones[0].polygon:")
    assert any("cross" in line for line in lines)
    # an outline left open in CAD
    real_site.write_plan_dxf(tmp_path / "open.dxf", open_zone=True)
    _bad(site_files, tmp_path, project_text(plan="open.dxf"),
         "(layer 'L-ZONE-ECOL', entity #")
    result, _ = generate(tmp_path, project_text(plan="open.dxf"))
    assert "is an open polyline; outlines must be closed" in result.output


def test_reproject_accepts_a_raster_in_another_crs(site_files, tmp_path):
    """ground.tif in EPSG:25832 read by a site in EPSG:3044 (ETRS89 / UTM 32N, N-E axis order, the
    same projection): the heights agree."""
    text = project_text(ground="ground.tif", plan=None)
    base = load(site_files, text).site_inputs.existing
    moved = text.replace("crs: 'EPSG:25832'", "crs: 'EPSG:3044'")
    with pytest.raises(ConfigError, match="set site.ground.reproject: true"):
        load(site_files, moved)
    again = load(site_files, moved.replace("ground: {file: ground.tif}", "ground: {file: ground.tif, reproject: true}"))
    assert np.abs(again.site_inputs.existing - base).max() < 1e-6


def test_dxf_bytes_do_not_depend_on_python_string_hashing(tmp_path):
    """ezdxf adds CLASS entries from a set of the entity types in use, whose order follows
    PYTHONHASHSEED; write_dxf fixes it, with ezdxf's fixed dates and GUIDs. (Of seeds 1–6 only 4
    changed the order when the review took the fix out.)"""
    import os
    import subprocess
    import sys

    script = ("import sys\nfrom fractscape.io.dxf import DxfBlock, DxfDrawing, DxfLayerStyle, write_dxf\n"
              "write_dxf(sys.argv[1], DxfDrawing(layers=[DxfLayerStyle('L-ZONE-LEIS')], "
              "polylines=[('L-ZONE-LEIS', [(0, 0), (4, 0), (4, 3)], True, None)], "
              "blocks=[DxfBlock('PLANT-OAK', 'L-PLNT-TREE', ('SPECIES',))], "
              "inserts=[('PLANT-OAK', 'L-PLNT-TREE', (1.0, 1.0, 0.0), 2.0, {'SPECIES': 'oak'})]))\n")
    digests = set()
    for seed in ("1", "2", "3", "4", "5", "6"):         # seed 4 alone reorders them without the fix
        path = tmp_path / f"h{seed}.dxf"
        subprocess.run([sys.executable, "-c", script, str(path)], check=True, timeout=120,
                       env=dict(os.environ, PYTHONHASHSEED=seed))
        digests.add(path.read_bytes())
    assert len(digests) == 1


def test_a_shoreline_beyond_the_boundary_is_refused(tmp_path):
    """The shoreline wanders up to about twice its roughness beyond its outline (docs/water.md): drawn
    against the boundary it would carve ground that must stay the existing one."""
    text = textwrap.dedent("""\
        name: pond at the edge
        site: {width_m: 40, depth_m: 30, cell_size_m: 0.5, boundary: [[5, 5], [35, 5], [35, 25], [5, 25]]}
        terrain: {n_max: 40}
        vegetation: {enabled: false}
        water: {bodies: [{name: pond, outline: [[5.5, 6], [14, 6], [14, 12], [5.5, 12]]}]}
        output: {mesh: false, preview: false, maps: false}
        """)
    result, out = generate(tmp_path, text)
    assert result.exit_code == 2, result.output
    assert "water.bodies[0]: pond: its shoreline reaches beyond the site boundary" in result.output
    assert not out.exists()
    result, out = generate(tmp_path, text.replace("[[5.5, 6], [14, 6], [14, 12], [5.5, 12]]",
                                                  "[[12, 10], [20, 10], [20, 16], [12, 16]]"))
    assert result.exit_code == 0, result.output


def test_more_bad_real_site_input_is_one_line(site_files, tmp_path):
    """Found in review: each of these once ended in an internal error."""
    import ezdxf
    import pyogrio
    import shapely
    from shapely.geometry import LineString

    # a 2D DXF polyline given as breaklines has no heights: refused, not read at z = 0
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    doc.modelspace().add_lwpolyline([(E0 + 10, N0 + 10), (E0 + 90, N0 + 60)])
    doc.saveas(tmp_path / "flat.dxf")
    text = project_text(plan=None).replace("ground: {file: survey.csv}",
                                          "ground: {file: survey.csv, breaklines: flat.dxf}")
    _bad(site_files, tmp_path, text, "flat.dxf: site.ground.breaklines: holds no 3D lines")
    # breaklines beside a raster
    text = project_text(ground="ground.tif", plan=None).replace("ground: {file: ground.tif}",
                                                                "ground: {file: ground.tif, breaklines: none.gpkg}")
    _bad(site_files, tmp_path, text, "breaklines apply to survey points (a TIN), not to a raster")
    # survey shots on one line, or one shot three times
    (tmp_path / "line.csv").write_text("x,y,z\n0,0,1\n50,50,2\n100,100,3\n")
    _bad(site_files, tmp_path, project_text(ground="line.csv", plan=None), "3 distinct point(s) on one line")
    (tmp_path / "same.csv").write_text("x,y,z\n5,5,1\n5,5,1\n5,5,1\n")
    _bad(site_files, tmp_path, project_text(ground="same.csv", plan=None), "holds 1 distinct point(s)")
    # a boundary that holds no cell centre
    tiny = "boundary: [[10.1, 10.1], [10.3, 10.1], [10.2, 10.3]]"
    _bad(site_files, tmp_path, project_text(plan=None, extra_site=tiny), "site.boundary: holds no cell centre")
    # units that are no unit, and a rule whose attribute name is a list
    text = project_text(plan="plan.dxf").replace("plan: {file: plan.dxf}", "plan: {file: plan.dxf, units: parsec}")
    _bad(site_files, tmp_path, text, "site.plan.units")
    text = project_text(plan="plan.gpkg").replace("plan: {file: plan.gpkg}",
                                                  "plan: {file: plan.gpkg, zones: [{layer: zones, name_field: [a]}]}")
    _bad(site_files, tmp_path, text, "site.plan.zones[0].name_field")
    # a GeoJSON ring of three points, and a plan that holds none of the layers it reads
    pyogrio.raw.write(tmp_path / "rings.geojson", np.array([shapely.to_wkb(LineString([(E0, N0), (E0 + 5, N0)]))],
                                                           dtype=object), [np.array(["x"], dtype=object)], ["name"],
                      layer="rings", driver="GeoJSON", crs=real_site.CRS, geometry_type="LineString")
    text = project_text(plan="rings.geojson").replace("plan: {file: rings.geojson}",
                                                      "plan: {file: rings.geojson, zones: [{layer: rings}]}")
    _bad(site_files, tmp_path, text, "(layer 'rings', feature 0): site.plan: is a LineString")
    _bad(site_files, tmp_path, project_text(plan="rings.geojson"), "site.plan: holds no feature the plan reads")
    # a zone of two points (a closed two-vertex polyline in CAD) once crashed the presets' rule
    _bad(site_files, tmp_path, project_text(plan="plan.gpkg", rest="zones: [{name: sliver, function: social, "
                                            "polygon: [[86, 50], [96, 58]]}]\n"),
         "zones[0].polygon: expected a list of at least 3 [x, y] points, got a list of 2")


def test_design_geojson_reads_back_by_its_layer_property(shipped, site_files, tmp_path):
    """design.geojson is one layer whose features say their GeoPackage layer: read back as a plan
    (in WGS 84, so with reproject) it gives the plan's zones."""
    out, _ = shipped
    (tmp_path / "design.geojson").write_bytes((out / "design.geojson").read_bytes())
    (tmp_path / "survey.csv").write_bytes((site_files / "survey.csv").read_bytes())
    text = project_text(plan="design.geojson").replace("plan: {file: design.geojson}",
                                                       "plan: {file: design.geojson, reproject: true}")
    back = _plan_grids(load(tmp_path, text))
    original = _plan_grids(load(site_files, project_text(plan="plan.gpkg")))
    assert sorted(back["zones"]) == sorted(original["zones"])
    for name in original["zones"]:                # 9 decimals of a degree: 0.1 mm
        assert np.array_equal(back["zones"][name], original["zones"][name])


def test_a_rotated_site_samples_the_raster_at_its_cells_world_positions(site_files):
    """The grid laid at 20° over ground.tif: each cell's existing ground is the DEM's at the cell
    centre's world position (the survey's surface is known in closed form)."""
    text = textwrap.dedent(f"""\
        name: rotated ground
        site: {{width_m: 40, depth_m: 30, cell_size_m: 1.0, crs: '{real_site.CRS}', origin_m: [{E0 + 30}, {N0 + 20}],
               rotation_deg: 20, ground: {{file: ground.tif}}}}
        """)
    existing = load(site_files, text).site_inputs.existing
    g = Georef(origin_m=(E0 + 30, N0 + 20), crs=real_site.CRS, rotation_deg=20.0)
    x, y = SiteGrid(30, 40, 1.0).cell_centre(*np.mgrid[0:30, 0:40])
    east, north = g.to_world(x, y)
    assert np.abs(existing - real_site.existing_height(east - E0, north - N0)).max() < 0.01
