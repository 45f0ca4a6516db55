"""glTF 2.0 binary (.glb) water: one flat (or rippled) surface mesh per water body.

A body's surface is its shoreline polygon, islands cut out, triangulated by earcut (through
shapely and trimesh) at the water level, optionally subdivided so that a ripple displacement
has vertices to move. Every body is a glTF mesh and a node under a parent node ``water`` with
a material of its own: base colour (r, g, b, 1 − transparency), alpha mode BLEND. Vertices are
in glTF's frame (X, Y, Z) = (east, up, south), metres (docs/site-frame.md).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..frame import SiteGrid
from .glb import FRAME, _check_json, _finish_tree
from .vegetation_gltf import _rows

__all__ = ["water_mesh", "write_water_glb"]

PARENT_NODE = "water"
ALPHA_MODE = "BLEND"
ROUGHNESS = 0.05          # a calm water surface: a sharp specular highlight


def _ring(name: str, points) -> np.ndarray:
    """(k, 2) vertices of a simple closed ring, without the closing vertex or repeated points."""
    from shapely.geometry import LinearRing, MultiPoint, Polygon
    from shapely.validation import explain_validity

    xy = _rows(name, points, 2)
    if len(xy) > 1:
        # row i repeats row i + 1, cyclically: the closing vertex and any doubled points
        repeated = np.all(xy == np.roll(xy, -1, axis=0), axis=1)
        xy = xy[~repeated] if not repeated.all() else xy[:1]
    distinct = len(np.unique(xy, axis=0))
    if distinct < 3:
        raise ValueError(f"{name}: a polygon needs at least 3 distinct points, got {distinct}")
    extent = float(np.ptp(xy, axis=0).max())
    if MultiPoint(xy).convex_hull.area <= 1e-12 * extent ** 2:
        raise ValueError(f"{name}: the outline encloses zero area (its {len(xy)} points are collinear)")
    ring = LinearRing(xy)
    if not ring.is_simple:
        raise ValueError(f"{name}: the outline intersects itself ({explain_validity(Polygon(xy))})")
    return xy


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
    xy, inverse = np.unique(np.asarray(xy, dtype=np.float64), axis=0, return_inverse=True)
    faces = inverse.reshape(-1)[faces]
    # earcut (mapbox-earcut 2.1) returns counter-clockwise triangles whatever the rings' winding,
    # but does not document it: make sure, as glTF's front faces are counter-clockwise from +Y
    ab, ac = xy[faces[:, 1]] - xy[faces[:, 0]], xy[faces[:, 2]] - xy[faces[:, 0]]
    clockwise = ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0] < 0
    faces[clockwise] = faces[clockwise][:, ::-1]

    vertices = SiteGrid.to_gltf(xy[:, 0], xy[:, 1], float(level_m))
    if max_edge_m is not None:
        edges = vertices[faces] - vertices[np.roll(faces, 1, axis=1)]
        longest = float(np.sqrt((edges ** 2).sum(axis=-1)).max())
        # a halving per pass, and a few passes more for the medians that 1- and 2-edge splits add
        passes = max(0, math.ceil(math.log2(longest / max_edge_m))) + 16
        vertices, faces = trimesh.remesh.subdivide_to_size(vertices, faces, max_edge=max_edge_m,
                                                           max_iter=passes)
    if displacement is None:
        normals = np.tile([0.0, 1.0, 0.0], (len(vertices), 1))
        return trimesh.Trimesh(vertices=vertices, faces=faces, vertex_normals=normals, process=False)

    x_m, y_m = vertices[:, 0], -vertices[:, 2]
    dz = np.asarray(displacement(x_m, y_m), dtype=np.float64)
    if dz.shape not in {(), (len(vertices),)} or not np.all(np.isfinite(dz)):
        raise ValueError(f"displacement: expected {len(vertices)} finite values, got shape {dz.shape}")
    vertices = vertices.copy()
    vertices[:, 1] += dz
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


def _finish_water(generator: str, bodies: list[dict]):
    """Post-process trimesh's glTF JSON: _finish_tree's generator and targets, then a material per
    body on its mesh's primitives, and the body's extras on its mesh."""
    finish_tree = _finish_tree(generator)

    def finish(tree: dict) -> None:
        finish_tree(tree)
        index = {str(body["name"]): i for i, body in enumerate(bodies)}
        tree["materials"] = [_material(body) for body in bodies]
        for mesh in tree.get("meshes", []):
            i = index[mesh["name"]]
            for primitive in mesh["primitives"]:
                primitive["material"] = i
            mesh.pop("extras", None)
            if bodies[i].get("extras"):
                mesh["extras"] = bodies[i]["extras"]
    return finish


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
        Written to ``asset.generator`` (with " (via trimesh)").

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
    """
    import trimesh

    if not bodies:
        raise ValueError("no water bodies: nothing to write")
    _check_json("extras", extras)
    names = [str(body["name"]) for body in bodies]
    if len(set(names)) != len(names):
        raise ValueError(f"body names must be unique, got {names}")
    scene = trimesh.Scene()
    reserved = {PARENT_NODE, scene.graph.base_frame}
    if reserved & set(names):
        raise ValueError(f"body names: {sorted(reserved)} are reserved node names")
    for body in bodies:
        if len(body["mesh"].faces) == 0:
            # trimesh would silently drop the mesh and leave its node empty
            raise ValueError(f"body {body['name']!r}: the mesh has no faces")
        _check_json(f"body {body['name']!r} extras", body.get("extras", {}))
        _material(body)                                   # range checks before any writing

    scene.metadata.update(extras)
    scene.graph.update(frame_to=PARENT_NODE, frame_from=scene.graph.base_frame, matrix=np.eye(4))
    for name, body in zip(names, bodies):
        mesh = body["mesh"]
        scene.geometry[name] = trimesh.Trimesh(vertices=mesh.vertices, faces=mesh.faces,
                                               vertex_normals=mesh.vertex_normals, process=False)
        scene.graph.update(frame_to=name, frame_from=PARENT_NODE, matrix=np.eye(4), geometry=name)

    data = trimesh.exchange.gltf.export_glb(
        scene, include_normals=True, tree_postprocessor=_finish_water(f"{generator} (via trimesh)", bodies))
    Path(path).write_bytes(data)
    return {
        "bodies": len(bodies),
        "vertices": int(sum(len(body["mesh"].vertices) for body in bodies)),
        "triangles": int(sum(len(body["mesh"].faces) for body in bodies)),
        "frame": FRAME,
        "alpha_mode": ALPHA_MODE,
    }
