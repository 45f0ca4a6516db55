"""glTF 2.0 binary (.glb) terrain meshes through trimesh.

Vertices sit at the cell centres in metres, in glTF's frame (X, Y, Z) = (east, up, south)
(docs/site-frame.md), with unit normals, UVs onto the texture maps (u east, v south: glTF's
origin is the image's top-left, which is the site's north-west corner) and a baked albedo
texture as the base colour. ``extras`` go to the scene's extras.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def grid_faces(rows: int, cols: int) -> np.ndarray:
    """Two triangles per grid quad, counter-clockwise seen from above (+Y), as glTF's front faces."""
    r, c = np.mgrid[0:rows - 1, 0:cols - 1]
    a = (r * cols + c).ravel()
    b = a + cols          # the cell south of a
    d = b + 1             # south-east
    e = a + 1             # east
    return np.concatenate([np.stack([a, b, e], axis=1), np.stack([e, b, d], axis=1)]).astype(np.int64)


def terrain_mesh(height: np.ndarray, normals_enu: np.ndarray, cell_size_m: float, albedo_rgb: np.ndarray,
                 *, max_triangles: int | None = None):
    """A trimesh.Trimesh of the terrain, optionally decimated to ``max_triangles``.

    Parameters
    ----------
    height : (rows, cols) metres, row 0 north
    normals_enu : (rows, cols, 3) unit normals (east, north, up)
    albedo_rgb : (rows, cols, 3) uint8 sRGB base colour texture
    """
    import trimesh
    from PIL import Image

    rows, cols = height.shape
    depth_m = rows * cell_size_m
    r, c = np.mgrid[0:rows, 0:cols]
    x = (c + 0.5) * cell_size_m
    y = depth_m - (r + 0.5) * cell_size_m
    vertices = np.stack([x, height, -y], axis=-1).reshape(-1, 3)
    normals = np.stack([normals_enu[..., 0], normals_enu[..., 2], -normals_enu[..., 1]], axis=-1).reshape(-1, 3)
    faces = grid_faces(rows, cols)
    if max_triangles is not None and len(faces) > max_triangles:
        import fast_simplification

        vertices, faces = fast_simplification.simplify(vertices.astype(np.float32), faces.astype(np.int32),
                                                       target_reduction=1.0 - max_triangles / len(faces))
        vertices = vertices.astype(np.float64)
        # normals of the decimated surface: sample the grid's normals under each vertex
        cc = np.clip(np.round(vertices[:, 0] / cell_size_m - 0.5).astype(int), 0, cols - 1)
        rr = np.clip(np.round((depth_m + vertices[:, 2]) / cell_size_m - 0.5).astype(int), 0, rows - 1)
        normals = np.stack([normals_enu[rr, cc, 0], normals_enu[rr, cc, 2], -normals_enu[rr, cc, 1]], axis=-1)
    width_m = cols * cell_size_m
    u = vertices[:, 0] / width_m
    v_gltf = (depth_m + vertices[:, 2]) / depth_m           # 0 at the north edge
    uv = np.stack([u, 1.0 - v_gltf], axis=-1)                # trimesh stores OpenGL-style v (bottom = 0)
    material = trimesh.visual.material.PBRMaterial(
        name="terrain", baseColorTexture=Image.fromarray(np.ascontiguousarray(albedo_rgb, dtype=np.uint8), "RGB"),
        metallicFactor=0.0, roughnessFactor=1.0)
    visual = trimesh.visual.TextureVisuals(uv=uv, material=material)
    return trimesh.Trimesh(vertices=vertices, faces=faces, vertex_normals=normals, visual=visual, process=False)


_ARRAY_BUFFER = 34962
_ELEMENT_ARRAY_BUFFER = 34963


def _finish_tree(generator: str):
    """Post-process trimesh's glTF JSON: name the generator, and give vertex and index buffer
    views their ``target`` (the validator's BUFFER_VIEW_TARGET_MISSING hint)."""
    def finish(tree: dict) -> None:
        tree.setdefault("asset", {})["generator"] = generator
        views = tree.get("bufferViews", [])
        accessors = tree.get("accessors", [])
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


def write_glb(path: str | Path, mesh, *, extras: dict, generator: str = "fractscape") -> None:
    """Write ``mesh`` as a .glb with ``extras`` (JSON-serialisable) on the scene."""
    import trimesh

    scene = trimesh.Scene()
    scene.add_geometry(mesh, node_name="terrain", geom_name="terrain")
    scene.metadata.update(extras)
    data = trimesh.exchange.gltf.export_glb(scene, include_normals=True,
                                            tree_postprocessor=_finish_tree(f"{generator} (via trimesh)"))
    Path(path).write_bytes(data)


def read_glb(path: str | Path):
    """(trimesh.Scene, parsed JSON chunk) of a .glb, for tests and checks."""
    import json
    import struct

    import trimesh

    data = Path(path).read_bytes()
    length = struct.unpack_from("<I", data, 12)[0]
    header = json.loads(data[20:20 + length])
    return trimesh.load(str(path), force="scene"), header
