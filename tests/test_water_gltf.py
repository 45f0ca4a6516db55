"""Water .glb: shoreline polygons triangulated at the water level, one mesh and material per body."""

import json
import subprocess

import numpy as np
import pytest
from shapely.geometry import Polygon

from fractscape.io.gltf import read_glb
from fractscape.io.water_gltf import water_mesh, write_water_glb
from tests.conftest import gltf_validator

LEVEL = 2.5
SQUARE = np.array([[0.0, 0.0], [40.0, 0.0], [40.0, 30.0], [0.0, 30.0]])
ISLAND = np.array([[10.0, 20.0], [18.0, 12.0], [25.0, 18.0], [16.0, 24.0]])   # has the vertex (10, 20)


def wiggly_star(n, centre=(60.0, 50.0), radius=30.0):
    """A star-shaped (so simple) outline of ``n`` vertices, counter-clockwise, with 7 arms and fine wiggles."""
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = radius * (1.0 + 0.3 * np.sin(7 * t) + 0.04 * np.sin(131 * t))
    return np.stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)], axis=1)


def ripple(x_m, y_m):
    return 0.05 * np.sin(x_m)


def body(name, mesh, colour=(0.02, 0.1, 0.12), transparency=0.7, extras=None):
    return {"name": name, "mesh": mesh, "colour_linear": colour, "transparency": transparency,
            "extras": extras if extras is not None else {}}


def validate(path):
    result = subprocess.run(gltf_validator() + [str(path)], capture_output=True, text=True, timeout=120)
    return json.loads(result.stdout)["issues"]


def messages(issues, severity):
    return [(m["code"], m.get("pointer"), m["message"]) for m in issues["messages"] if m["severity"] == severity]


def site_xy(mesh):
    """Site (x, y) of a glTF-frame mesh's vertices: x = X, y = −Z."""
    v = np.asarray(mesh.vertices)
    return np.stack([v[:, 0], -v[:, 2]], axis=1)


def upward(mesh):
    """Y component of each face's (b − a) × (c − a), glTF frame: > 0 where counter-clockwise seen from +Y."""
    v = np.asarray(mesh.vertices)[mesh.faces]
    return np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])[:, 1]


@pytest.fixture(scope="module")
def lakes(tmp_path_factory):
    """A lake with an island and a 2,400-vertex star-shaped pond, written once."""
    path = tmp_path_factory.mktemp("water") / "water.glb"
    bodies = [body("lake", water_mesh(SQUARE, LEVEL, holes=[ISLAND]), transparency=0.7,
                   extras={"kind": "lake", "level_m": LEVEL}),
              body("pond", water_mesh(wiggly_star(2400), 1.0), colour=(0.05, 0.2, 0.15), transparency=0.25,
                   extras={"kind": "pond"})]
    info = write_water_glb(path, bodies, extras={"seed": "9", "config_sha256": "cd" * 32})
    scene, header = read_glb(path)
    return path, bodies, info, scene, header


# --- the file --------------------------------------------------------------------------------

def test_two_bodies_pass_the_khronos_validator(lakes):
    issues = validate(lakes[0])
    assert issues["numErrors"] == 0, messages(issues, 0)
    assert issues["numWarnings"] == 0, messages(issues, 1)


def test_one_mesh_and_node_per_body_under_a_water_node(lakes):
    path, bodies, info, scene, header = lakes
    assert [m["name"] for m in header["meshes"]] == ["lake", "pond"]
    (root,) = header["scenes"][0]["nodes"]
    parent = header["nodes"][root]
    assert parent["name"] == "water" and "mesh" not in parent
    children = [header["nodes"][i] for i in parent["children"]]
    assert [(n["name"], n["mesh"]) for n in children] == [("lake", 0), ("pond", 1)]
    assert all(view.get("target") in (34962, 34963) for view in header["bufferViews"])
    assert header["asset"]["generator"] == "fractscape (via trimesh)"


