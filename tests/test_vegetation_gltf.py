"""Vegetation .glb: plant meshes (tubes and leaf cards) in glTF's frame, instanced by scene nodes."""

import gc
import json
import math
import struct
import subprocess

import numpy as np
import pytest

from fractscape.io.glb import read_glb
from fractscape.io.vegetation_gltf import MeshBuffers, plant_buffers, plant_mesh, write_vegetation_glb
from tests.conftest import gltf_validator

BARK = (0.2, 0.1, 0.05)          # linear; an sRGB encoding would store (124, 89, 63)
LEAF = (0.05, 0.3, 0.02)
NONE3 = np.zeros((0, 3))
NONE = np.zeros(0)


def tubes(start, end, r0, r1, **kwargs):
    return plant_mesh(np.asarray(start, float), np.asarray(end, float), np.asarray(r0, float),
                      np.asarray(r1, float), NONE3, NONE3, NONE3, leaf_size_m=0.1,
                      bark_rgb_linear=BARK, leaf_rgb_linear=LEAF, **kwargs)


def leaves(pos, direction, up, size=0.2):
    return plant_mesh(NONE3, NONE3, NONE, NONE, np.asarray(pos, float), np.asarray(direction, float),
                      np.asarray(up, float), leaf_size_m=size, bark_rgb_linear=BARK, leaf_rgb_linear=LEAF)


def shrub(make=plant_mesh):
    """A trunk, a slanted branch and two leaves (``make``: plant_mesh or plant_buffers)."""
    return make(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), np.array([[0.0, 0.0, 1.0], [0.3, 0.2, 1.8]]),
                      np.array([0.1, 0.05]), np.array([0.05, 0.02]),
                      np.array([[0.3, 0.2, 1.8], [0.0, 0.0, 1.0]]), np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
                      np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]), leaf_size_m=0.2,
                      bark_rgb_linear=BARK, leaf_rgb_linear=LEAF)


def variant(name, mesh, material="oak", roughness=0.8, double_sided=True, extras=None):
    return {"name": name, "mesh": mesh, "extras": extras or {},
            "material": {"name": material, "roughness": roughness, "double_sided": double_sided}}


def plants_of(variant_index, position_m, yaw_rad, extras=None):
    k = len(variant_index)
    plants = {"variant": np.asarray(variant_index, dtype=np.int64), "position_m": np.asarray(position_m, float),
              "yaw_rad": np.asarray(yaw_rad, float), "name": [f"plant_{i:05d}" for i in range(k)]}
    if extras is not None:
        plants["extras"] = extras
    return plants


def accessor(path, header, index):
    """The values of accessor ``index`` of a .glb (tightly packed, as trimesh writes them)."""
    data = path.read_bytes()
    json_length = struct.unpack_from("<I", data, 12)[0]
    binary = data[20 + json_length + 8:]
    acc = header["accessors"][index]
    view = header["bufferViews"][acc["bufferView"]]
    assert "byteStride" not in view
    dtype = {5121: np.uint8, 5125: np.uint32, 5126: np.float32}[acc["componentType"]]
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[acc["type"]]
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    return np.frombuffer(binary, dtype=dtype, count=acc["count"] * width, offset=start).reshape(acc["count"], width)


def validate(path):
    command = gltf_validator()
    result = subprocess.run(command + [str(path)], capture_output=True, text=True, timeout=120)
    return json.loads(result.stdout)["issues"]


def messages(issues, severity):
    return [(m["code"], m.get("pointer"), m["message"]) for m in issues["messages"] if m["severity"] == severity]


@pytest.fixture(scope="module")
def forest(tmp_path_factory):
    """2 variants of one species and 1 of another, 300 plants each; written once."""
    path = tmp_path_factory.mktemp("vegetation") / "vegetation.glb"
    rng = np.random.default_rng(3)
    variants = [variant("oak_0", shrub(), extras={"species": "oak", "variant": 0}),
                variant("oak_1", leaves([[0, 0, 0.5]], [[1, 0, 0]], [[0, 0, 1]]), extras={"species": "oak"}),
                variant("fern_0", leaves([[0, 0, 0.1]], [[0, 1, 0]], [[0, 0, 1]]), material="fern",
                        roughness=0.6, double_sided=False, extras={"species": "fern"})]
    k = 900
    index = np.repeat([0, 1, 2], 300)
    plants = plants_of(index, rng.uniform(0, 40, (k, 3)), rng.uniform(0, 2 * math.pi, k),
                       extras=[{"age_years": int(i % 50)} for i in range(k)])
    info = write_vegetation_glb(path, variants, plants, extras={"seed": "5", "config_sha256": "ab" * 32})
    scene, header = read_glb(path)
    return path, variants, plants, info, scene, header


