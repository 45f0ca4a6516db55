"""scene.glb: terrain, vegetation and water GLBs merged into one file, with buildings added."""

import json
import struct
import subprocess
import tracemalloc

import numpy as np
import pytest
import trimesh

from fractscape.io.glb import read_glb
from fractscape.io.terrain_gltf import terrain_mesh, write_terrain_glb
from fractscape.io.scene_gltf import building_prism, merge_glb, read_glb_chunks
from fractscape.io.vegetation_gltf import plant_mesh, write_vegetation_glb
from fractscape.io.water_gltf import water_mesh, write_water_glb
from tests.conftest import gltf_validator

BARK, LEAF = (0.2, 0.1, 0.05), (0.05, 0.3, 0.02)
NONE3 = np.zeros((0, 3))
HOUSE = {"name": "house", "polygon": [(2.0, 3.0), (9.0, 3.0), (9.0, 8.0), (5.0, 8.0), (5.0, 11.0), (2.0, 11.0)],
         "base_m": 1.25, "height_m": 6.0}              # an L, counter-clockwise: 6 vertices
SHED = {"name": "shed", "polygon": [(12.0, 2.0), (12.0, 4.0), (14.5, 4.0), (14.5, 2.0), (12.0, 2.0)],
        "base_m": 0.5, "height_m": 2.5}                # clockwise, with its closing vertex
EXTRAS = {"seed": "7", "config_sha256": "ef" * 32}


def validate(path):
    result = subprocess.run(gltf_validator() + [str(path)], capture_output=True, text=True, timeout=120)
    return json.loads(result.stdout)["issues"]


def messages(issues, severity):
    return [(m["code"], m.get("pointer"), m["message"]) for m in issues["messages"] if m["severity"] == severity]


def raw_glb(tree: dict, binary: bytes = b"") -> bytes:
    """A GLB written by hand (JSON chunk, and a BIN chunk where there are bytes)."""
    text = json.dumps(tree).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text
    if binary:
        binary += b"\0" * (-len(binary) % 4)
        body += struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def values(data: bytes, header: dict, index: int) -> np.ndarray:
    """Accessor ``index`` of a GLB's bytes, honouring byteStride and sparse substitution."""
    _, binary = read_glb_chunks(data)
    acc = header["accessors"][index]
    dtype = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[acc["type"]]
    item = np.dtype(dtype[acc["componentType"]]).itemsize * width
    out = np.zeros((acc["count"], width), dtype=dtype[acc["componentType"]])
    if "bufferView" in acc:
        view = header["bufferViews"][acc["bufferView"]]
        stride = view.get("byteStride", item)
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        for i in range(acc["count"]):
            out[i] = np.frombuffer(binary, dtype=out.dtype, count=width, offset=start + i * stride)
    if "sparse" in acc:
        sparse = acc["sparse"]
        iv, vv = (header["bufferViews"][sparse[k]["bufferView"]] for k in ("indices", "values"))
        where = np.frombuffer(binary, dtype=dtype[sparse["indices"]["componentType"]], count=sparse["count"],
                              offset=iv.get("byteOffset", 0) + sparse["indices"].get("byteOffset", 0))
        out[where] = np.frombuffer(binary, dtype=out.dtype, count=sparse["count"] * width,
                                   offset=vv.get("byteOffset", 0) + sparse["values"].get("byteOffset", 0)
                                   ).reshape(-1, width)
    return out


def write_terrain(path):
    rows = cols = 16
    r, c = np.mgrid[0:rows, 0:cols]
    height = 1.0 + 0.3 * np.sin(0.5 * c) + 0.2 * np.cos(0.4 * r)
    dz_dy, dz_dx = np.gradient(height, 1.0)
    normals = np.stack([-dz_dx, dz_dy, np.ones_like(height)], axis=-1)   # row index runs south: dy = −dr
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    albedo = np.stack([(r * 16) % 256, (c * 16) % 256, np.full_like(r, 90)], axis=-1).astype(np.uint8)
    write_terrain_glb(path, terrain_mesh(height, normals, 1.0, albedo), extras={"part": "terrain"})