def test_materials_blend_with_alpha_one_minus_transparency(lakes):
    header = lakes[4]
    assert header["materials"] == [
        {"name": "lake", "pbrMetallicRoughness": {"baseColorFactor": [0.02, 0.1, 0.12, pytest.approx(0.3)],
                                                  "metallicFactor": 0.0, "roughnessFactor": 0.05},
         "alphaMode": "BLEND", "doubleSided": False},
        {"name": "pond", "pbrMetallicRoughness": {"baseColorFactor": [0.05, 0.2, 0.15, 0.75],
                                                  "metallicFactor": 0.0, "roughnessFactor": 0.05},
         "alphaMode": "BLEND", "doubleSided": False}]
    assert [m["primitives"][0]["material"] for m in header["meshes"]] == [0, 1]
    assert set(header["meshes"][0]["primitives"][0]["attributes"]) == {"POSITION", "NORMAL"}   # no colours


def test_extras_round_trip_on_scene_and_meshes(lakes):
    path, bodies, info, scene, header = lakes
    assert header["scenes"][0]["extras"] == {"seed": "9", "config_sha256": "cd" * 32}
    assert [m["extras"] for m in header["meshes"]] == [{"kind": "lake", "level_m": LEVEL}, {"kind": "pond"}]
    assert scene.metadata["seed"] == "9"


