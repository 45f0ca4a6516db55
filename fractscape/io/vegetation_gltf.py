"""glTF 2.0 binary (.glb) vegetation: one mesh per plant variant, one node per plant.

A variant's geometry (tapered bark tubes and leaf cards, vertex-coloured) is stored once as a
glTF mesh; every plant is a node under a parent node ``vegetation`` that references its
variant's mesh with a translation and a yaw (plain scene-graph instancing, no
EXT_mesh_gpu_instancing, so every glTF viewer shows it). Vertices and node transforms are in
glTF's frame (X, Y, Z) = (east, up, south), metres (docs/site-frame.md).

The GLB is written here, not through a trimesh.Scene: each variant's buffers are made in their
stored types (:class:`MeshBuffers`) and only the distinct ones are kept, then streamed into the
file by :mod:`.glb`'s chunk writer, so the writer holds about the BIN chunk's size and leaves no
reference cycles behind.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..site.frame import SiteGrid
from .glb import (FRAME, _ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER, _FLOAT, _UNSIGNED_BYTE, _UNSIGNED_INT, _check_json,
                  _SharedViews, _write_glb)

__all__ = ["MeshBuffers", "plant_buffers", "plant_mesh", "write_vegetation_glb"]

PARENT_NODE = "vegetation"


def _rows(name: str, value, width: int | None) -> np.ndarray:
    array = np.asarray(value, dtype=np.float64)
    if array.size == 0 and width:
        array = array.reshape(0, width)        # an empty list stands for no rows
    shape_ok = array.ndim == 2 and array.shape[1] == width if width else array.ndim == 1
    if not shape_ok:
        raise ValueError(f"{name}: expected shape ({'n, ' + str(width) if width else 'n,'}), got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: values must be finite")
    return array


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _rgba_u8(name: str, rgb_linear) -> np.ndarray:
    rgb = np.asarray(rgb_linear, dtype=np.float64)
    if rgb.shape != (3,) or not np.all((rgb >= 0.0) & (rgb <= 1.0)):
        raise ValueError(f"{name}: expected 3 linear RGB values in [0, 1], got {rgb_linear!r}")
    # glTF's COLOR_0 is linear: store the linear values themselves, no sRGB encoding
    return np.append(np.round(255.0 * rgb), 255).astype(np.uint8)


def _tubes(start, end, r0, r1, sides):
    """Side walls of tapered tubes, ENU: vertices (n·2·sides, 3), normals, faces (n·2·sides, 3)."""
    axis = end - start
    length = np.linalg.norm(axis, axis=1)
    keep = length > 1e-9 * np.maximum(1.0, np.abs(start).max(axis=1))   # zero-length: no tube
    start, end, r0, r1, length = start[keep], end[keep], r0[keep], r1[keep], length[keep]
    n = len(start)
    t = (end - start) / length[:, None]
    # a frame (u, v, t), right-handed, from whichever of east or north is further from the axis
    helper = np.where((np.abs(t[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    u = _unit(np.cross(t, helper))
    v = np.cross(t, u)
    theta = 2.0 * np.pi * np.arange(sides) / sides
    radial = np.cos(theta)[None, :, None] * u[:, None, :] + np.sin(theta)[None, :, None] * v[:, None, :]
    # the cone's true normal leans along the axis by the taper: n ∝ radial + (r0 − r1)/L · t
    normal = _unit(radial + ((r0 - r1) / length)[:, None, None] * t[:, None, :])
    ring0 = start[:, None, :] + r0[:, None, None] * radial
    ring1 = end[:, None, :] + r1[:, None, None] * radial
    vertices = np.concatenate([ring0, ring1], axis=1).reshape(-1, 3)         # (n, 2·sides, 3)
    normals = np.concatenate([normal, normal], axis=1).reshape(-1, 3)
    base = (2 * sides * np.arange(n))[:, None]
    k = np.arange(sides)[None, :]
    a, b = base + k, base + (k + 1) % sides            # start ring, going counter-clockwise about t
    c, d = b + sides, a + sides                        # end ring above b and a
    faces = np.concatenate([np.stack([a, b, c], axis=-1), np.stack([a, c, d], axis=-1)], axis=1)
    return vertices, normals, faces.reshape(-1, 3)


def _leaves(pos, direction, up, size_m):
    """Leaf cards, ENU: vertices (m·4, 3), normals, faces (m·2, 3)."""
    across = np.cross(direction, up)
    width = np.linalg.norm(across, axis=1)
    if np.any(width < 1e-9) or np.any(np.linalg.norm(direction, axis=1) < 1e-9):
        raise ValueError("leaf_dir must be non-zero and not parallel to leaf_up")
    across = across / width[:, None]
    along = _unit(direction)
    half = 0.5 * size_m * across
    tip = pos + size_m * along
    vertices = np.stack([pos - half, pos + half, tip + half, tip - half], axis=1).reshape(-1, 3)
    # the card's own normal, across × along (= leaf_up where leaf_up ⟂ leaf_dir), so the
    # faces are counter-clockwise seen from the side leaf_up points to
    normal = np.cross(across, along)
    normals = np.repeat(normal, 4, axis=0)
    q = 4 * np.arange(len(pos))[:, None]
    faces = np.concatenate([q + [0, 1, 2], q + [0, 2, 3]], axis=1).reshape(-1, 3)
    return vertices, normals, faces


def _plant_geometry(seg_start, seg_end, radius_start, radius_end, leaf_pos, leaf_dir, leaf_up, *,
                    leaf_size_m: float, bark_rgb_linear, leaf_rgb_linear, sides: int):
    """plant_mesh's arrays, checked: vertices and normals (v, 3) float64 in glTF's frame, faces
    (f, 3) int64, colours (v, 4) uint8."""
    seg_start, seg_end = _rows("seg_start", seg_start, 3), _rows("seg_end", seg_end, 3)
    r0, r1 = _rows("radius_start", radius_start, None), _rows("radius_end", radius_end, None)
    leaf_pos, leaf_dir, leaf_up = (_rows(n, a, 3) for n, a in
                                   (("leaf_pos", leaf_pos), ("leaf_dir", leaf_dir), ("leaf_up", leaf_up)))
    if not len(seg_start) == len(seg_end) == len(r0) == len(r1):
        raise ValueError("seg_start, seg_end, radius_start and radius_end must have the same length")
    if not len(leaf_pos) == len(leaf_dir) == len(leaf_up):
        raise ValueError("leaf_pos, leaf_dir and leaf_up must have the same length")
    if len(seg_start) == 0 and len(leaf_pos) == 0:
        raise ValueError("a plant needs at least one segment or one leaf")
    if np.any(r0 < 0) or np.any(r1 < 0):
        raise ValueError("radius_start and radius_end must be ≥ 0")
    if int(sides) != sides or sides < 3:
        raise ValueError(f"sides: expected an int ≥ 3, got {sides!r}")
    if len(leaf_pos) and not (np.isfinite(leaf_size_m) and leaf_size_m > 0):
        raise ValueError(f"leaf_size_m: expected > 0, got {leaf_size_m!r}")
    bark, leaf = _rgba_u8("bark_rgb_linear", bark_rgb_linear), _rgba_u8("leaf_rgb_linear", leaf_rgb_linear)

    tube_v, tube_n, tube_f = _tubes(seg_start, seg_end, r0, r1, int(sides))
    leaf_v, leaf_n, leaf_f = _leaves(leaf_pos, leaf_dir, leaf_up, float(leaf_size_m))
    if len(tube_f) == 0 and len(leaf_f) == 0:
        raise ValueError("every segment has zero length and there are no leaves")
    vertices = np.concatenate([tube_v, leaf_v])
    normals = np.concatenate([tube_n, leaf_n])
    faces = np.concatenate([tube_f, leaf_f + len(tube_v)]).astype(np.int64)
    colours = np.concatenate([np.tile(bark, (len(tube_v), 1)), np.tile(leaf, (len(leaf_v), 1))])
    # ENU → glTF is a proper rotation, so it keeps the winding and applies to normals as is
    to_gltf = lambda p: SiteGrid.to_gltf(p[:, 0], p[:, 1], p[:, 2])   # noqa: E731
    return to_gltf(vertices), to_gltf(normals), faces, colours


def plant_mesh(seg_start, seg_end, radius_start, radius_end, leaf_pos, leaf_dir, leaf_up, *,
               leaf_size_m: float, bark_rgb_linear, leaf_rgb_linear, sides: int = 6) -> "trimesh.Trimesh":
    """One plant's mesh: a tapered tube per branch segment and a square card per leaf.

    Parameters
    ----------
    seg_start, seg_end : (n, 3) float64
        Segment ends, metres, in the plant's frame (x east, y north, z up; base at the origin).
    radius_start, radius_end : (n,) float64
        Tube radius at each end, metres, ≥ 0.
    leaf_pos : (m, 3) float64
        Middle of each leaf card's base edge, same frame.
    leaf_dir, leaf_up : (m, 3) float64
        Direction the leaf points along, and the card's normal (unit vectors).
    leaf_size_m : float
        Side of the square leaf card, metres.
    bark_rgb_linear, leaf_rgb_linear : (3,) float in [0, 1]
        Linear RGB of tube and leaf vertices (stored as uint8 round(255·v), no sRGB encoding).
    sides : int
        Vertices in each tube ring, ≥ 3.

    Returns
    -------
    trimesh.Trimesh
        Vertices in glTF's frame (X, Y, Z) = (east, up, south), counter-clockwise faces seen
        from outside, unit vertex normals (tube: the cone's outward normal; leaf: the card
        normal), vertex colours. Tubes have side walls only (no caps); zero-length segments
        are left out.

    Raises
    ------
    ValueError
        Where there are neither segments nor leaves, or the inputs are malformed.
    """
    import trimesh

    vertices, normals, faces, colours = _plant_geometry(
        seg_start, seg_end, radius_start, radius_end, leaf_pos, leaf_dir, leaf_up, leaf_size_m=leaf_size_m,
        bark_rgb_linear=bark_rgb_linear, leaf_rgb_linear=leaf_rgb_linear, sides=sides)
    return trimesh.Trimesh(vertices=vertices, faces=faces, vertex_normals=normals,
                           visual=trimesh.visual.ColorVisuals(vertex_colors=colours), process=False)


class MeshBuffers(NamedTuple):
    """A triangle mesh as the .glb stores it (one primitive), each array in its glTF type.

    Attributes
    ----------
    positions : (v, 3) float32
        POSITION, glTF's frame, metres.
    normals : (v, 3) float32
        NORMAL, unit.
    colours : (v, 4) uint8
        COLOR_0, linear RGBA (a normalized accessor).
    indices : (f, 3) uint32
        Triangles, counter-clockwise seen from the front.
    """

    positions: np.ndarray
    normals: np.ndarray
    colours: np.ndarray
    indices: np.ndarray

    @classmethod
    def from_arrays(cls, vertices, normals, faces, colours) -> "MeshBuffers":
        """Cast float64 vertices and normals, integer faces and uint8 colours to the stored types.

        The normals are made unit by trimesh.util.unitize before they are rounded, as trimesh's
        glTF exporter (``unitize_normals=True``) did, so the stored bytes are those it wrote.
        """
        from trimesh.util import unitize

        return cls(np.ascontiguousarray(vertices, dtype="<f4"), np.ascontiguousarray(unitize(normals), dtype="<f4"),
                   np.ascontiguousarray(colours, dtype=np.uint8), np.ascontiguousarray(faces, dtype="<u4"))

    @classmethod
    def from_trimesh(cls, mesh) -> "MeshBuffers":
        """The buffers of a trimesh.Trimesh with vertex colours (as :func:`plant_mesh` makes)."""
        return cls.from_arrays(mesh.vertices, mesh.vertex_normals, mesh.faces, mesh.visual.vertex_colors)


def plant_buffers(seg_start, seg_end, radius_start, radius_end, leaf_pos, leaf_dir, leaf_up, *,
                  leaf_size_m: float, bark_rgb_linear, leaf_rgb_linear, sides: int = 6) -> MeshBuffers:
    """:func:`plant_mesh`'s geometry as the .glb stores it, without a trimesh.Trimesh.

    Same parameters, checks and geometry as :func:`plant_mesh`.

    Parameters
    ----------
    seg_start, seg_end : (n, 3) float64 array
        Segment ends, metres, in the plant's frame (x east, y north, z up; base at the origin).
    radius_start, radius_end : (n,) float64 array
        Tube radius at each end, metres, ≥ 0.
    leaf_pos : (m, 3) float64 array
        Middle of each leaf card's base edge, same frame.
    leaf_dir, leaf_up : (m, 3) float64 array
        Direction the leaf points along, and the card's normal (unit vectors).
    leaf_size_m : float
        Side of the square leaf card, metres.
    bark_rgb_linear, leaf_rgb_linear : (3,) float in [0, 1]
        Linear RGB of tube and leaf vertices (stored as uint8 round(255·v), no sRGB encoding).
    sides : int, optional
        Vertices in each tube ring, ≥ 3.

    Returns
    -------
    MeshBuffers
        Float32 positions (glTF's frame, metres) and unit normals, uint8 colours and uint32
        indices, as :func:`plant_mesh`'s mesh has them (normals made unit before rounding).

    Raises
    ------
    ValueError
        Where there are neither segments nor leaves, or the inputs are malformed.

    Notes
    -----
    The float64 arrays are cast to :class:`MeshBuffers` and dropped, so a variant costs its
    stored bytes (28 per vertex, 12 per triangle) and leaves no reference cycles.
    """
    return MeshBuffers.from_arrays(*_plant_geometry(
        seg_start, seg_end, radius_start, radius_end, leaf_pos, leaf_dir, leaf_up, leaf_size_m=leaf_size_m,
        bark_rgb_linear=bark_rgb_linear, leaf_rgb_linear=leaf_rgb_linear, sides=sides))


def _plant_matrices(position_m: np.ndarray, yaw_rad: np.ndarray) -> np.ndarray:
    """(k, 4, 4) glTF node matrices: rotation by yaw about +Y, then translation to (x, z, −y).

    A rotation by yaw counter-clockwise seen from above (east towards north) is a rotation by
    +yaw about glTF's +Y (up): local +X goes to (cos yaw, 0, −sin yaw), i.e. ENU (cos, sin, 0).
    """
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    m = np.zeros((len(yaw_rad), 4, 4))
    m[:, 0, 0], m[:, 0, 2] = c, s
    m[:, 1, 1] = 1.0
    m[:, 2, 0], m[:, 2, 2] = -s, c
    m[:, :3, 3] = SiteGrid.to_gltf(position_m[:, 0], position_m[:, 1], position_m[:, 2])
    m[:, 3, 3] = 1.0
    return m


def _material(variant: dict) -> dict:
    material = variant["material"]
    return {
        "name": str(material["name"]),
        # white base colour factor: the vertex colours (COLOR_0) are the base colour
        "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
                                 "roughnessFactor": float(material["roughness"])},
        "doubleSided": bool(material["double_sided"]),
    }


def _accessor(attribute: str, view: int, array: np.ndarray) -> dict:
    """The accessor of one stored array, with its min and max (required for POSITION, kept for all).

    Keys are in the order trimesh's exporter wrote them, so the JSON text (and scene.glb, which
    copies it) did not change when this writer stopped going through trimesh.
    """
    if attribute == "indices":
        flat = array.reshape(-1)
        return {"componentType": _UNSIGNED_INT, "type": "SCALAR", "bufferView": view, "count": int(flat.size),
                "max": [int(flat.max())], "min": [int(flat.min())]}
    hi, lo = array.max(axis=0).tolist(), array.min(axis=0).tolist()
    if attribute == "POSITION":
        return {"componentType": _FLOAT, "type": "VEC3", "byteOffset": 0, "bufferView": view, "count": len(array),
                "max": hi, "min": lo}
    if attribute == "COLOR_0":
        return {"componentType": _UNSIGNED_BYTE, "normalized": True, "type": "VEC4", "byteOffset": 0,
                "bufferView": view, "count": len(array), "max": hi, "min": lo}
    return {"componentType": _FLOAT, "count": len(array), "type": "VEC3", "byteOffset": 0, "bufferView": view,
            "max": hi, "min": lo}


class _Buffers(_SharedViews):
    """The distinct arrays of a GLB's one buffer, in order, with their accessors.

    Arrays with the same bytes and target share one bufferView, and the same attribute over the
    same view shares one accessor: variants of a species share their indices and colours (C's 151
    meshes store 5 index arrays and 17 colour arrays). Bytes are told apart by BLAKE2b digests.
    """

    def add(self, attribute: str, array: np.ndarray) -> int:
        """The accessor of ``array`` (C-contiguous, little-endian), stored where its bytes are new."""
        target = _ELEMENT_ARRAY_BUFFER if attribute == "indices" else _ARRAY_BUFFER
        # one view per attribute: two attributes of a primitive may not share a view without a
        # byteStride (the validator's MESH_PRIMITIVE_ACCESSOR_WITHOUT_BYTESTRIDE), even with equal bytes
        key = (attribute, hashlib.blake2b(memoryview(array).cast("B")).digest())
        view = self.view(key, array.nbytes, (array,), target)
        return self.accessor((attribute, view), lambda: _accessor(attribute, view, array))


def _stored(name: str, mesh) -> MeshBuffers:
    """A variant's mesh as MeshBuffers in the stored types (C order, little-endian), checked."""
    if not isinstance(mesh, MeshBuffers):
        mesh = MeshBuffers.from_trimesh(mesh)
    indices = np.asarray(mesh.indices)
    if indices.size and (not np.issubdtype(indices.dtype, np.integer) or indices.min() < 0
                         or indices.max() >= len(mesh.positions)):
        raise ValueError(f"variant {name!r}: indices must be integers in [0, {len(mesh.positions)})")
    mesh = MeshBuffers(*(np.ascontiguousarray(array, dtype=dtype) for array, dtype in
                         zip(mesh, ("<f4", "<f4", np.uint8, "<u4"))))
    v = len(mesh.positions)
    if (mesh.positions.shape, mesh.normals.shape, mesh.colours.shape) != ((v, 3), (v, 3), (v, 4)) \
            or mesh.indices.ndim != 2 or mesh.indices.shape[1] != 3:
        raise ValueError(f"variant {name!r}: expected positions and normals (v, 3), colours (v, 4) and "
                         "indices (f, 3)")
    if len(mesh.indices) == 0:
        raise ValueError(f"variant {name!r}: the mesh has no faces")
    if not (np.all(np.isfinite(mesh.positions)) and np.all(np.isfinite(mesh.normals))):
        raise ValueError(f"variant {name!r}: positions and normals must be finite")
    return mesh