def write_vegetation(path):
    shrub = plant_mesh(np.array([[0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, 1.2]]), np.array([0.08]),
                       np.array([0.03]), np.array([[0.0, 0.0, 1.2]]), np.array([[1.0, 0.0, 0.0]]),
                       np.array([[0.0, 0.0, 1.0]]), leaf_size_m=0.3, bark_rgb_linear=BARK, leaf_rgb_linear=LEAF)
    fern = plant_mesh(NONE3, NONE3, np.zeros(0), np.zeros(0), np.array([[0.0, 0.0, 0.1]]),
                      np.array([[0.0, 1.0, 0.0]]), np.array([[0.0, 0.0, 1.0]]), leaf_size_m=0.4,
                      bark_rgb_linear=BARK, leaf_rgb_linear=LEAF)
    variants = [{"name": "shrub_0", "mesh": shrub, "material": {"name": "shrub", "roughness": 0.8,
                                                                "double_sided": True}},
                {"name": "fern_0", "mesh": fern, "material": {"name": "fern", "roughness": 0.6,
                                                              "double_sided": True}}]
    plants = {"variant": np.array([0, 0, 1, 1, 1]), "position_m": [[3, 12, 1], [7, 13, 1.1], [10, 9, 1],
                                                                    [11, 10, 1.2], [12, 11, 1.3]],
              "yaw_rad": [0.0, 1.0, 2.0, 3.0, 4.0], "name": [f"plant_{i:05d}" for i in range(5)]}
    write_vegetation_glb(path, variants, plants, extras={"part": "vegetation"})


def write_water(path):
    bodies = [{"name": "pond", "colour_linear": (0.02, 0.1, 0.12), "transparency": 0.6,
               "mesh": water_mesh([(10.0, 12.0), (15.0, 12.0), (15.0, 15.0), (10.0, 15.0)], 0.9,
                                  holes=[[(12.0, 13.0), (13.0, 13.0), (12.5, 14.0)]])}]
    write_water_glb(path, bodies, extras={"part": "water"})


def write_strided(path):
    """A triangle whose positions and normals interleave (byteStride 24), with a sparse morph target
    and no bufferView for the target's base: the layouts trimesh never writes."""
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 0, -1]], np.float32)
    normals = np.tile(np.array([0, 1, 0], np.float32), (3, 1))
    interleaved = np.concatenate([positions, normals], axis=1).tobytes()           # 72 bytes
    indices = np.array([0, 1, 2], np.uint16).tobytes() + b"\0\0"                   # 72..80
    sparse_index = np.array([2], np.uint8).tobytes() + b"\0\0\0"                   # 80..84
    sparse_value = np.array([0, 1, 0], np.float32).tobytes()                       # 84..96
    binary = interleaved + indices + sparse_index + sparse_value
    tree = {
        "asset": {"version": "2.0", "generator": "hand"},
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "tent", "mesh": 0, "translation": [20.0, 0.0, -2.0]}],
        "meshes": [{"name": "tent", "weights": [0.5], "primitives": [{
            "attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "targets": [{"POSITION": 3}]}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, -1], "max": [1, 0, 0]},
            {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR", "min": [0], "max": [2]},
            {"componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [0, 1, 0],
             "sparse": {"count": 1, "indices": {"bufferView": 2, "componentType": 5121},
                        "values": {"bufferView": 3}}}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 72, "byteStride": 24, "target": 34962},
                        {"buffer": 0, "byteOffset": 72, "byteLength": 6, "target": 34963},
                        {"buffer": 0, "byteOffset": 80, "byteLength": 1},
                        {"buffer": 0, "byteOffset": 84, "byteLength": 12}],
        "buffers": [{"byteLength": len(binary)}],
    }
    path.write_bytes(raw_glb(tree, binary))


def write_viewpoint(path):
    """A part with a camera node only: no meshes, no buffers, no BIN chunk."""
    tree = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0], "extras": {"part": "viewpoint"}}],
            "nodes": [{"name": "eye", "camera": 0, "translation": [8.0, 1.7, -1.0]}],
            "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}]}
    path.write_bytes(raw_glb(tree))