# --- the file ----------------------------------------------------------------------------

def test_forest_passes_the_khronos_validator(forest):
    path = forest[0]
    issues = validate(path)
    assert issues["numErrors"] == 0, messages(issues, 0)
    assert issues["numWarnings"] == 0, messages(issues, 1)


def test_one_mesh_per_variant_one_node_per_plant(forest):
    path, variants, plants, info, scene, header = forest
    assert len(header["meshes"]) == 3 and [m["name"] for m in header["meshes"]] == ["oak_0", "oak_1", "fern_0"]
    assert "extensionsUsed" not in header                     # scene-graph instancing, no EXT_mesh_gpu_instancing
    (root,) = header["scenes"][0]["nodes"]
    parent = header["nodes"][root]
    assert parent["name"] == "vegetation" and "mesh" not in parent and len(parent["children"]) == 900
    children = [header["nodes"][i] for i in parent["children"]]
    assert [n["name"] for n in children] == plants["name"]
    assert [n["mesh"] for n in children] == plants["variant"].tolist()
    assert len(header["nodes"]) == 901
    # trimesh reads the shared geometry back once per variant
    assert len(scene.geometry) == 3 and len(scene.graph.nodes_geometry) == 900


def test_report_counts_stored_and_instanced_triangles(forest):
    path, variants, plants, info, scene, header = forest
    stored_vertices = sum(header["accessors"][m["primitives"][0]["attributes"]["POSITION"]]["count"]
                          for m in header["meshes"])
    per_mesh = [header["accessors"][m["primitives"][0]["indices"]]["count"] // 3 for m in header["meshes"]]
    assert info == {"meshes": 3, "nodes": 900, "vertices": stored_vertices, "triangles": sum(per_mesh),
                    "instanced_triangles": 300 * sum(per_mesh), "frame": "X east, Y up, Z south (glTF); metres"}
    assert per_mesh == [len(v["mesh"].faces) for v in variants] == [2 * 6 * 2 + 2 * 2, 2, 2]


def test_materials_are_shared_by_name_and_let_vertex_colours_show(forest):
    header = forest[5]
    assert header["materials"] == [
        {"name": "oak", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
                                                 "roughnessFactor": 0.8}, "doubleSided": True},
        {"name": "fern", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
                                                  "roughnessFactor": 0.6}, "doubleSided": False}]
    assert [m["primitives"][0]["material"] for m in header["meshes"]] == [0, 0, 1]


def test_extras_round_trip_on_scene_meshes_and_nodes(forest):
    path, variants, plants, info, scene, header = forest
    assert header["scenes"][0]["extras"] == {"seed": "5", "config_sha256": "ab" * 32}
    assert [m["extras"] for m in header["meshes"]] == [v["extras"] for v in variants]
    by_name = {n["name"]: n for n in header["nodes"]}
    assert [by_name[name]["extras"] for name in plants["name"]] == plants["extras"]
    assert scene.metadata["seed"] == "5"                       # and trimesh reads the scene extras back
    assert header["asset"]["generator"].startswith("fractscape")


def test_buffer_views_have_targets(forest):
    header = forest[5]
    assert all("target" in view for view in header["bufferViews"])


def test_conflicting_material_definitions_are_refused(tmp_path):
    variants = [variant("a", shrub(), roughness=0.8), variant("b", shrub(), roughness=0.5)]
    with pytest.raises(ValueError, match="material 'oak' is defined differently"):
        write_vegetation_glb(tmp_path / "v.glb", variants, plants_of([0], [[0, 0, 0]], [0]), extras={})


@pytest.mark.parametrize("with_variants", [False, True])
def test_no_plants_still_validates(tmp_path, with_variants):
    variants = [variant("oak_0", shrub())] if with_variants else []
    info = write_vegetation_glb(tmp_path / "v.glb", variants, plants_of([], NONE3, []), extras={"seed": "1"})
    assert info["nodes"] == 0 and info["instanced_triangles"] == 0 and info["meshes"] == len(variants)
    issues = validate(tmp_path / "v.glb")
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]
    _, header = read_glb(tmp_path / "v.glb")
    assert [n["name"] for n in header["nodes"]] == ["vegetation"]


# --- placement ----------------------------------------------------------------------------

def node_matrix(node):
    return np.array(node.get("matrix", np.eye(4).ravel().tolist())).reshape(4, 4).T   # glTF is column-major


