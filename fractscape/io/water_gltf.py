"""glTF 2.0 binary (.glb) water: one flat (or rippled) surface mesh per water body.

A body's surface is its shoreline polygon, islands cut out, triangulated by earcut (through
shapely and trimesh) at the water level, optionally subdivided so that a ripple displacement
has vertices to move. Every body is a glTF mesh and a node under a parent node ``water`` with
a material of its own: base colour (r, g, b, 1 − transparency), alpha mode BLEND. Vertices are
in glTF's frame (X, Y, Z) = (east, up, south), metres (docs/site-frame.md).

The file is written here, not through trimesh's exporter: :func:`write_water_glb` lays out the
BIN chunk from the meshes' counts and fills each bufferView with blocks of rows cast to their
stored types (uint32 indices, float32 POSITION and NORMAL) through :mod:`.glb`'s chunk writer,
so it holds a block and one float32 attribute at a time, not the chunk or trimesh's copies. The
JSON is what trimesh wrote (the same objects, keys, bounds, shared views and order) but for the
generator, so scene.glb, which merges this file, is unchanged.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np

from ..site.frame import SiteGrid
from .glb import FRAME, _ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER, _FLOAT, _UNSIGNED_INT, _check_json, _SharedViews, _write_glb
from .vegetation_gltf import _rows

__all__ = ["water_mesh", "write_water_glb"]

PARENT_NODE = "water"
ALPHA_MODE = "BLEND"
ROUGHNESS = 0.05          # a calm water surface: a sharp specular highlight
_BASE_FRAME = "world"     # reserved: the root frame of the trimesh Scene this file was once written from
_BLOCK_ROWS = 1 << 16     # rows per block of a streamed array: 768 KiB of float32 VEC3


def _ring(name: str, points) -> np.ndarray:
    """(k, 2) vertices of a simple closed ring, without the closing vertex or repeated points."""
    from shapely.geometry import LinearRing, LineString, Polygon
    from shapely.validation import explain_validity

    xy = _rows(name, points, 2)
    if len(xy) > 1:
        # row i repeats row i + 1, cyclically: the closing vertex and any doubled points
        repeated = np.all(xy == np.roll(xy, -1, axis=0), axis=1)
        xy = xy[~repeated] if not repeated.all() else xy[:1]
    distinct = _distinct_up_to_3(xy)
    if distinct < 3:
        raise ValueError(f"{name}: a polygon needs at least 3 distinct points, got {distinct}")
    extent = float(np.ptp(xy, axis=0).max())
    # the hull of a line through the points is the hull of the points, without the Point object
    # per vertex that a MultiPoint costs (16 MiB for C's pond at 0.25 m)
    if LineString(xy).convex_hull.area <= 1e-12 * extent ** 2:
        raise ValueError(f"{name}: the outline encloses zero area (its {len(xy)} points are collinear)")
    ring = LinearRing(xy)
    if not ring.is_simple:
        raise ValueError(f"{name}: the outline intersects itself ({explain_validity(Polygon(xy))})")
    return xy


def _distinct_up_to_3(xy: np.ndarray) -> int:
    """How many distinct rows ``xy`` (k ≥ 1, 2) has, counted up to 3, without np.unique's sort."""
    other = np.any(xy != xy[0], axis=1)                 # rows unlike the first
    if not other.any():
        return 1
    third = other & np.any(xy != xy[np.argmax(other)], axis=1)
    return 3 if third.any() else 2