def write_no_vegetation(path):
    write_vegetation_glb(path, [], {"variant": np.zeros(0, np.int64), "position_m": np.zeros((0, 3)),
                                    "yaw_rad": np.zeros(0), "name": []}, extras={})


WRITERS = {"terrain": write_terrain, "vegetation": write_vegetation, "water": write_water,
           "tent": write_strided, "viewpoint": write_viewpoint, "shrubs": write_no_vegetation}


@pytest.fixture(scope="module")
def design(tmp_path_factory):
    root = tmp_path_factory.mktemp("scene")
    parts = []
    for name, writer in WRITERS.items():
        writer(root / f"{name}.glb")
        parts.append((name, root / f"{name}.glb"))
    info = merge_glb(parts, root / "scene.glb", extras=EXTRAS, generator="fractscape test",
                     buildings=[HOUSE, SHED])
    data = (root / "scene.glb").read_bytes()
    header, _ = read_glb_chunks(data)
    return root, parts, info, data, header


def part_node(header, name):
    (node,) = [header["nodes"][i] for i in header["scenes"][0]["nodes"] if header["nodes"][i]["name"] == name]
    return node


def drawn_triangles(scene) -> int:
    return sum(len(scene.geometry[geometry].faces) for geometry in
               (scene.graph[node][1] for node in scene.graph.nodes_geometry))


# --- the file --------------------------------------------------------------------------------

def test_scene_passes_the_khronos_validator(design):
    result = subprocess.run(gltf_validator() + [str(design[0] / "scene.glb")], capture_output=True, text=True,
                            timeout=120)
    report = json.loads(result.stdout)
    issues = report["issues"]
    assert issues["numErrors"] == 0, messages(issues, 0)
    assert issues["numWarnings"] == 0, messages(issues, 1)
    # the one info: the empty "vegetation" node of the part without plants
    assert [(code, pointer) for code, pointer, _ in messages(issues, 2)] == [("NODE_EMPTY", "/nodes/11")]
    assert report["info"]["totalTriangleCount"] == design[2]["triangles"]
    assert report["info"]["drawCallCount"] == design[2]["meshes"]
    assert [r["mimeType"] for r in report["info"]["resources"]] == ["application/gltf-buffer", "image/png"]


def test_each_part_is_a_top_level_node_over_its_roots(design):
    root, parts, info, data, header = design
    assert [header["nodes"][i]["name"] for i in header["scenes"][0]["nodes"]] == [*WRITERS, "buildings"]
    for name, path in parts:
        part, _ = read_glb_chunks(path.read_bytes())
        node = part_node(header, name)
        roots = part["scenes"][0]["nodes"]
        assert [header["nodes"][i]["name"] for i in node.get("children", [])] == \
               [part["nodes"][i]["name"] for i in roots]
        assert "matrix" not in node and "translation" not in node
        assert node.get("extras", {}) == part["scenes"][0].get("extras", {})
    assert header["scenes"][0]["extras"] == EXTRAS
    assert header["asset"] == {"version": "2.0", "generator": "fractscape test"}
    assert [header["nodes"][i]["name"] for i in part_node(header, "buildings")["children"]] == ["house", "shed"]


def test_triangles_add_up_in_trimesh(design):
    root, parts, info, data, header = design
    merged = trimesh.load(str(root / "scene.glb"), force="scene")
    part_triangles = sum(drawn_triangles(trimesh.load(str(path), force="scene")) for _, path in parts)
    buildings = 4 * 6 - 4 + 4 * 4 - 4                    # walls 2n, caps 2(n − 2)
    assert drawn_triangles(merged) == part_triangles + buildings == info["instanced_triangles"]
    stored = sum(len(read_glb_chunks(p.read_bytes())[0].get("meshes", [])) for _, p in parts) + 2
    assert info["meshes"] == len(header["meshes"]) == stored
    assert info["nodes"] == len(header["nodes"]) and info["bytes"] == len(data)
    assert info["parts"] == list(WRITERS)