def placed(tmp_path, position_m, yaw_rad):
    plants = plants_of([0] * len(yaw_rad), position_m, yaw_rad)
    write_vegetation_glb(tmp_path / "v.glb", [variant("oak_0", shrub())], plants, extras={})
    _, header = read_glb(tmp_path / "v.glb")
    by_name = {n["name"]: n for n in header["nodes"]}
    return [node_matrix(by_name[name]) for name in plants["name"]]


def test_plant_translation_is_the_site_position_in_gltf_frame(tmp_path):
    (matrix,) = placed(tmp_path, [[10.0, 20.0, 3.0]], [0.0])
    np.testing.assert_allclose(matrix[:3, 3], [10.0, 3.0, -20.0])
    np.testing.assert_allclose(matrix[:3, :3], np.eye(3), atol=1e-15)


@pytest.mark.parametrize("yaw_deg", [90.0, 30.0, -135.0])
def test_yaw_turns_local_east_counter_clockwise_seen_from_above(tmp_path, yaw_deg):
    (matrix,) = placed(tmp_path, [[1.0, 2.0, 0.5]], [math.radians(yaw_deg)])
    yaw = math.radians(yaw_deg)
    east = matrix @ [1.0, 0.0, 0.0, 0.0]                         # a direction: no translation
    np.testing.assert_allclose(east[:3], [math.cos(yaw), 0.0, -math.sin(yaw)], atol=1e-12)   # ENU (cos, sin, 0)
    np.testing.assert_allclose(matrix @ [0.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], atol=1e-12)   # up stays up
    if yaw_deg == 90.0:
        np.testing.assert_allclose(east[:3], [0.0, 0.0, -1.0], atol=1e-12)                  # north is glTF −Z


# --- plant meshes -------------------------------------------------------------------------------

def test_vertical_segment_stands_on_gltf_y():
    mesh = tubes([[0, 0, 0]], [[0, 0, 2]], [0.1], [0.1])
    v = np.asarray(mesh.vertices)
    assert v[:, 1].min() == pytest.approx(0.0) and v[:, 1].max() == pytest.approx(2.0)
    np.testing.assert_allclose(np.hypot(v[:, 0], v[:, 2]), 0.1)


def test_north_is_gltf_minus_z_and_east_is_x():
    north = np.asarray(tubes([[0, 0, 0]], [[0, 3, 0]], [0.1], [0.1]).vertices)
    assert north[:, 2].min() == pytest.approx(-3.0) and north[:, 2].max() == pytest.approx(0.0)
    east = np.asarray(tubes([[0, 0, 0]], [[3, 0, 0]], [0.1], [0.1]).vertices)
    assert east[:, 0].min() == pytest.approx(0.0) and east[:, 0].max() == pytest.approx(3.0)


@pytest.mark.parametrize("sides", [3, 6, 11])
def test_tapered_tube_is_a_closed_cone_wall_facing_outwards(sides):
    start, end, r0, r1 = np.array([0.2, -0.1, 0.3]), np.array([0.9, 0.5, 1.4]), 0.12, 0.04
    mesh = tubes([start], [end], [r0], [r1], sides=sides)
    enu = lambda p: np.stack([p[:, 0], -p[:, 2], p[:, 1]], axis=-1)   # noqa: E731  glTF → ENU
    v, n = enu(np.asarray(mesh.vertices)), enu(np.asarray(mesh.vertex_normals))
    assert len(v) == 2 * sides and len(mesh.faces) == 2 * sides
    length = np.linalg.norm(end - start)
    t = (end - start) / length
    along = (v - start) @ t
    radial = (v - start) - along[:, None] * t
    distance = np.linalg.norm(radial, axis=1)
    np.testing.assert_allclose(along, np.repeat([0.0, length], sides), atol=1e-12)
    np.testing.assert_allclose(distance, np.repeat([r0, r1], sides), atol=1e-12)
    # unit normals, pointing away from the axis, perpendicular to the cone's generatrix
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
    assert np.all(np.einsum("ij,ij->i", n, radial) > 0)
    generatrix = v[sides:] - v[:sides]
    np.testing.assert_allclose(np.einsum("ij,ij->i", n[:sides], generatrix), 0.0, atol=1e-12)
    # faces counter-clockwise seen from outside
    a, b, c = (v[mesh.faces[:, i]] for i in range(3))
    centroid = (a + b + c) / 3
    outward = centroid - start - ((centroid - start) @ t)[:, None] * t
    assert np.all(np.einsum("ij,ij->i", np.cross(b - a, c - a), outward) > 0)
    # closed around: every side edge is shared by two faces, only the two end rings are open
    edges = np.sort(mesh.edges, axis=1)
    _, count = np.unique(edges, axis=0, return_counts=True)
    assert np.sum(count == 1) == 2 * sides and np.all(count <= 2)