def _check_plants(plants: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str], list[dict]]:
    """(variant index, position_m, yaw_rad, node names, node extras) of the plant table, checked."""
    index = np.asarray(plants["variant"])
    k = len(index)
    if index.shape != (k,) or (k and not np.issubdtype(index.dtype, np.integer)):
        raise ValueError(f"plants['variant']: expected (k,) int, got {index.dtype} {index.shape}")
    position = np.asarray(plants["position_m"], dtype=np.float64)
    if k == 0:
        position = position.reshape(0, 3)
    yaw = np.asarray(plants["yaw_rad"], dtype=np.float64)
    if position.shape != (k, 3) or yaw.shape != (k,):
        raise ValueError(f"plants: expected position_m ({k}, 3) and yaw_rad ({k},), "
                         f"got {position.shape} and {yaw.shape}")
    if not (np.all(np.isfinite(position)) and np.all(np.isfinite(yaw))):
        raise ValueError("plants: position_m and yaw_rad must be finite")
    node_names = [str(name) for name in plants["name"]]
    plant_extras = list(plants.get("extras") or [{}] * k)
    if len(node_names) != k or len(plant_extras) != k:
        raise ValueError(f"plants: expected {k} names and extras")
    if len(set(node_names)) != k:
        raise ValueError("plants['name']: node names must be unique")
    if PARENT_NODE in node_names:
        raise ValueError(f"plants['name']: {PARENT_NODE!r} is a reserved node name")
    for name, node_extras in zip(node_names, plant_extras):
        _check_json(f"plant {name!r} extras", node_extras)
    return index, position, yaw, node_names, plant_extras