def test_terrain_keeps_its_bounds_texture_and_material(design):
    root, parts, info, data, header = design
    _, terrain = read_glb(root / "terrain.glb")
    terrain_bytes = (root / "terrain.glb").read_bytes()
    (mesh_node,) = [header["nodes"][i] for i in part_node(header, "terrain")["children"]]
    merged_mesh = header["meshes"][mesh_node["mesh"]]
    for attribute in ("POSITION", "NORMAL", "TEXCOORD_0"):
        old = terrain["accessors"][terrain["meshes"][0]["primitives"][0]["attributes"][attribute]]
        new = header["accessors"][merged_mesh["primitives"][0]["attributes"][attribute]]
        assert {k: v for k, v in new.items() if k != "bufferView"} == \
               {k: v for k, v in old.items() if k != "bufferView"}
        assert np.array_equal(values(data, header, merged_mesh["primitives"][0]["attributes"][attribute]),
                              values(terrain_bytes, terrain, terrain["meshes"][0]["primitives"][0]["attributes"][
                                  attribute]))
    # the same bounds through trimesh, where the part sits in the merged scene
    merged = trimesh.load(str(root / "scene.glb"), force="scene")
    alone = trimesh.load(str(root / "terrain.glb"), force="scene")
    (node,) = [n for n in merged.graph.nodes_geometry if merged.graph[n][1] == "terrain"]
    matrix, geometry = merged.graph[node]
    assert np.array_equal(matrix, np.eye(4))
    assert np.array_equal(merged.geometry[geometry].bounds, alone.geometry["terrain"].bounds)
    # the albedo PNG travels byte for byte, and the material still points at it
    material = header["materials"][merged_mesh["primitives"][0]["material"]]
    texture = header["textures"][material["pbrMetallicRoughness"]["baseColorTexture"]["index"]]
    image = header["images"][texture["source"]]
    old_view = terrain["bufferViews"][terrain["images"][0]["bufferView"]]
    new_view = header["bufferViews"][image["bufferView"]]
    old_bin, new_bin = read_glb_chunks(terrain_bytes)[1], read_glb_chunks(data)[1]
    png = old_bin[old_view["byteOffset"]:old_view["byteOffset"] + old_view["byteLength"]]
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and image["mimeType"] == "image/png"
    assert new_bin[new_view["byteOffset"]:new_view["byteOffset"] + new_view["byteLength"]] == png
    assert np.array_equal(np.asarray(merged.geometry[geometry].visual.material.baseColorTexture),
                          np.asarray(alone.geometry["terrain"].visual.material.baseColorTexture))


def test_water_and_vegetation_keep_their_materials(design):
    root, parts, info, data, header = design
    for name in ("water", "vegetation"):
        part, _ = read_glb_chunks((root / f"{name}.glb").read_bytes())
        mesh_names = [m["name"] for m in part["meshes"]]
        merged = {m["name"]: m for m in header["meshes"] if m["name"] in mesh_names}
        for mesh in part["meshes"]:
            new = merged[mesh["name"]]["primitives"][0]
            assert header["materials"][new["material"]] == part["materials"][mesh["primitives"][0]["material"]]
    pond = next(m for m in header["materials"] if m["name"] == "pond")
    assert pond["alphaMode"] == "BLEND"


def test_stride_sparse_and_min_max_survive(design):
    root, parts, info, data, header = design
    part_bytes = (root / "tent.glb").read_bytes()
    part, _ = read_glb_chunks(part_bytes)
    (node_index,) = part_node(header, "tent")["children"]
    node = header["nodes"][node_index]
    assert node["translation"] == [20.0, 0.0, -2.0]
    primitive = header["meshes"][node["mesh"]]["primitives"][0]
    old = part["meshes"][0]["primitives"][0]
    pairs = [(primitive["attributes"][k], old["attributes"][k]) for k in ("POSITION", "NORMAL")]
    pairs += [(primitive["indices"], old["indices"]),
              (primitive["targets"][0]["POSITION"], old["targets"][0]["POSITION"])]
    for new_index, old_index in pairs:
        assert np.array_equal(values(data, header, new_index), values(part_bytes, part, old_index))
        for key in ("min", "max", "count", "byteOffset"):
            assert header["accessors"][new_index].get(key) == part["accessors"][old_index].get(key)
    assert header["bufferViews"][header["accessors"][primitive["attributes"]["POSITION"]]["bufferView"]][
        "byteStride"] == 24
    assert values(data, header, primitive["targets"][0]["POSITION"]).tolist() == [[0, 0, 0], [0, 0, 0], [0, 1, 0]]
    assert len(header["buffers"]) == 1
    assert all(view["buffer"] == 0 and view["byteOffset"] % 4 == 0 for view in header["bufferViews"])