def test_zero_length_segments_are_left_out_without_nan():
    mesh = tubes([[0, 0, 0], [0, 0, 1], [0, 0, 1]], [[0, 0, 1], [0, 0, 1], [0, 0, 1.5]], [0.1, 0.1, 0.1],
                 [0.1, 0.1, 0.05])
    assert len(mesh.vertices) == 2 * 2 * 6
    assert np.all(np.isfinite(mesh.vertices)) and np.all(np.isfinite(mesh.vertex_normals))


def test_leaf_card_spans_its_size_and_faces_its_up_vector():
    # a leaf pointing north-east, its card tilted 30° from horizontal about its own axis
    d = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    across0 = np.cross(d, [0.0, 0.0, 1.0])
    tilt = math.radians(30)
    up = math.cos(tilt) * np.array([0.0, 0.0, 1.0]) + math.sin(tilt) * across0
    p, size = np.array([0.1, 0.2, 0.7]), 0.25
    mesh = leaves([p], [d], [up], size=size)
    to_gltf = lambda e: np.array([e[0], e[2], -e[1]])            # noqa: E731
    assert len(mesh.vertices) == 4 and len(mesh.faces) == 2
    assert mesh.area == pytest.approx(size ** 2)
    np.testing.assert_allclose(mesh.face_normals, [to_gltf(up)] * 2, atol=1e-12)   # counter-clockwise from +up
    np.testing.assert_allclose(mesh.vertex_normals, [to_gltf(up)] * 4, atol=1e-12)
    v = np.asarray(mesh.vertices)
    np.testing.assert_allclose((v[0] + v[1]) / 2, to_gltf(p), atol=1e-12)              # base centre at leaf_pos
    np.testing.assert_allclose((v[2] + v[3]) / 2, to_gltf(p + size * d), atol=1e-12)   # tip along leaf_dir


def test_leaf_only_and_segment_only_meshes(tmp_path):
    only_leaves = leaves([[0, 0, 0.1], [0, 0, 0.2]], [[0, 1, 0], [1, 0, 0]], [[0, 0, 1], [0, 0, 1]])
    only_tubes = tubes([[0, 0, 0]], [[0, 0, 1]], [0.05], [0.02])
    assert (len(only_leaves.vertices), len(only_leaves.faces)) == (8, 4)
    assert (len(only_tubes.vertices), len(only_tubes.faces)) == (12, 12)
    variants = [variant("leaves", only_leaves), variant("tubes", only_tubes)]
    write_vegetation_glb(tmp_path / "v.glb", variants, plants_of([0, 1], [[0, 0, 0], [1, 1, 0]], [0, 1]),
                         extras={})
    issues = validate(tmp_path / "v.glb")
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]


def test_no_segments_and_no_leaves_is_refused():
    with pytest.raises(ValueError, match="at least one segment or one leaf"):
        plant_mesh(NONE3, NONE3, NONE, NONE, NONE3, NONE3, NONE3, leaf_size_m=0.1,
                   bark_rgb_linear=BARK, leaf_rgb_linear=LEAF)


def test_stored_normals_are_unit_and_colours_linear(forest):
    path, variants, plants, info, scene, header = forest
    primitive = header["meshes"][0]["primitives"][0]       # oak_0: tubes then leaves
    normals = accessor(path, header, primitive["attributes"]["NORMAL"]).astype(float)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-6)
    colours = accessor(path, header, primitive["attributes"]["COLOR_0"])
    assert header["accessors"][primitive["attributes"]["COLOR_0"]]["normalized"] is True
    mesh = variants[0]["mesh"]
    n_tube = len(mesh.vertices) - 8                          # two leaf cards of four vertices
    bark = [round(255 * c) for c in BARK] + [255]
    leaf = [round(255 * c) for c in LEAF] + [255]
    assert bark == [51, 26, 13, 255]
    assert colours[:n_tube].tolist() == [bark] * n_tube and colours[n_tube:].tolist() == [leaf] * 8


# --- stored buffers -------------------------------------------------------------------------------

