"""Water .glb: shoreline polygons triangulated at the water level, one mesh and material per body."""

import json
import subprocess

import numpy as np
import pytest
from shapely.geometry import Polygon

from fractscape.io.glb import read_glb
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
    assert header["asset"]["generator"] == "fractscape"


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


# --- the streamed writer against trimesh's exporter ----------------------------------------------

def _finish_tree(generator: str):
    """trimesh's glTF JSON post-processed as the old writer did: the generator, and vertex and index
    buffer views given their ``target``."""
    from fractscape.io.glb import _ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER

    def finish(tree: dict) -> None:
        tree.setdefault("asset", {})["generator"] = generator
        views, accessors = tree.get("bufferViews", []), tree.get("accessors", [])
        for mesh in tree.get("meshes", []):
            for primitive in mesh.get("primitives", []):
                targets = [(index, _ARRAY_BUFFER) for index in primitive.get("attributes", {}).values()]
                if "indices" in primitive:
                    targets.append((primitive["indices"], _ELEMENT_ARRAY_BUFFER))
                for accessor, target in targets:
                    view = accessors[accessor].get("bufferView")
                    if view is not None:
                        views[view]["target"] = target
    return finish


def trimesh_water_glb(path, bodies, *, extras, generator="fractscape"):
    """water.glb as the writer once made it: a trimesh Scene through trimesh.exchange.gltf.export_glb,
    its JSON post-processed (generator, view targets, a material per body, the body's extras)."""
    import trimesh

    from fractscape.io.water_gltf import _material

    scene = trimesh.Scene()
    scene.metadata.update(extras)
    scene.graph.update(frame_to="water", frame_from=scene.graph.base_frame, matrix=np.eye(4))
    for b in bodies:
        mesh = b["mesh"]
        scene.geometry[b["name"]] = trimesh.Trimesh(vertices=mesh.vertices, faces=mesh.faces,
                                                    vertex_normals=mesh.vertex_normals, process=False)
        scene.graph.update(frame_to=b["name"], frame_from="water", matrix=np.eye(4), geometry=b["name"])
    finish_tree = _finish_tree(generator)
    index = {b["name"]: i for i, b in enumerate(bodies)}

    def finish(tree):
        finish_tree(tree)
        tree["materials"] = [_material(b) for b in bodies]
        for m in tree["meshes"]:
            for primitive in m["primitives"]:
                primitive["material"] = index[m["name"]]
            m.pop("extras", None)
            if bodies[index[m["name"]]].get("extras"):
                m["extras"] = bodies[index[m["name"]]]["extras"]

    path.write_bytes(trimesh.exchange.gltf.export_glb(scene, include_normals=True, tree_postprocessor=finish))


def glb_parts(path):
    """(JSON chunk, BIN chunk bytes) of a .glb."""
    data = path.read_bytes()
    (length,) = np.frombuffer(data, "<u4", 1, 12)
    (binary,) = np.frombuffer(data, "<u4", 1, 20 + int(length))
    return json.loads(data[20:20 + int(length)]), data[28 + int(length):28 + int(length) + int(binary)]


def decoded(header, binary, accessor):
    a = header["accessors"][accessor]
    view = header["bufferViews"][a["bufferView"]]
    dtype = {5125: "<u4", 5126: "<f4"}[a["componentType"]]
    width = {"SCALAR": 1, "VEC3": 3}[a["type"]]
    return np.frombuffer(binary, dtype, a["count"] * width, view["byteOffset"] + a.get("byteOffset", 0))