def test_parts_without_meshes_or_bin_chunk(design):
    header = design[4]
    eye = header["nodes"][part_node(header, "viewpoint")["children"][0]]
    assert eye["name"] == "eye" and header["cameras"][eye["camera"]]["type"] == "perspective"
    shrubs = part_node(header, "shrubs")
    assert [header["nodes"][i]["name"] for i in shrubs["children"]] == ["vegetation"]


def test_two_merges_are_byte_identical(design, tmp_path):
    root, parts, info, data, header = design
    again = merge_glb(parts, tmp_path / "again.glb", extras=EXTRAS, generator="fractscape test",
                      buildings=[HOUSE, SHED])
    assert (tmp_path / "again.glb").read_bytes() == data and again == info


def test_a_single_part_without_any_buffer(tmp_path):
    write_viewpoint(tmp_path / "eye.glb")
    info = merge_glb([("viewpoint", tmp_path / "eye.glb")], tmp_path / "scene.glb", extras={}, generator="g")
    header, binary = read_glb_chunks((tmp_path / "scene.glb").read_bytes())
    assert binary is None and "buffers" not in header and "meshes" not in header
    assert info["meshes"] == info["triangles"] == 0 and info["nodes"] == 2


def test_bin_chunks_are_copied_in_pieces(tmp_path):
    binary = np.arange(4 << 20, dtype=np.uint32).tobytes()                       # 16 MiB
    tree = {"asset": {"version": "2.0"}, "scenes": [{"nodes": []}], "buffers": [{"byteLength": len(binary) - 3}]}
    (tmp_path / "big.glb").write_bytes(raw_glb(tree, binary))
    write_viewpoint(tmp_path / "eye.glb")
    tracemalloc.start()
    try:
        merge_glb([("viewpoint", tmp_path / "eye.glb"), ("big", tmp_path / "big.glb")], tmp_path / "scene.glb",
                  extras={}, generator="g", buildings=[SHED])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 4 << 20                                   # a 1 MiB copy buffer, not the chunk
    header, merged = read_glb_chunks((tmp_path / "scene.glb").read_bytes())
    assert merged[:len(binary) - 3] == binary[:-3] and merged[len(binary) - 3:len(binary)] == b"\0\0\0"
    assert header["bufferViews"][0]["byteOffset"] == len(binary)              # the shed's, on 4 bytes
    length = header["buffers"][0]["byteLength"]
    assert len(merged) == length + (-length % 4)


def test_the_output_cannot_be_a_part(tmp_path):
    write_viewpoint(tmp_path / "eye.glb")
    before = (tmp_path / "eye.glb").read_bytes()
    with pytest.raises(ValueError, match="is also the output"):
        merge_glb([("viewpoint", tmp_path / "eye.glb")], tmp_path / "eye.glb", extras={}, generator="g")
    assert (tmp_path / "eye.glb").read_bytes() == before


# --- buildings --------------------------------------------------------------------------------