def test_plant_buffers_are_the_mesh_in_its_stored_types():
    mesh, stored = shrub(), shrub(plant_buffers)
    assert [a.dtype for a in stored] == [np.float32, np.float32, np.uint8, np.uint32]
    assert np.array_equal(stored.positions, np.asarray(mesh.vertices, dtype=np.float32))
    np.testing.assert_allclose(stored.normals, mesh.vertex_normals, atol=1e-7)        # float32 rounding only
    assert np.array_equal(stored.colours, mesh.visual.vertex_colors)
    assert np.array_equal(stored.indices, mesh.faces)
    assert all(np.array_equal(a, b) for a, b in zip(stored, MeshBuffers.from_trimesh(mesh)))


def test_variants_may_be_made_one_at_a_time(forest, tmp_path):
    path, variants, plants, info, scene, header = forest

    def made():                      # a generator: the writer reads each variant once, in order
        for v in variants:
            yield {**v, "mesh": MeshBuffers.from_trimesh(v["mesh"])}

    again = write_vegetation_glb(tmp_path / "v.glb", made(), plants, extras={"seed": "5", "config_sha256": "ab" * 32})
    assert again == info and (tmp_path / "v.glb").read_bytes() == path.read_bytes()


def test_identical_buffers_are_stored_once(forest):
    header = forest[5]
    oak_1, fern_0 = (header["meshes"][i]["primitives"][0] for i in (1, 2))
    # one leaf card each, in the same leaf colour: the same bytes of indices and colours, kept once
    # (their normals are up in both, but one has a −0.0 where the other has 0.0: stored twice)
    assert oak_1["indices"] == fern_0["indices"] and oak_1["attributes"]["COLOR_0"] == fern_0["attributes"]["COLOR_0"]
    assert oak_1["attributes"]["POSITION"] != fern_0["attributes"]["POSITION"]
    views = sorted((v["byteOffset"], v["byteLength"]) for v in header["bufferViews"])
    assert len(views) == len({a["bufferView"] for a in header["accessors"]}) == 3 * 4 - 2
    assert all(offset == end for (offset, _), end in zip(views[1:], np.cumsum([n for _, n in views])))
    assert sum(n for _, n in views) == header["buffers"][0]["byteLength"]


def test_writing_leaves_no_reference_cycles(tmp_path):
    variants = [variant("oak_0", shrub(plant_buffers)), variant("oak_1", shrub(plant_buffers))]
    plants = plants_of([0, 1, 1], [[0, 0, 0], [3, 1, 0.2], [5, 2, 0.1]], [0.0, 1.0, 2.0])
    write_vegetation_glb(tmp_path / "warm.glb", variants, plants, extras={"seed": "1"})
    gc.collect()
    gc.disable()
    try:
        write_vegetation_glb(tmp_path / "v.glb", iter(variants), plants, extras={"seed": "1"})
        assert gc.collect() == 0          # everything it made was freed by reference counting
    finally:
        gc.enable()


def test_two_attributes_with_equal_bytes_keep_their_own_views(tmp_path):
    p = np.eye(3, dtype=np.float32)                          # positions equal to normals (a unit sphere's)
    mesh = MeshBuffers(p, p.copy(), np.full((3, 4), 255, np.uint8), np.array([[0, 1, 2]], np.uint32))
    write_vegetation_glb(tmp_path / "v.glb", [variant("dot", mesh)], plants_of([0], [[0, 0, 0]], [0.0]),
                         extras={})
    header = read_glb(tmp_path / "v.glb")[1]
    attributes = header["meshes"][0]["primitives"][0]["attributes"]
    views = [header["accessors"][attributes[a]]["bufferView"] for a in ("POSITION", "NORMAL")]
    assert views[0] != views[1]


@pytest.mark.parametrize("indices, message", [([[0, 1, 2 + 2**32]], "indices must be integers in"),
                                               ([[0, 1, -1]], "indices must be integers in")])
def test_indices_outside_the_vertices_are_refused_before_they_are_narrowed(tmp_path, indices, message):
    p = np.eye(3, dtype=np.float32)
    mesh = MeshBuffers(p, p.copy(), np.full((3, 4), 255, np.uint8), np.array(indices, np.int64))
    with pytest.raises(ValueError, match=message):
        write_vegetation_glb(tmp_path / "v.glb", [variant("dot", mesh)], plants_of([0], [[0, 0, 0]], [0.0]),
                             extras={})


def test_extras_that_are_not_json_are_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match="extras: not JSON-serialisable"):
        write_vegetation_glb(tmp_path / "v.glb", [variant("oak", shrub(plant_buffers))],
                             plants_of([0], [[0, 0, 0]], [0.0]), extras={"x": float("nan")})