def _merge_repeats(xy: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The distinct rows of ``xy`` in lexicographic (x, y) order; ``faces`` (int64, owned by the
    caller) is re-indexed to them in place.

    The vertices and order of ``np.unique(xy, axis=0, return_inverse=True)``, without the sort of
    a structured copy and its temporaries: an index sort on x then y, and the rows equal to the
    previous one in that order dropped (equal as floats, so 0.0 and −0.0 merge, as in np.unique;
    where a row comes with both, the one kept is the first in ``xy``, np.unique's is unspecified).
    """
    order = np.lexsort((xy[:, 1], xy[:, 0]))
    first = np.ones(len(order), dtype=bool)         # the first of each run of equal rows
    ordered = xy[order, 0]                          # one sorted column at a time
    np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
    ordered = xy[order, 1]
    first[1:] |= ordered[1:] != ordered[:-1]
    del ordered
    inverse = np.empty(len(order), dtype=np.intp)
    group = np.cumsum(first, dtype=np.intp)
    group -= 1
    inverse[order] = group
    del group
    unique = xy[order[first]]
    del order
    flat = faces.reshape(-1)
    for start in range(0, len(flat), _BLOCK_ROWS):      # in place, a block at a time
        block = flat[start:start + _BLOCK_ROWS]
        block[:] = inverse[block]
    return unique


def _turn_clockwise_over(xy: np.ndarray, faces: np.ndarray) -> None:
    """Reverse, in place, the triangles of ``faces`` that run clockwise in the (x, y) plane."""
    for start in range(0, len(faces), _BLOCK_ROWS):
        block = faces[start:start + _BLOCK_ROWS]
        ab, ac = xy[block[:, 1]] - xy[block[:, 0]], xy[block[:, 2]] - xy[block[:, 0]]
        clockwise = ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0] < 0
        block[clockwise] = block[clockwise][:, ::-1]


def _polygon(shoreline_m, holes):
    from shapely.geometry import Polygon
    from shapely.validation import explain_validity

    shell = _ring("shoreline_m", shoreline_m)
    interiors = [_ring(f"holes[{i}]", hole) for i, hole in enumerate(holes)]
    polygon = Polygon(shell, interiors)
    if not polygon.is_valid:
        raise ValueError(f"holes: the islands do not fit the shoreline ({explain_validity(polygon)})")
    return polygon


def water_mesh(shoreline_m, level_m: float, *, holes=(), max_edge_m: float | None = None,
               displacement=None) -> "trimesh.Trimesh":
    """A water body's surface: its shoreline polygon less its islands, at ``level_m``.

    Parameters
    ----------
    shoreline_m : (n, 2) float64
        The shoreline, a simple closed polygon in site metres (x east, y north), either
        winding; the closing vertex (a repeat of the first) is optional.
    level_m : float
        The water level, metres (site z, glTF Y).
    holes : sequence of (k, 2) float64
        Islands, simple closed polygons inside the shoreline, neither crossing it nor each other.
    max_edge_m : float, optional
        Subdivide the triangulation until no edge is longer than this, metres, measured on the
        flat surface, so horizontally (``trimesh.remesh.subdivide_to_size``: each long edge is
        halved at one shared midpoint, so the surface stays free of T-junctions). None:
        earcut's triangles as they are: n + 2h − 2 for n vertices in all and h islands.
    displacement : callable, optional
        ``f(x_m, y_m) -> dz_m``, vectorised over arrays of site metres: moves every vertex
        vertically by ``dz_m`` (a ripple frame); vertex normals are then recomputed (smooth).

    Returns
    -------
    trimesh.Trimesh
        Vertices at (X, Y, Z) = (x, level_m + dz, −y) (glTF's frame), faces counter-clockwise
        seen from above (+Y), unit vertex normals (+Y where there is no displacement). The
        triangulated area equals the polygon's area.

    Raises
    ------
    ValueError
        For an outline of fewer than 3 distinct points, of zero area or that intersects itself;
        for islands that cross the shoreline or each other; for a non-positive ``max_edge_m``
        or a displacement that is not finite or not one value per point.

    Notes
    -----
    ENU → glTF, (x, y, z) ↦ (x, z, −y), is a proper rotation: a triangle counter-clockwise in
    the site's (x, y) plane is counter-clockwise seen from glTF's +Y, with normal +Y.

    Examples
    --------
    >>> mesh = water_mesh([(0, 0), (4, 0), (4, 3), (0, 3)], 1.5)
    >>> float(mesh.area), mesh.vertices[:, 1].tolist()
    (12.0, [1.5, 1.5, 1.5, 1.5])
    """
    import trimesh
    from trimesh.creation import triangulate_polygon

    if not math.isfinite(level_m):
        raise ValueError(f"level_m: expected a finite number, got {level_m!r}")
    if max_edge_m is not None and not (math.isfinite(max_edge_m) and max_edge_m > 0):
        raise ValueError(f"max_edge_m: expected a finite number > 0, got {max_edge_m!r}")
    polygon = _polygon(shoreline_m, holes)

    xy, faces = triangulate_polygon(polygon, engine="earcut")
    # each ring comes with its closing vertex, which earcut may reference: merge exact repeats
    faces = np.ascontiguousarray(faces, dtype=np.int64)
    xy = _merge_repeats(np.asarray(xy, dtype=np.float64), faces)
    # earcut (mapbox-earcut 2.1) returns counter-clockwise triangles whatever the rings' winding,
    # but does not document it: make sure, as glTF's front faces are counter-clockwise from +Y
    _turn_clockwise_over(xy, faces)

    vertices = SiteGrid.to_gltf(xy[:, 0], xy[:, 1], float(level_m))
    del xy
    if max_edge_m is not None:
        edges = vertices[faces] - vertices[np.roll(faces, 1, axis=1)]
        longest = float(np.sqrt((edges ** 2).sum(axis=-1)).max())
        # a halving per pass, and a few passes more for the medians that 1- and 2-edge splits add
        passes = max(0, math.ceil(math.log2(longest / max_edge_m))) + 16
        vertices, faces = trimesh.remesh.subdivide_to_size(vertices, faces, max_edge=max_edge_m,
                                                           max_iter=passes)
    if displacement is None:
        normals = np.zeros_like(vertices)                # +Y, made in place (np.tile makes two)
        normals[:, 1] = 1.0
        return trimesh.Trimesh(vertices=vertices, faces=faces, vertex_normals=normals, process=False)

    x_m, y_m = vertices[:, 0], -vertices[:, 2]
    dz = np.asarray(displacement(x_m, y_m), dtype=np.float64)
    if dz.shape not in {(), (len(vertices),)} or not np.all(np.isfinite(dz)):
        raise ValueError(f"displacement: expected {len(vertices)} finite values, got shape {dz.shape}")
    vertices[:, 1] += dz                      # in place: to_gltf and subdivision made new arrays
    rippled = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    normals = np.array(rippled.vertex_normals)           # smooth: faces' normals about each vertex
    return trimesh.Trimesh(vertices=vertices, faces=faces, vertex_normals=normals, process=False)


def _material(body: dict) -> dict:
    name = str(body["name"])
    rgb = np.asarray(body["colour_linear"], dtype=np.float64)
    if rgb.shape != (3,) or not np.all((rgb >= 0.0) & (rgb <= 1.0)):
        raise ValueError(f"body {name!r}: colour_linear: expected 3 linear RGB values in [0, 1], "
                         f"got {body['colour_linear']!r}")
    transparency = float(body["transparency"])
    if not 0.0 <= transparency <= 1.0:
        raise ValueError(f"body {name!r}: transparency: expected a value in [0, 1], got {body['transparency']!r}")
    return {
        "name": name,
        # glTF's alpha is opacity; the paper's transparency is its complement
        "pbrMetallicRoughness": {"baseColorFactor": [*map(float, rgb), 1.0 - transparency],
                                 "metallicFactor": 0.0, "roughnessFactor": ROUGHNESS},
        "alphaMode": ALPHA_MODE,
        "doubleSided": False,
    }


class _Views(_SharedViews):
    """The BIN chunk's bufferViews and the accessors on them, shared as trimesh's exporter shared
    them: a view per distinct run of bytes, an accessor per distinct (kind, bytes)."""

    def add(self, key: tuple, digest: bytes, nbytes: int, pieces, target: int, accessor) -> int:
        """The index of the accessor ``accessor(view)`` over the ``nbytes`` bytes (of digest
        ``digest``) that ``pieces`` make; an equal view or an equal (``key``, bytes) accessor is
        reused, and ``pieces`` then never iterated."""
        view = self.view(digest, nbytes, pieces, target)
        return self.accessor((key, view), lambda: accessor(view))


def _blocks(array: np.ndarray, dtype, convert=None):
    """``array``'s rows in blocks of :data:`_BLOCK_ROWS`, ``convert``-ed, cast to ``dtype`` into
    one buffer that the next block reuses: write or hash a block before asking for the next."""
    out = np.empty((min(_BLOCK_ROWS, len(array)), *array.shape[1:]), dtype)
    for start in range(0, len(array), _BLOCK_ROWS):
        block = array[start:start + _BLOCK_ROWS]
        piece = out[:len(block)]
        np.copyto(piece, block if convert is None else convert(block), casting="unsafe")
        yield piece


def _digest(pieces) -> bytes:
    digest = hashlib.blake2b(digest_size=32)
    for piece in pieces:
        digest.update(memoryview(piece).cast("B"))
    return digest.digest()


def _vec3_bounds(array: np.ndarray, convert=None) -> tuple[bytes, list, list]:
    """(digest, max, min) of ``array`` (n, 3) as float32: the bounds over the whole cast array,
    as trimesh took them (numpy's reduction picks among 0.0 and −0.0 by its own order)."""
    stored = np.empty(array.shape, "<f4")
    start = 0
    for piece in _blocks(array, "<f4", convert):
        stored[start:start + len(piece)] = piece
        start += len(piece)
    return (hashlib.blake2b(memoryview(stored).cast("B"), digest_size=32).digest(),
            stored.max(axis=0).tolist(), stored.min(axis=0).tolist())


def _unit_rows(normals: np.ndarray) -> np.ndarray:
    """trimesh.util.unitize, as its glTF exporter applied it to vertex normals (row by row, so a
    block of rows gives the rows of the whole)."""
    import trimesh

    return trimesh.util.unitize(normals)


def write_water_glb(path, bodies, *, extras: dict, generator: str = "fractscape") -> dict:
    """Write water bodies to a .glb, one mesh, node and material each, under a node ``water``.

    Parameters
    ----------
    path : str or Path
    bodies : list of dict
        ``{"name": str, "mesh": trimesh.Trimesh (glTF frame, from water_mesh), "colour_linear":
        (r, g, b) linear floats in [0, 1], "transparency": float in [0, 1] (0 opaque … 1 fully
        clear), "extras": dict}``. Names are unique. Only the mesh's vertices, faces and vertex
        normals are written (no colours or textures of its own): the material alone colours it.
    extras : dict
        JSON-serialisable; stored on the glTF scene.
    generator : str
        Written to ``asset.generator``.

    Returns
    -------
    dict
        ``bodies``, ``vertices`` and ``triangles`` written, ``frame`` and ``alpha_mode``.

    Raises
    ------
    ValueError
        For no bodies (write no file then), repeated or reserved names, a mesh without faces,
        a colour or transparency out of range, or extras that are not JSON-serialisable.

    Notes
    -----
    Material per body: ``baseColorFactor`` (r, g, b, 1 − transparency), ``alphaMode`` BLEND,
    metallic 0, roughness 0.05, single-sided (the surface is seen from above).

    Per body, in this order: indices (uint32, as trimesh stored them whatever the vertex count),
    POSITION and NORMAL (float32, the normals unitised as trimesh's exporter did), each accessor
    with its min and max; equal bytes share a bufferView and an equal accessor is reused (two
    flat bodies of one vertex count share their NORMAL), as trimesh's exporter did.
    """
    if not bodies:
        raise ValueError("no water bodies: nothing to write")
    _check_json("extras", extras)
    names = [str(body["name"]) for body in bodies]
    if len(set(names)) != len(names):
        raise ValueError(f"body names must be unique, got {names}")
    reserved = {PARENT_NODE, _BASE_FRAME}
    if reserved & set(names):
        raise ValueError(f"body names: {sorted(reserved)} are reserved node names")
    for body in bodies:
        if len(body["mesh"].faces) == 0:
            raise ValueError(f"body {body['name']!r}: the mesh has no faces")
        _check_json(f"body {body['name']!r} extras", body.get("extras", {}))
        _material(body)                                   # range checks before any writing

    views, meshes = _Views(), []
    for name, body in zip(names, bodies):
        mesh = body["mesh"]
        vertices, faces = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        normals = np.asarray(mesh.vertex_normals)
        n, count = len(vertices), int(faces.size)
        # indices, POSITION, NORMAL: in trimesh's order, types and bounds (uint32 indices whatever
        # the count), each accessor's keys in the order trimesh wrote them
        indices = views.add(("indices",), _digest(_blocks(faces, "<u4")), 4 * count, _blocks(faces, "<u4"),
                            _ELEMENT_ARRAY_BUFFER,
                            lambda view: {"componentType": _UNSIGNED_INT, "type": "SCALAR", "bufferView": view,
                                          "count": count, "max": [int(faces.max())], "min": [int(faces.min())]})
        digest, high, low = _vec3_bounds(vertices)
        position = views.add(("POSITION",), digest, 12 * n, _blocks(vertices, "<f4"), _ARRAY_BUFFER,
                             lambda view: {"componentType": _FLOAT, "type": "VEC3", "byteOffset": 0,
                                           "bufferView": view, "count": n, "max": high, "min": low})
        digest, high, low = _vec3_bounds(normals, _unit_rows)
        normal = views.add(("NORMAL", n), digest, 12 * n, _blocks(normals, "<f4", _unit_rows), _ARRAY_BUFFER,
                           lambda view: {"componentType": _FLOAT, "count": n, "type": "VEC3", "byteOffset": 0,
                                         "bufferView": view, "max": high, "min": low})
        entry = {"name": name, "primitives": [{"attributes": {"POSITION": position, "NORMAL": normal},
                                                "indices": indices, "mode": 4, "material": len(meshes)}]}
        if body.get("extras"):
            entry["extras"] = body["extras"]
        meshes.append(entry)

    scene = {"extras": extras} if extras else {}
    scene["nodes"] = [0]
    tree = {
        "scene": 0,
        "scenes": [scene],
        "asset": {"version": "2.0", "generator": str(generator)},
        "accessors": views.accessors,
        "meshes": meshes,
        "nodes": [{"name": PARENT_NODE, "children": list(range(1, len(bodies) + 1))},
                  *({"name": name, "mesh": i} for i, name in enumerate(names))],
        "buffers": [{"byteLength": views.layout.length}],
        "bufferViews": views.layout.views,
        "materials": [_material(body) for body in bodies],
    }
    _write_glb(Path(path), tree, views.layout.pieces(), views.layout.length)
    return {
        "bodies": len(bodies),
        "vertices": int(sum(len(body["mesh"].vertices) for body in bodies)),
        "triangles": int(sum(len(body["mesh"].faces) for body in bodies)),
        "frame": FRAME,
        "alpha_mode": ALPHA_MODE,
    }
