"""terrain.glb's writer: the stored accessors against the grids, streamed in bounded memory."""

import io
import json
import subprocess
import tracemalloc

import numpy as np
import pytest
from PIL import Image

from fractscape.io import terrain_gltf as gltf
from fractscape.io.glb import read_glb
from fractscape.io.terrain_gltf import grid_faces, terrain_mesh, write_terrain_glb
from fractscape.io.scene_gltf import read_glb_chunks
from tests.conftest import gltf_validator

EXTRAS = {"seed": "5", "config_sha256": "ab" * 32, "frame": "X east, Y up, Z south; metres"}
COMPONENT = {5123: np.uint16, 5125: np.uint32, 5126: np.float32}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}


def grids(rows, cols, cell, seed=0):
    """A smooth surface with its unit normals (east, north, up) and an albedo varying by cell."""
    rng = np.random.default_rng(seed)
    r, c = np.mgrid[0:rows, 0:cols]
    height = 2.0 + np.sin(0.21 * c) * np.cos(0.17 * r) + 0.01 * rng.standard_normal((rows, cols))
    dz_dr, dz_dc = np.gradient(height, cell)
    normals = np.stack([-dz_dc, dz_dr, np.ones_like(height)], axis=-1)       # row index runs south: dy = −dr
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    albedo = rng.integers(0, 256, (rows, cols, 3), dtype=np.uint8)
    return height, normals, albedo


def expected(height, normals, cell):
    """What the file should hold, cell by cell, written out the plain way."""
    rows, cols = height.shape
    positions, texcoords, gl_normals = [], [], []
    for r in range(rows):
        for c in range(cols):
            x, y = (c + 0.5) * cell, rows * cell - (r + 0.5) * cell          # the cell centre, site metres
            positions.append((x, height[r, c], -y))                          # glTF (east, up, south)
            e, n, u = normals[r, c]
            gl_normals.append((e, u, -n))
            texcoords.append(((c + 0.5) / cols, (r + 0.5) / rows))           # v from the north edge
    quads = [(r * cols + c, (r + 1) * cols + c, r * cols + c + 1, (r + 1) * cols + c + 1)
             for r in range(rows - 1) for c in range(cols - 1)]
    triangles = [(a, b, e) for a, b, e, _ in quads] + [(e, b, d) for _, b, e, d in quads]
    return (np.array(positions, np.float32), np.array(gl_normals, np.float32), np.array(texcoords, np.float32),
            np.array(triangles))


def decoded(path):
    """(JSON, {attribute or "indices": array as stored}, PNG bytes) of a one-primitive GLB."""
    tree, binary = read_glb_chunks(path.read_bytes())
    primitive = tree["meshes"][0]["primitives"][0]

    def accessor(i):
        a = tree["accessors"][i]
        view = tree["bufferViews"][a["bufferView"]]
        assert view.get("byteStride") is None
        dtype = np.dtype(COMPONENT[a["componentType"]])
        assert view["byteLength"] == a["count"] * WIDTH[a["type"]] * dtype.itemsize
        return np.frombuffer(binary, dtype.newbyteorder("<"), a["count"] * WIDTH[a["type"]],
                             view["byteOffset"] + a.get("byteOffset", 0)).reshape(a["count"], -1)

    arrays = {name: accessor(i) for name, i in primitive["attributes"].items()}
    arrays["indices"] = accessor(primitive["indices"]).reshape(-1, 3)
    image = tree["bufferViews"][tree["images"][0]["bufferView"]]
    return tree, arrays, binary[image["byteOffset"]:image["byteOffset"] + image["byteLength"]]


def validate(path):
    result = subprocess.run(gltf_validator() + [str(path)], capture_output=True, text=True, timeout=120)
    return json.loads(result.stdout)