def write_vegetation_glb(path, variants, plants, *, extras: dict, generator: str = "fractscape") -> dict:
    """Write plants as instances of variant meshes to a .glb.

    Parameters
    ----------
    path : str or Path
    variants : iterable of dict
        ``{"name": str, "mesh": MeshBuffers (from plant_buffers) or trimesh.Trimesh (glTF frame,
        from plant_mesh), "material": {"name": str, "roughness": float, "double_sided": bool},
        "extras": dict}``. Names are unique; variants whose material names agree share one glTF
        material (and must agree on it). Read once, in order: a generator that makes each
        variant's mesh when asked keeps only the buffers stored (distinct ones) alive.
    plants : dict of arrays
        ``"variant"`` (k,) int index into ``variants``; ``"position_m"`` (k, 3) float, site
        metres (x east, y north, z up = terrain height at the base); ``"yaw_rad"`` (k,) float,
        counter-clockwise seen from above; ``"name"`` k unique str; optional ``"extras"`` k dicts.
    extras : dict
        JSON-serialisable; stored on the glTF scene.
    generator : str
        ``asset.generator``.

    Returns
    -------
    dict
        ``meshes``, ``nodes`` (plants), ``vertices`` and ``triangles`` stored (counting every
        variant, shared buffers included), ``instanced_triangles`` (counting every plant) and
        ``frame``.

    Notes
    -----
    Each variant is one mesh of one primitive (POSITION, COLOR_0, NORMAL, indices; trimesh
    reads it back as one geometry); each plant is a node with the yaw-and-translation matrix
    (left out where it is the identity, glTF's default). Nothing is written where a check fails.
    """
    _check_json("extras", extras)
    index, position, yaw, node_names, plant_extras = _check_plants(plants)
    buffers = _Buffers()
    meshes, triangles, vertices = [], [], 0
    names: set[str] = set()
    materials: dict[str, dict] = {}                     # by name, in order of first use
    for variant in variants:
        name = str(variant["name"])
        if name in names:
            raise ValueError(f"variant names must be unique, {name!r} repeats")
        names.add(name)
        mesh = _stored(name, variant["mesh"])
        variant_extras = _check_json(f"variant {name!r} extras", variant.get("extras") or {})
        material = _material(variant)
        if materials.setdefault(material["name"], material) != material:
            raise ValueError(f"material {material['name']!r} is defined differently by two variants")
        # stored in trimesh's order (indices, positions, colours, normals), as are the views
        indices = buffers.add("indices", mesh.indices)
        attributes = {"POSITION": buffers.add("POSITION", mesh.positions),
                      "COLOR_0": buffers.add("COLOR_0", mesh.colours),
                      "NORMAL": buffers.add("NORMAL", mesh.normals)}
        meshes.append({"name": name, "primitives": [{"attributes": attributes, "indices": indices, "mode": 4,
                                                     "material": list(materials).index(material["name"])}]})
        if variant_extras:
            meshes[-1]["extras"] = variant_extras
        triangles.append(len(mesh.indices))
        vertices += len(mesh.positions)
    if len(index) and (index.min() < 0 or index.max() >= len(meshes)):
        raise ValueError(f"plants['variant']: indices must lie in [0, {len(meshes)})")

    nodes = [{"name": PARENT_NODE, **({"children": list(range(1, len(index) + 1))} if len(index) else {})}]
    identity = np.eye(4)
    for name, i, matrix, node_extras in zip(node_names, index, _plant_matrices(position, yaw), plant_extras):
        node = {"name": name, "mesh": int(i)}
        if not np.array_equal(matrix, identity):
            node["matrix"] = matrix.T.reshape(-1).tolist()          # glTF matrices are column-major
        if node_extras:
            node["extras"] = node_extras
        nodes.append(node)

    scene = {"extras": extras} if extras else {}
    scene["nodes"] = [0]
    # top-level keys in trimesh's order (see _accessor)
    tree: dict = {"scene": 0, "scenes": [scene], "asset": {"version": "2.0", "generator": str(generator)}}
    if meshes:
        tree["accessors"] = buffers.accessors
        tree["meshes"] = meshes
    tree["nodes"] = nodes
    if buffers.layout.length:
        tree["buffers"] = [{"byteLength": buffers.layout.length}]
        tree["bufferViews"] = buffers.layout.views
    if materials:
        tree["materials"] = list(materials.values())
    _write_glb(Path(path), tree, buffers.layout.pieces(), buffers.layout.length)

    triangles = np.array(triangles, dtype=np.int64)
    return {
        "meshes": len(meshes),
        "nodes": len(index),
        "vertices": int(vertices),
        "triangles": int(triangles.sum()),
        "instanced_triangles": int(triangles[index].sum()) if len(index) else 0,
        "frame": FRAME,
    }