def test_report_counts_what_was_written(lakes):
    path, bodies, info, scene, header = lakes
    written = [(header["accessors"][m["primitives"][0]["attributes"]["POSITION"]]["count"],
                header["accessors"][m["primitives"][0]["indices"]]["count"] // 3) for m in header["meshes"]]
    assert info == {"bodies": 2, "vertices": sum(v for v, _ in written), "triangles": sum(t for _, t in written),
                    "frame": "X east, Y up, Z south (glTF); metres", "alpha_mode": "BLEND"}
    assert written[1] == (2400, 2398)            # a ring of n vertices: n − 2 triangles, no vertex added


def test_site_point_is_stored_at_x_level_minus_y(lakes):
    scene = lakes[3]
    stored = np.asarray(scene.geometry["lake"].vertices)
    assert np.min(np.linalg.norm(stored - [10.0, LEVEL, -20.0], axis=1)) < 1e-6   # the island's vertex (10, 20)
    assert stored[:, 0].min() == 0.0 and stored[:, 0].max() == 40.0                 # east is +X
    assert stored[:, 2].min() == -30.0 and stored[:, 2].max() == 0.0                # north is −Z


def test_no_bodies_is_refused_and_writes_nothing(tmp_path):
    with pytest.raises(ValueError, match="no water bodies"):
        write_water_glb(tmp_path / "w.glb", [], extras={})
    assert not (tmp_path / "w.glb").exists()


@pytest.mark.parametrize("change, message", [
    ({"transparency": 1.2}, r"body 'lake': transparency: expected a value in \[0, 1\], got 1.2"),
    ({"colour_linear": (0.1, 0.2)}, r"body 'lake': colour_linear: expected 3 linear RGB values"),
    ({"name": "water"}, r"reserved node names"),
    ({"extras": {"bad": object()}}, r"body 'lake' extras: not JSON-serialisable"),
], ids=["transparency", "colour", "reserved-name", "extras"])
def test_malformed_bodies_are_refused(tmp_path, change, message):
    lake = body("lake", water_mesh(SQUARE, LEVEL)) | change
    with pytest.raises(ValueError, match=message):
        write_water_glb(tmp_path / "w.glb", [lake], extras={})
    assert not (tmp_path / "w.glb").exists()


def test_repeated_body_names_are_refused(tmp_path):
    mesh = water_mesh(SQUARE, LEVEL)
    with pytest.raises(ValueError, match="body names must be unique"):
        write_water_glb(tmp_path / "w.glb", [body("a", mesh), body("a", mesh)], extras={})


# --- the surface -----------------------------------------------------------------------------

@pytest.mark.parametrize("outline, holes", [
    (SQUARE, [ISLAND]),
    (SQUARE[::-1], [ISLAND[::-1]]),                                    # either winding
    (np.vstack([SQUARE, SQUARE[:1]]), [np.vstack([ISLAND, ISLAND[:1]])]),   # closing vertex given
    (wiggly_star(2400), []),
    (wiggly_star(3000), [wiggly_star(500, radius=6.0), wiggly_star(400, centre=(74.0, 50.0), radius=3.0)]),
], ids=["island", "clockwise", "closed-rings", "star", "star-two-islands"])
def test_triangulated_area_is_the_polygon_area(outline, holes):
    mesh = water_mesh(outline, LEVEL, holes=holes)
    exact = Polygon(outline, holes).area
    assert mesh.area == pytest.approx(exact, rel=1e-6)
    assert len(mesh.vertices) == len(np.unique(site_xy(mesh), axis=0))      # the closing vertices merged
    np.testing.assert_array_equal(mesh.vertices[:, 1], LEVEL)                # flat at the level
    np.testing.assert_array_equal(mesh.vertex_normals, np.tile([0.0, 1.0, 0.0], (len(mesh.vertices), 1)))
    assert np.all(upward(mesh) > 0)                                          # counter-clockwise from above
    np.testing.assert_allclose(mesh.face_normals, np.tile([0.0, 1.0, 0.0], (len(mesh.faces), 1)), atol=1e-12)


def test_clockwise_triangles_from_the_engine_are_turned_over(monkeypatch):
    import trimesh.creation

    engine = trimesh.creation.triangulate_polygon
    monkeypatch.setattr(trimesh.creation, "triangulate_polygon",
                        lambda *args, **kwargs: (lambda v, f: (v, f[:, ::-1]))(*engine(*args, **kwargs)))
    mesh = water_mesh(SQUARE, LEVEL, holes=[ISLAND])
    assert np.all(upward(mesh) > 0)
    assert mesh.area == pytest.approx(Polygon(SQUARE, [ISLAND]).area, rel=1e-12)


def test_island_is_left_dry():
    mesh = water_mesh(SQUARE, LEVEL, holes=[ISLAND])
    island = Polygon(ISLAND)
    wet = sum(island.intersection(Polygon(t)).area for t in site_xy(mesh)[mesh.faces])
    assert wet == pytest.approx(0.0, abs=1e-9)


def test_vertices_are_the_outline_points_in_gltf_frame():
    mesh = water_mesh(SQUARE, LEVEL)
    assert sorted(map(tuple, mesh.vertices.tolist())) == sorted(
        (x, LEVEL, -y) for x, y in SQUARE.tolist())


@pytest.mark.parametrize("max_edge_m", [2.0, 0.7])
def test_subdivision_bounds_every_edge_and_keeps_the_area(max_edge_m):
    outline = wiggly_star(300)
    coarse = water_mesh(outline, LEVEL)
    mesh = water_mesh(outline, LEVEL, max_edge_m=max_edge_m)
    assert coarse.edges_unique_length.max() > 5 * max_edge_m
    assert mesh.edges_unique_length.max() <= max_edge_m
    assert mesh.area == pytest.approx(Polygon(outline).area, rel=1e-6)
    assert np.all(upward(mesh) > 0) and np.all(mesh.vertices[:, 1] == LEVEL)
    # no T-junctions: every inner edge bounds two triangles, and the edges bounding one trace the outline
    edges, count = np.unique(np.sort(mesh.edges, axis=1), axis=0, return_counts=True)
    assert np.all(count <= 2)
    boundary = site_xy(mesh)[edges[count == 1]]
    assert np.linalg.norm(boundary[:, 1] - boundary[:, 0], axis=1).sum() == pytest.approx(
        Polygon(outline).length, rel=1e-9)


def test_displacement_moves_every_vertex_by_f_and_tilts_the_normals():
    outline = np.array([[0.0, 0.0], [12.0, 0.0], [12.0, 6.0], [0.0, 6.0]])
    flat = water_mesh(outline, LEVEL, max_edge_m=0.25)
    mesh = water_mesh(outline, LEVEL, max_edge_m=0.25, displacement=ripple)
    np.testing.assert_array_equal(mesh.faces, flat.faces)
    np.testing.assert_array_equal(site_xy(mesh), site_xy(flat))              # horizontal positions kept
    x, y = site_xy(mesh).T
    np.testing.assert_array_equal(mesh.vertices[:, 1], LEVEL + ripple(x, y))
    assert np.hypot(*np.diff(site_xy(mesh)[mesh.edges_unique], axis=1)[:, 0].T).max() <= 0.25
    # smooth normals approximate the surface Y = level + 0.05 sin X: n ∝ (−0.05 cos X, 1, 0)
    n = np.asarray(mesh.vertex_normals)
    exact = np.stack([-0.05 * np.cos(x), np.ones_like(x), np.zeros_like(x)], axis=1)
    exact /= np.linalg.norm(exact, axis=1, keepdims=True)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
    assert np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", n, exact), -1, 1))).max() < 0.5
    assert np.all(upward(mesh) > 0)


def test_rippled_body_passes_the_validator(tmp_path):
    mesh = water_mesh(wiggly_star(2000), LEVEL, holes=[wiggly_star(300, radius=6.0)], max_edge_m=1.5,
                      displacement=ripple)
    write_water_glb(tmp_path / "w.glb", [body("pond", mesh)], extras={})
    issues = validate(tmp_path / "w.glb")
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]


# --- invalid outlines ---------------------------------------------------------------------------

FIT = r"holes: the islands do not fit the shoreline "


@pytest.mark.parametrize("outline, holes, message", [
    pytest.param([[0, 0], [4, 4], [4, 0], [0, 4]], [],
                 r"shoreline_m: the outline intersects itself \(Self-intersection\[2 2\]\)", id="bow-tie"),
    pytest.param([[0, 0], [5, 1]], [], r"shoreline_m: a polygon needs at least 3 distinct points, got 2",
                 id="two-points"),
    pytest.param([[0, 0], [5, 1], [0, 0], [5, 1]], [],
                 r"shoreline_m: a polygon needs at least 3 distinct points, got 2", id="two-points-repeated"),
    pytest.param([[0, 0], [1, 1], [3, 3], [0, 0]], [],
                 r"shoreline_m: the outline encloses zero area \(its 3 points are collinear\)", id="zero-area"),
    pytest.param(SQUARE, [[[1, 1], [2, 1], [1, 2], [2, 2]]], r"holes\[0\]: the outline intersects itself",
                 id="bow-tie-island"),
    pytest.param(SQUARE, [[[35, 5], [50, 5], [50, 10], [35, 10]]], FIT + r"\(Self-intersection",
                 id="island-across-the-shore"),
    pytest.param(SQUARE, [[[50, 5], [60, 5], [60, 10]]], FIT + r"\(Hole lies outside shell", id="island-outside"),
    pytest.param([[0, 0], [1, np.nan], [1, 1]], [], r"shoreline_m: values must be finite", id="nan"),
    pytest.param([[0, 0, 0], [1, 0, 0], [1, 1, 0]], [], r"shoreline_m: expected shape \(n, 2\), got \(3, 3\)",
                 id="not-2d"),
])
def test_invalid_outlines_are_refused_with_the_reason(outline, holes, message):
    with pytest.raises(ValueError, match=message):
        water_mesh(outline, LEVEL, holes=holes)


@pytest.mark.parametrize("kwargs, message", [
    ({"max_edge_m": 0.0}, r"max_edge_m: expected a finite number > 0, got 0.0"),
    ({"displacement": lambda x, y: np.zeros(2)}, r"displacement: expected 4 finite values, got shape \(2,\)"),
    ({"displacement": lambda x, y: x / 0.0}, r"displacement: expected 4 finite values"),
], ids=["max-edge-zero", "displacement-shape", "displacement-inf"])
def test_invalid_options_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        with np.errstate(divide="ignore", invalid="ignore"):
            water_mesh(SQUARE, LEVEL, **kwargs)
