"""glTF 2.0 binary (.glb) terrain meshes, streamed into the file in row blocks.

Vertices sit at the cell centres in metres, in glTF's frame (X, Y, Z) = (east, up, south)
(docs/site-frame.md), with unit normals, UVs onto the texture maps (u east, v south: glTF's
origin is the image's top-left, which is the site's north-west corner) and a baked albedo
texture as the base colour. ``extras`` go to the scene's extras.

The file is written here, not through trimesh: :func:`terrain_mesh` describes the primitive
(counts, bounds, index type) without building its arrays, and :func:`write_terrain_glb` lays out the
buffer from those lengths, then fills each bufferView with blocks of grid rows made in their
stored types (float32 POSITION, NORMAL and TEXCOORD_0, uint16 or uint32 indices) through
:mod:`.glb`'s chunk writer. So the writer holds a block (about 1 MiB) and the PNG texture, not
the BIN chunk or float64 copies of the grid. A decimated mesh is small by definition and held
whole; it goes through the same writer.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Iterator, NamedTuple

import numpy as np

from .glb import (_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER, _FLOAT, _UNSIGNED_INT, _UNSIGNED_SHORT, _check_json,
                  _Layout, _write_glb)

__all__ = ["MeshArrays", "TerrainMesh", "grid_faces", "terrain_mesh", "write_terrain_glb"]

NAME = "terrain"                  # of the node, the mesh and the material
_BLOCK_VERTICES = 1 << 16         # vertices per row block: 768 KiB of float32 VEC3


def _quad_triangles(first_row: int, end_row: int, cols: int, half: int, dtype) -> np.ndarray:
    """(n, 3) triangles of the grid quads whose north-west vertex is in rows [first_row, end_row):
    ``half`` 0 gives each quad's (a, b, e), 1 its (e, b, d), for a the north-west vertex, b south
    of it, e east of it and d south-east."""
    dtype = np.dtype(dtype)
    # in the index type throughout (every value is below rows · cols): no int64 temporaries
    a = np.arange(first_row, end_row, dtype=dtype)[:, None] * dtype.type(cols) + np.arange(cols - 1, dtype=dtype)
    out = np.empty((*a.shape, 3), dtype)
    if half == 0:
        out[..., 0] = a
        np.add(a, cols, out=out[..., 1])
        np.add(a, 1, out=out[..., 2])
    else:
        np.add(a, 1, out=out[..., 0])
        np.add(a, cols, out=out[..., 1])
        np.add(a, cols + 1, out=out[..., 2])
    return out.reshape(-1, 3)


def grid_faces(rows: int, cols: int, *, dtype=np.int64) -> np.ndarray:
    """Two triangles per grid quad, counter-clockwise seen from above (+Y), as glTF's front faces.

    Parameters
    ----------
    rows, cols : int
        Grid shape in vertices (cells), row 0 north; each ≥ 2.
    dtype : numpy dtype, optional
        Index type of the result (every index is below ``rows * cols``).

    Returns
    -------
    (2 (rows − 1)(cols − 1), 3) array of ``dtype``
        Vertex indices of the triangles; vertex ``r * cols + c`` is cell (r, c).

    Notes
    -----
    The triangles are every quad's north-west half (a, b, e) in row-major order, then every
    quad's south-east half (e, b, d), for a the quad's north-west vertex, b south of it, e
    east of it and d south-east: the order terrain.glb stores them in.
    """
    return np.concatenate([_quad_triangles(0, rows - 1, cols, half, dtype) for half in (0, 1)])


def _texcoords(x_m: np.ndarray, z_m: np.ndarray, width_m: float, depth_m: float) -> tuple[np.ndarray, np.ndarray]:
    """glTF (u, v) of glTF positions: u east over the width, v from the north edge (Z = −depth) south."""
    return x_m / width_m, (depth_m + z_m) / depth_m


def _gltf_normals(normals_enu: np.ndarray, out: np.ndarray) -> np.ndarray:
    """(east, north, up) normals into ``out`` as glTF's (east, up, south), cast to out's type."""
    out[..., 0] = normals_enu[..., 0]
    out[..., 1] = normals_enu[..., 2]
    np.negative(normals_enu[..., 1], out=out[..., 2])
    return out


class MeshArrays(NamedTuple):
    """A mesh held whole in its stored types (a decimated terrain: small by definition)."""

    positions: np.ndarray       # (v, 3) float32
    normals: np.ndarray         # (v, 3) float32
    texcoords: np.ndarray       # (v, 2) float32
    indices: np.ndarray         # (f, 3) int64


class TerrainMesh:
    """The terrain's one glTF primitive as terrain.glb stores it, made in pieces when written.

    Made by :func:`terrain_mesh`. The full grid is described, not built: :meth:`positions`,
    :meth:`normals`, :meth:`texcoords` and :meth:`indices` make it in blocks of rows, in the
    stored types, when :func:`write_terrain_glb` asks. A decimated mesh is held as :class:`MeshArrays`
    and yielded whole.

    Attributes
    ----------
    vertex_count, triangle_count : int
    decimated : bool
        Fewer triangles than the grid's 2 (rows − 1)(cols − 1).
    index_dtype : numpy.dtype
        ``<u2`` where every vertex index is below 65535 (glTF reserves the largest value of the
        type), else ``<u4``.
    position_min, position_max : list of float
        POSITION's bounds, the float32 values stored (the accessor's required min and max).
    """

    def __init__(self, height: np.ndarray, normals_enu: np.ndarray, cell_size_m: float, albedo_rgb: np.ndarray,
                 *, held: MeshArrays | None = None) -> None:
        self.height, self.normals_enu, self.albedo_rgb = height, normals_enu, albedo_rgb
        self.cell_size_m = float(cell_size_m)
        rows, cols = height.shape
        self.width_m, self.depth_m = cols * self.cell_size_m, rows * self.cell_size_m
        # glTF X of each column and Z of each row, float64, as every vertex of the grid has them
        self._x = (np.arange(cols) + 0.5) * self.cell_size_m
        self._z = -(self.depth_m - (np.arange(rows) + 0.5) * self.cell_size_m)
        self._held = held
        if held is None:
            self.vertex_count, self.triangle_count = rows * cols, 2 * (rows - 1) * (cols - 1)
            # float32 rounding is monotonic: the bounds of the cast values are the cast bounds
            x, z = self._x.astype(np.float32), self._z.astype(np.float32)
            y = np.array([height.min(), height.max()]).astype(np.float32)
            self.position_min = [float(x.min()), float(y[0]), float(z.min())]
            self.position_max = [float(x.max()), float(y[1]), float(z.max())]
        else:
            self.vertex_count, self.triangle_count = len(held.positions), len(held.indices)
            self.position_min = held.positions.min(axis=0).astype(float).tolist()
            self.position_max = held.positions.max(axis=0).astype(float).tolist()
        self.decimated = self.triangle_count < 2 * (rows - 1) * (cols - 1)
        self.index_dtype = np.dtype("<u2" if self.vertex_count <= 0xFFFF else "<u4")

    # Each attribute comes in pieces of whole rows of vertices (or of quads), each piece in one
    # buffer that the next reuses: write or copy a piece before asking for the next.

    def _blocks(self, width: int) -> Iterator[tuple[int, int, np.ndarray]]:
        """(first row, end row, a float32 (end − first, cols, width) buffer) of each row block."""
        rows, cols = self.height.shape
        step = max(1, _BLOCK_VERTICES // cols)
        block = np.empty((min(step, rows), cols, width), "<f4")
        for first in range(0, rows, step):
            end = min(rows, first + step)
            yield first, end, block[:end - first]

    def positions(self) -> Iterator[np.ndarray]:
        """POSITION: (n, 3) float32 pieces, vertex ``r * cols + c`` at the centre of cell (r, c)."""
        if self._held is not None:
            yield self._held.positions
            return
        x, z = self._x.astype("<f4"), self._z.astype("<f4")
        for first, end, out in self._blocks(3):
            out[..., 0] = x
            out[..., 1] = self.height[first:end]
            out[..., 2] = z[first:end, None]
            yield out.reshape(-1, 3)

    def normals(self) -> Iterator[np.ndarray]:
        """NORMAL: (n, 3) float32 pieces."""
        if self._held is not None:
            yield self._held.normals
            return
        for first, end, out in self._blocks(3):
            yield _gltf_normals(self.normals_enu[first:end], out).reshape(-1, 3)

    def texcoords(self) -> Iterator[np.ndarray]:
        """TEXCOORD_0: (n, 2) float32 pieces."""
        if self._held is not None:
            yield self._held.texcoords
            return
        u, v = (t.astype("<f4") for t in _texcoords(self._x, self._z, self.width_m, self.depth_m))
        for first, end, out in self._blocks(2):
            out[..., 0] = u
            out[..., 1] = v[first:end, None]
            yield out.reshape(-1, 2)

    def indices(self) -> Iterator[np.ndarray]:
        """The triangles as (n, 3) pieces of :attr:`index_dtype`, in :func:`grid_faces`' order."""
        if self._held is not None:
            yield self._held.indices.astype(self.index_dtype)
            return
        rows, cols = self.height.shape
        step = max(1, _BLOCK_VERTICES // cols)
        for half in (0, 1):
            for first in range(0, rows - 1, step):
                yield _quad_triangles(first, min(rows - 1, first + step), cols, half, self.index_dtype)

    def texture_png(self) -> bytes:
        """The albedo as PNG bytes (Pillow's default settings, as trimesh's exporter wrote it)."""
        from PIL import Image

        with io.BytesIO() as stream:
            Image.fromarray(np.ascontiguousarray(self.albedo_rgb, dtype=np.uint8)).save(stream, format="png")
            return stream.getvalue()


def terrain_mesh(height: np.ndarray, normals_enu: np.ndarray, cell_size_m: float, albedo_rgb: np.ndarray,
                 *, max_triangles: int | None = None) -> TerrainMesh:
    """The terrain's glTF primitive, optionally decimated to ``max_triangles``.

    Parameters
    ----------
    height : (rows, cols) float64
        Metres, row 0 north; rows, cols ≥ 2.
    normals_enu : (rows, cols, 3) float64
        Unit normals (east, north, up), stored as they are (cast to float32).
    cell_size_m : float
    albedo_rgb : (rows, cols, 3) uint8
        sRGB base colour texture, row 0 north.
    max_triangles : int, optional
        Where the grid's 2 (rows − 1)(cols − 1) triangles are more, decimate the surface with
        fast_simplification (quadric error); each vertex left takes the normal of the grid cell
        under it. Decimation may stop above the budget (compare ``triangle_count``).

    Returns
    -------
    TerrainMesh
        Nothing is built for the full grid; its arrays are made when it is written.

    Raises
    ------
    ValueError
        For shapes that disagree, a grid under 2 × 2 cells or with more vertices than uint32
        indices reach, or heights or normals that are not finite.
    """
    height = np.asarray(height)
    rows, cols = height.shape if height.ndim == 2 else (0, 0)
    if height.ndim != 2 or rows < 2 or cols < 2:
        raise ValueError(f"height: expected (rows, cols) with rows, cols ≥ 2, got shape {height.shape}")
    if np.shape(normals_enu) != (rows, cols, 3) or np.shape(albedo_rgb) != (rows, cols, 3):
        raise ValueError(f"normals_enu and albedo_rgb: expected ({rows}, {cols}, 3), "
                         f"got {np.shape(normals_enu)} and {np.shape(albedo_rgb)}")
    if rows * cols > 0xFFFFFFFF:
        raise ValueError(f"{rows} × {cols} vertices are more than uint32 indices reach")
    # the sums are NaN or infinite exactly where some value is, without a mask the grid's size
    if not (np.isfinite(height.sum()) and np.isfinite(np.sum(normals_enu))):
        raise ValueError("height and normals_enu must be finite")
    mesh = TerrainMesh(height, normals_enu, cell_size_m, albedo_rgb)
    if max_triangles is None or mesh.triangle_count <= max_triangles:
        return mesh
    import fast_simplification

    vertices = np.empty((mesh.vertex_count, 3), np.float32)    # the simplifier needs the whole grid
    start = 0
    for piece in mesh.positions():                              # (each piece is reused by the next)
        vertices[start:start + len(piece)] = piece
        start += len(piece)
    vertices, faces = fast_simplification.simplify(vertices, grid_faces(rows, cols, dtype=np.int32),
                                                   target_reduction=1.0 - max_triangles / mesh.triangle_count)
    vertices = np.asarray(vertices, dtype=np.float64)
    # normals and UVs from the simplifier's float64 vertices: each vertex takes the normal of the
    # grid cell under it, and its place on the site as (u, v)
    cc = np.clip(np.round(vertices[:, 0] / mesh.cell_size_m - 0.5).astype(int), 0, cols - 1)
    rr = np.clip(np.round((mesh.depth_m + vertices[:, 2]) / mesh.cell_size_m - 0.5).astype(int), 0, rows - 1)
    normals = _gltf_normals(np.asarray(normals_enu)[rr, cc], np.empty((len(vertices), 3), "<f4"))
    texcoords = np.stack(_texcoords(vertices[:, 0], vertices[:, 2], mesh.width_m, mesh.depth_m), axis=-1)
    return TerrainMesh(height, normals_enu, cell_size_m, albedo_rgb,
                       held=MeshArrays(np.ascontiguousarray(vertices, dtype="<f4"), normals, texcoords.astype("<f4"),
                                       np.ascontiguousarray(faces, dtype=np.int64)))


def write_terrain_glb(path: str | Path, mesh: TerrainMesh, *, extras: dict, generator: str = "fractscape") -> int:
    """Write ``mesh`` as a .glb with ``extras`` (JSON-serialisable) on the scene; the file's size.

    Parameters
    ----------
    path : str or pathlib.Path
        The .glb file to write.
    mesh : TerrainMesh
        The primitive, from :func:`terrain_mesh`.
    extras : dict
        JSON-serialisable (no NaN) metadata for the scene's ``extras``; left out when empty.
    generator : str, optional
        The ``asset.generator`` string.

    Returns
    -------
    int
        The file's size in bytes.

    Raises
    ------
    ValueError
        If ``extras`` is not a dict that can be written as JSON.

    Notes
    -----
    One node and one mesh ``terrain`` of one primitive (POSITION with its bounds, NORMAL,
    TEXCOORD_0, indices, triangles), a PBR material ``terrain`` (metallic 0, roughness 1, the
    albedo as base colour texture, an embedded PNG). The BIN chunk's length is known from the
    counts before anything is written, so its bytes go to the file a block at a time.
    """
    _check_json("extras", extras)
    png = mesh.texture_png()
    n, index_type = mesh.vertex_count, mesh.index_dtype
    # the BIN chunk: POSITION, NORMAL, TEXCOORD_0, indices, the PNG
    layout = _Layout()
    accessors = [
        {"bufferView": layout.add(12 * n, mesh.positions(), _ARRAY_BUFFER), "componentType": _FLOAT, "count": n,
         "type": "VEC3", "min": mesh.position_min, "max": mesh.position_max},
        {"bufferView": layout.add(12 * n, mesh.normals(), _ARRAY_BUFFER), "componentType": _FLOAT, "count": n,
         "type": "VEC3"},
        {"bufferView": layout.add(8 * n, mesh.texcoords(), _ARRAY_BUFFER), "componentType": _FLOAT, "count": n,
         "type": "VEC2"},
        {"bufferView": layout.add(3 * index_type.itemsize * mesh.triangle_count, mesh.indices(),
                                  _ELEMENT_ARRAY_BUFFER),
         "componentType": _UNSIGNED_SHORT if index_type.itemsize == 2 else _UNSIGNED_INT,
         "count": 3 * mesh.triangle_count, "type": "SCALAR"},
    ]
    image_view = layout.add(len(png), (png,))
    scene = {"nodes": [0]}
    if extras:
        scene["extras"] = extras
    tree = {
        "asset": {"version": "2.0", "generator": str(generator)},
        "scene": 0,
        "scenes": [scene],
        "nodes": [{"name": NAME, "mesh": 0}],
        "meshes": [{"name": NAME, "primitives": [{
            "attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0, "mode": 4}]}],
        "materials": [{"name": NAME, "pbrMetallicRoughness": {
            "baseColorTexture": {"index": 0}, "metallicFactor": 0.0, "roughnessFactor": 1.0}}],
        "textures": [{"source": 0}],
        "images": [{"bufferView": image_view, "mimeType": "image/png"}],
        "accessors": accessors,
        "bufferViews": layout.views,
        "buffers": [{"byteLength": layout.length}],
    }
    return _write_glb(Path(path), tree, layout.pieces(), layout.length)

