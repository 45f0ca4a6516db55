"""glTF 2.0 binary (.glb) vegetation: one mesh per plant variant, one node per plant.

A variant's geometry (tapered bark tubes and leaf cards, vertex-coloured) is stored once as a
glTF mesh; every plant is a node under a parent node ``vegetation`` that references its
variant's mesh with a translation and a yaw (plain scene-graph instancing, no
EXT_mesh_gpu_instancing, so every glTF viewer shows it). Vertices and node transforms are in
glTF's frame (X, Y, Z) = (east, up, south), metres (docs/site-frame.md).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..frame import SiteGrid
from .gltf import _finish_tree

__all__ = ["plant_mesh", "write_vegetation_glb"]

FRAME = "X east, Y up, Z south (glTF); metres"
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
    return trimesh.Trimesh(vertices=to_gltf(vertices), faces=faces, vertex_normals=to_gltf(normals),
                           visual=trimesh.visual.ColorVisuals(vertex_colors=colours), process=False)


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


def _check_json(what: str, value) -> dict:
    if not isinstance(value, dict):
        raise ValueError(f"{what}: expected a dict, got {type(value).__name__}")
    try:
        json.dumps(value)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{what}: not JSON-serialisable ({error})") from None
    return value


def _material(variant: dict) -> dict:
    material = variant["material"]
    return {
        "name": str(material["name"]),
        # white base colour factor: the vertex colours (COLOR_0) are the base colour
        "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
                                 "roughnessFactor": float(material["roughness"])},
        "doubleSided": bool(material["double_sided"]),
    }


def _finish_vegetation(generator: str, variants: list[dict]):
    """Post-process trimesh's glTF JSON: _finish_tree's generator and targets, then one material
    per distinct material name on the variants' primitives, and the variants' extras on their meshes."""
    finish_tree = _finish_tree(generator)

    def finish(tree: dict) -> None:
        finish_tree(tree)
        materials, material_index = [], {}
        by_name = {variant["name"]: variant for variant in variants}
        for mesh in tree.get("meshes", []):
            variant = by_name[mesh["name"]]
            material = _material(variant)
            if material["name"] not in material_index:
                material_index[material["name"]] = len(materials)
                materials.append(material)
            for primitive in mesh["primitives"]:
                primitive["material"] = material_index[material["name"]]
            mesh.pop("extras", None)
            if variant.get("extras"):
                mesh["extras"] = variant["extras"]
        if materials:
            tree["materials"] = materials
    return finish


def write_vegetation_glb(path, variants, plants, *, extras: dict, generator: str = "fractscape") -> dict:
    """Write plants as instances of variant meshes to a .glb.

    Parameters
    ----------
    path : str or Path
    variants : list of dict
        ``{"name": str, "mesh": trimesh.Trimesh (glTF frame, from plant_mesh), "material":
        {"name": str, "roughness": float, "double_sided": bool}, "extras": dict}``. Names are
        unique; variants whose material names agree share one glTF material (and must agree on it).
    plants : dict of arrays
        ``"variant"`` (k,) int index into ``variants``; ``"position_m"`` (k, 3) float, site
        metres (x east, y north, z up = terrain height at the base); ``"yaw_rad"`` (k,) float,
        counter-clockwise seen from above; ``"name"`` k unique str; optional ``"extras"`` k dicts.
    extras : dict
        JSON-serialisable; stored on the glTF scene.

    Returns
    -------
    dict
        ``meshes``, ``nodes`` (plants), ``vertices`` and ``triangles`` stored,
        ``instanced_triangles`` (counting every plant) and ``frame``.
    """
    import trimesh

    _check_json("extras", extras)
    names = [str(variant["name"]) for variant in variants]
    if len(set(names)) != len(names):
        raise ValueError(f"variant names must be unique, got {names}")
    materials = {}
    for variant in variants:
        if len(variant["mesh"].faces) == 0:
            # trimesh would silently drop the mesh and leave its plants' nodes empty
            raise ValueError(f"variant {variant['name']!r}: the mesh has no faces")
        _check_json(f"variant {variant['name']!r} extras", variant.get("extras", {}))
        material = _material(variant)
        if materials.setdefault(material["name"], material) != material:
            raise ValueError(f"material {material['name']!r} is defined differently by two variants")

    index = np.asarray(plants["variant"])
    k = len(index)
    if index.shape != (k,) or (k and not np.issubdtype(index.dtype, np.integer)):
        raise ValueError(f"plants['variant']: expected (k,) int, got {index.dtype} {index.shape}")
    if k and (index.min() < 0 or index.max() >= len(variants)):
        raise ValueError(f"plants['variant']: indices must lie in [0, {len(variants)})")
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

    scene = trimesh.Scene()
    reserved = {PARENT_NODE, scene.graph.base_frame}
    if reserved & set(node_names):
        raise ValueError(f"plants['name']: {sorted(reserved)} are reserved node names")
    scene.metadata.update(extras)
    for name, variant in zip(names, variants):
        # stored once; every plant node below references it by name (Scene.add_geometry
        # would also add a node of its own)
        scene.geometry[name] = variant["mesh"]
    scene.graph.update(frame_to=PARENT_NODE, frame_from=scene.graph.base_frame, matrix=np.eye(4))
    for name, i, matrix, node_extras in zip(node_names, index, _plant_matrices(position, yaw), plant_extras):
        _check_json(f"plant {name!r} extras", node_extras)
        scene.graph.update(frame_to=name, frame_from=PARENT_NODE, matrix=matrix, geometry=names[i],
                           metadata=dict(node_extras) or None)

    data = trimesh.exchange.gltf.export_glb(
        scene, include_normals=True,
        tree_postprocessor=_finish_vegetation(f"{generator} (via trimesh)", variants))
    Path(path).write_bytes(data)

    faces = np.array([len(variant["mesh"].faces) for variant in variants], dtype=np.int64)
    return {
        "meshes": len(variants),
        "nodes": k,
        "vertices": int(sum(len(variant["mesh"].vertices) for variant in variants)),
        "triangles": int(faces.sum()),
        "instanced_triangles": int(faces[index].sum()) if k else 0,
        "frame": FRAME,
    }