@pytest.mark.parametrize("block_rows", [1 << 16, 100], ids=["one-block", "many-blocks"])
def test_streamed_file_is_trimesh_s_but_for_the_generator(tmp_path, monkeypatch, block_rows):
    import fractscape.io.water_gltf as water_gltf

    monkeypatch.setattr(water_gltf, "_BLOCK_ROWS", block_rows)
    rippled = water_mesh(wiggly_star(2000), LEVEL, holes=[wiggly_star(300, radius=6.0)], max_edge_m=1.5,
                         displacement=ripple)
    bodies = [body("pond", rippled, extras={"kind": "dynamic", "level_m": LEVEL}),
              body("lake", water_mesh(SQUARE, LEVEL, holes=[ISLAND]), colour=(0.1, 0.2, 0.3), transparency=0.2),
              # a flat body of the lake's vertex count: trimesh shared the NORMAL accessor and its view
              body("moat", water_mesh(SQUARE + 50.0, 1.0, holes=[ISLAND + 50.0]), extras={"kind": "moat"})]
    extras = {"seed": "9", "origin_m": (1.5, -2.0), "project": "étang"}
    write_water_glb(tmp_path / "new.glb", bodies, extras=extras, generator="fractscape 9.9")
    trimesh_water_glb(tmp_path / "old.glb", bodies, extras=extras, generator="fractscape 9.9 (via trimesh)")
    new, new_bin = glb_parts(tmp_path / "new.glb")
    old, old_bin = glb_parts(tmp_path / "old.glb")
    assert new.pop("asset") == {"version": "2.0", "generator": "fractscape 9.9"}
    assert old.pop("asset")["generator"] == "fractscape 9.9 (via trimesh)"
    assert json.dumps(new) == json.dumps(old)                 # every object, key order included
    assert new_bin == old_bin
    meshes = [m["primitives"][0] for m in new["meshes"]]
    assert meshes[1]["attributes"]["NORMAL"] == meshes[2]["attributes"]["NORMAL"]
    for b, primitive in zip(bodies, meshes):
        np.testing.assert_array_equal(decoded(new, new_bin, primitive["indices"]), b["mesh"].faces.reshape(-1))
        np.testing.assert_array_equal(decoded(new, new_bin, primitive["attributes"]["POSITION"]),
                                      np.asarray(b["mesh"].vertices, "<f4").reshape(-1))
    issues = validate(tmp_path / "new.glb")
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]


@pytest.mark.parametrize("block_rows", [1 << 16, 7], ids=["one-block", "many-blocks"])
def test_repeated_vertices_merge_as_np_unique_ordered_them(monkeypatch, block_rows):
    import fractscape.io.water_gltf as water_gltf
    from fractscape.io.water_gltf import _merge_repeats

    monkeypatch.setattr(water_gltf, "_BLOCK_ROWS", block_rows)
    rng = np.random.default_rng(5)
    xy = np.round(rng.uniform(0, 6, (4000, 2)), 0)            # many exact repeats, ties in x
    faces = rng.integers(0, len(xy), (3000, 3))
    unique, inverse = np.unique(xy, axis=0, return_inverse=True)
    merged_faces = faces.copy()
    np.testing.assert_array_equal(_merge_repeats(xy, merged_faces), unique)
    np.testing.assert_array_equal(merged_faces, inverse.reshape(-1)[faces])    # re-indexed in place
    distinct = wiggly_star(50)
    merged_faces = faces % 50
    unique, inverse = np.unique(distinct, axis=0, return_inverse=True)
    np.testing.assert_array_equal(_merge_repeats(distinct, merged_faces), unique)
    np.testing.assert_array_equal(merged_faces, inverse.reshape(-1)[faces % 50])


@pytest.mark.parametrize("points", [[[0, 0]], [[0, 0], [0, 0]], [[0, 0], [1, 0], [0, 0]], [[1, 0], [1, 0], [0, 1]],
                                    [[0, 0], [1, 0], [0, 1]], [[0, 0], [0, 0], [1, 0], [1, 1], [0, 1]]])
def test_distinct_points_are_counted_up_to_three(points):
    from fractscape.io.water_gltf import _distinct_up_to_3

    xy = np.asarray(points, dtype=np.float64)
    assert _distinct_up_to_3(xy) == min(3, len(np.unique(xy, axis=0)))


def test_surface_does_not_depend_on_the_block_size(monkeypatch):
    import fractscape.io.water_gltf as water_gltf

    outline, holes = wiggly_star(3000), [wiggly_star(500, radius=6.0), wiggly_star(400, centre=(74.0, 50.0), radius=3.0)]
    whole = water_mesh(outline, LEVEL, holes=holes, max_edge_m=1.0, displacement=ripple)
    monkeypatch.setattr(water_gltf, "_BLOCK_ROWS", 37)
    blocks = water_mesh(outline, LEVEL, holes=holes, max_edge_m=1.0, displacement=ripple)
    np.testing.assert_array_equal(blocks.vertices, whole.vertices)
    np.testing.assert_array_equal(blocks.faces, whole.faces)
    np.testing.assert_array_equal(blocks.vertex_normals, whole.vertex_normals)