def test_buildings_are_closed_outward_prisms_in_the_gltf_frame(design):
    root, parts, info, data, header = design
    merged = trimesh.load(str(root / "scene.glb"), force="scene")
    for building in (HOUSE, SHED):
        mesh = merged.geometry[building["name"]]
        faces = np.asarray(mesh.faces)
        v = np.asarray(mesh.vertices)
        winding = np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]])
        stored = np.asarray(mesh.vertex_normals)[faces[:, 0]]
        # flat shading: each face's stored normal is its winding's unit normal
        assert np.allclose(winding / np.linalg.norm(winding, axis=1, keepdims=True), stored, atol=1e-6)
        closed = trimesh.Trimesh(vertices=v, faces=faces, process=True)          # weld the split vertices
        assert closed.is_watertight and closed.is_winding_consistent
        area = {"house": 7 * 5 + 3 * 3, "shed": 2.5 * 2}[building["name"]]
        assert closed.volume == pytest.approx(area * building["height_m"], rel=1e-6)       # > 0: outward
        lo, hi = closed.bounds
        x, y = np.asarray(building["polygon"]).T
        assert np.allclose(lo, [x.min(), building["base_m"], -y.max()])
        assert np.allclose(hi, [x.max(), building["base_m"] + building["height_m"], -y.min()])
    material = {header["meshes"][i]["primitives"][0]["material"] for i, m in enumerate(header["meshes"])
                if m["name"] in ("house", "shed")}
    assert len(material) == 1 and header["materials"][material.pop()]["name"] == "building"


def test_building_prism_faces_and_either_winding():
    square = [(0, 0), (4, 0), (4, 3), (0, 3)]
    positions, normals, faces = building_prism(square, 2.0, 5.0)
    positions_cw, _, faces_cw = building_prism(square[::-1], 2.0, 5.0)
    assert faces.shape == (12, 3) and positions.dtype == normals.dtype == np.float32
    assert np.array_equal(np.unique(positions, axis=0), np.unique(positions_cw, axis=0))
    # the roof faces +Y, the floor −Y, the south wall (y = 0) +Z
    centres = positions[faces].mean(axis=1)
    n = normals[faces[:, 0]]
    assert np.all(n[np.isclose(centres[:, 1], 7.0)] == [0, 1, 0])
    assert np.all(n[np.isclose(centres[:, 1], 2.0)] == [0, -1, 0])
    assert np.all(n[np.isclose(centres[:, 2], 0.0)] == [0, 0, 1])


@pytest.mark.parametrize("building, message", [
    ({**HOUSE, "height_m": 0.0}, "height_m"),
    ({**HOUSE, "polygon": [(0, 0), (1, 1), (2, 2)]}, "positive area"),
    ({**HOUSE, "polygon": [(0, 0), (2, 2), (2, 0), (0, 2)]}, "simple polygon"),
    ({"name": "x", "polygon": HOUSE["polygon"]}, "missing"),
])
def test_malformed_buildings_are_refused(tmp_path, building, message):
    write_viewpoint(tmp_path / "eye.glb")
    with pytest.raises(ValueError, match=message):
        merge_glb([("viewpoint", tmp_path / "eye.glb")], tmp_path / "s.glb", extras={}, generator="g",
                  buildings=[building])
    assert not (tmp_path / "s.glb").exists()


def test_part_names_and_files_are_checked(tmp_path):
    write_viewpoint(tmp_path / "eye.glb")
    eye = tmp_path / "eye.glb"
    with pytest.raises(ValueError, match="unique"):
        merge_glb([("a", eye), ("a", eye)], tmp_path / "s.glb", extras={}, generator="g")
    with pytest.raises(ValueError, match="reserved"):
        merge_glb([("buildings", eye)], tmp_path / "s.glb", extras={}, generator="g", buildings=[HOUSE])
    (tmp_path / "x.glb").write_bytes(b"not a glb at all, just text")
    with pytest.raises(ValueError, match="not a GLB"):
        merge_glb([("x", tmp_path / "x.glb")], tmp_path / "s.glb", extras={}, generator="g")
    tree = {"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_materials_variants"], "scenes": [{"nodes": []}]}
    (tmp_path / "v.glb").write_bytes(raw_glb(tree))
    with pytest.raises(ValueError, match="KHR_materials_variants"):
        merge_glb([("v", tmp_path / "v.glb")], tmp_path / "s.glb", extras={}, generator="g")
    assert not (tmp_path / "s.glb").exists()