@pytest.mark.parametrize("rows, cols, block", [(7, 9, None), (13, 10, 25), (5, 4, 1)])
def test_accessors_hold_the_grids(tmp_path, monkeypatch, rows, cols, block):
    if block is not None:                       # many row blocks, the last one short, or one row each
        monkeypatch.setattr(gltf, "_BLOCK_VERTICES", block)
    cell = 0.5
    height, normals, albedo = grids(rows, cols, cell)
    mesh = terrain_mesh(height, normals, cell, albedo)
    assert (mesh.vertex_count, mesh.triangle_count, mesh.decimated) == (rows * cols, 2 * (rows - 1) * (cols - 1),
                                                                          False)
    size = write_terrain_glb(tmp_path / "t.glb", mesh, extras=EXTRAS, generator="fractscape test")
    assert size == (tmp_path / "t.glb").stat().st_size
    tree, arrays, png = decoded(tmp_path / "t.glb")
    positions, gl_normals, texcoords, triangles = expected(height, normals, cell)
    for name, want in (("POSITION", positions), ("NORMAL", gl_normals), ("TEXCOORD_0", texcoords)):
        assert arrays[name].dtype == np.float32 and np.array_equal(arrays[name], want), name
    assert arrays["indices"].dtype == np.uint16 and np.array_equal(arrays["indices"], triangles)
    assert np.array_equal(grid_faces(rows, cols), triangles)
    accessor = tree["accessors"][tree["meshes"][0]["primitives"][0]["attributes"]["POSITION"]]
    assert accessor["min"] == positions.min(axis=0).tolist() and accessor["max"] == positions.max(axis=0).tolist()
    assert np.array_equal(np.array(Image.open(io.BytesIO(png))), albedo)
    assert tree["scenes"][tree["scene"]]["extras"] == EXTRAS
    assert tree["asset"] == {"version": "2.0", "generator": "fractscape test"}
    assert [n["name"] for n in tree["nodes"]] == ["terrain"] and tree["meshes"][0]["name"] == "terrain"
    assert tree["materials"] == [{"name": "terrain", "pbrMetallicRoughness": {
        "baseColorTexture": {"index": 0}, "metallicFactor": 0.0, "roughnessFactor": 1.0}}]
    assert tree["images"][0]["mimeType"] == "image/png"
    issues = validate(tmp_path / "t.glb")["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]


def test_trimesh_reads_the_same_mesh(tmp_path):
    height, normals, albedo = grids(6, 8, 1.0)
    write_terrain_glb(tmp_path / "t.glb", terrain_mesh(height, normals, 1.0, albedo), extras=EXTRAS)
    scene, _ = read_glb(tmp_path / "t.glb")
    mesh = scene.geometry["terrain"]
    positions, gl_normals, texcoords, triangles = expected(height, normals, 1.0)
    assert np.array_equal(mesh.vertices, positions) and np.array_equal(mesh.faces, triangles)
    np.testing.assert_allclose(mesh.vertex_normals, gl_normals, atol=1e-6)
    np.testing.assert_allclose(mesh.visual.uv, np.c_[texcoords[:, 0], 1.0 - texcoords[:, 1]], atol=1e-7)
    assert np.all(mesh.face_normals[:, 1] > 0)                   # every face looks up


def test_large_grids_index_in_uint32(tmp_path):
    rows, cols, cell = 320, 240, 0.25                             # 76,800 vertices: above uint16
    height, normals, albedo = grids(rows, cols, cell)
    write_terrain_glb(tmp_path / "t.glb", terrain_mesh(height, normals, cell, albedo), extras=EXTRAS)
    tree, arrays, _ = decoded(tmp_path / "t.glb")
    assert arrays["indices"].dtype == np.uint32
    positions, gl_normals, texcoords, triangles = expected(height, normals, cell)
    assert np.array_equal(arrays["POSITION"], positions) and np.array_equal(arrays["NORMAL"], gl_normals)
    assert np.array_equal(arrays["TEXCOORD_0"], texcoords) and np.array_equal(arrays["indices"], triangles)
    issues = validate(tmp_path / "t.glb")["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]


def test_the_writer_streams_in_bounded_memory(tmp_path):
    rows, cols, cell = 800, 500, 0.25                             # a 22 MB BIN chunk
    height, normals, _ = grids(rows, cols, cell)
    albedo = np.zeros((rows, cols, 3), np.uint8)
    mesh = terrain_mesh(height, normals, cell, albedo)
    tracemalloc.start()
    try:
        write_terrain_glb(tmp_path / "t.glb", mesh, extras=EXTRAS)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    tree, _ = read_glb_chunks((tmp_path / "t.glb").read_bytes())
    assert tree["buffers"][0]["byteLength"] > 20 << 20
    assert peak < 3 << 20, peak                                   # a row block or two, not the chunk


def test_decimated_mesh_goes_through_the_same_writer(tmp_path):
    rows, cols, cell = 30, 40, 0.5
    height, normals, albedo = grids(rows, cols, cell)
    mesh = terrain_mesh(height, normals, cell, albedo, max_triangles=400)
    assert mesh.decimated and mesh.triangle_count <= 400 and mesh.vertex_count < rows * cols
    write_terrain_glb(tmp_path / "t.glb", mesh, extras=EXTRAS)
    tree, arrays, png = decoded(tmp_path / "t.glb")
    assert len(arrays["indices"]) == mesh.triangle_count and arrays["indices"].max() < mesh.vertex_count
    p = arrays["POSITION"].astype(np.float64)
    # each vertex takes the normal of the cell under it (of one of the two where it lies on their
    # border: the float32 position may round across it); u, v are its place on the site
    col, row = p[:, 0] / cell - 0.5, (rows * cell + p[:, 2]) / cell - 0.5
    under = np.zeros(len(p), bool)
    for dr in (-1e-4, 1e-4):
        for dc in (-1e-4, 1e-4):
            n = normals[np.clip(np.round(row + dr).astype(int), 0, rows - 1),
                        np.clip(np.round(col + dc).astype(int), 0, cols - 1)]
            under |= np.all(arrays["NORMAL"] == np.stack([n[:, 0], n[:, 2], -n[:, 1]], axis=-1).astype(np.float32),
                            axis=1)
    assert under.all()
    np.testing.assert_allclose(arrays["TEXCOORD_0"], np.c_[p[:, 0] / (cols * cell), 1 + p[:, 2] / (rows * cell)],
                               atol=1e-6)
    assert np.array_equal(np.array(Image.open(io.BytesIO(png))), albedo)
    issues = validate(tmp_path / "t.glb")["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]


def test_a_budget_the_grid_meets_leaves_it_whole():
    height, normals, albedo = grids(4, 5, 1.0)
    mesh = terrain_mesh(height, normals, 1.0, albedo, max_triangles=24)
    assert not mesh.decimated and mesh.triangle_count == 24


@pytest.mark.parametrize("change, message", [
    (lambda h, n, a: (h[:1], n[:1], a[:1]), "rows, cols ≥ 2"),
    (lambda h, n, a: (h, n[:, :-1], a), "expected"),
    (lambda h, n, a: (np.where(h > 2.5, np.nan, h), n, a), "finite"),
    (lambda h, n, a: (h, np.where(n > 0.9, np.inf, n), a), "finite"),
])
def test_malformed_grids_are_refused(change, message):
    height, normals, albedo = change(*grids(5, 6, 1.0))
    with pytest.raises(ValueError, match=message):
        terrain_mesh(height, normals, 1.0, albedo)


def test_extras_that_are_not_json_write_nothing(tmp_path):
    height, normals, albedo = grids(4, 4, 1.0)
    with pytest.raises(ValueError, match="not JSON-serialisable"):
        write_terrain_glb(tmp_path / "t.glb", terrain_mesh(height, normals, 1.0, albedo), extras={"x": float("nan")})
    assert not (tmp_path / "t.glb").exists()
