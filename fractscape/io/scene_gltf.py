"""One glTF 2.0 binary (.glb) of the whole design: already-written parts merged, buildings added.

Each part (``terrain.glb``, ``vegetation.glb``, ``water.glb`` …) becomes a top-level node named
after it, whose children are the part's scene root nodes. Every indexed array of the parts
(accessors, bufferViews, meshes, materials, textures, images, samplers, nodes, skins, cameras,
animations, and the lights of KHR_lights_punctual) is concatenated with the indices offset; the
parts' buffers (the GLB's BIN chunk, or ``data:`` URIs) become one buffer, each part's data
starting on a 4-byte boundary, so every alignment inside a part survives. Objects are copied as
they are (accessor ``min``/``max``, ``sparse``, bufferView ``byteStride`` and ``target``, names,
extras) apart from the indices. All parts share the site frame, glTF's (X, Y, Z) = (east, up,
south), metres (docs/site-frame.md), so the part nodes carry no transform.

Buildings are prisms over their footprints, flat-shaded (each wall and cap has vertices of its
own with its outward normal), under a node ``buildings`` with one grey material.

The GLB is parsed and written by :mod:`.glb` (``struct`` and ``json`` alone); the output is a
function of the inputs only (byte-identical for the same parts, arguments and buildings). Only
the parts' headers and JSON chunks are read into memory: their BIN chunks are copied into the
output in pieces of 1 MiB, so merging costs the JSON and not the binary.
"""

from __future__ import annotations

import base64
import copy
import io
import math
import os
from contextlib import ExitStack
from pathlib import Path
from typing import BinaryIO

import numpy as np

from ..site.frame import SiteGrid
from .glb import (FRAME, _ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER, _FLOAT, _UNSIGNED_INT, _check_json, _FileRange,
                  _read_glb, _write_glb)

__all__ = ["merge_glb", "read_glb_chunks", "building_prism"]

BUILDINGS_NODE = "buildings"
BUILDING_MATERIAL = {
    "name": "building",
    # a neutral light grey (linear 0.5 ≈ sRGB 188), matte
    "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0,
                             "roughnessFactor": 0.9},
    "doubleSided": False,
}

# Root arrays whose objects other objects refer to by index, in the order they are written.
_ARRAYS = ("nodes", "meshes", "materials", "textures", "images", "samplers", "accessors",
           "bufferViews", "skins", "cameras", "animations")

# Extensions whose indices are offset here (lights, instancing, Draco's bufferView, texture
# sources), or that hold no index into a root array (the textureInfo objects of the
# KHR_materials_* extensions are found by name: every key ending in "Texture").
_KNOWN_EXTENSIONS = {"KHR_lights_punctual", "EXT_mesh_gpu_instancing", "KHR_draco_mesh_compression",
                     "KHR_texture_basisu", "EXT_texture_webp", "EXT_texture_avif", "KHR_texture_transform",
                     "KHR_mesh_quantization"}
_UNKNOWN_MATERIAL_EXTENSIONS = {"KHR_materials_variants"}     # root variants and primitive mappings


def _extension_known(name: str) -> bool:
    if name in _UNKNOWN_MATERIAL_EXTENSIONS:
        return False
    return name in _KNOWN_EXTENSIONS or name.startswith("KHR_materials_")


# --- reading ----------------------------------------------------------------------------------

def read_glb_chunks(data: bytes, *, name: str = "glb") -> tuple[dict, bytes | None]:
    """(JSON chunk parsed, BIN chunk or None) of a GLB's bytes.

    Parameters
    ----------
    data : bytes
        The whole .glb file.
    name : str, optional
        What to call the file in error messages.

    Returns
    -------
    tree : dict
        The parsed JSON chunk (the glTF tree).
    binary : bytes or None
        The first BIN chunk's bytes, or None when there is none. Other chunk types are ignored.

    Raises
    ------
    ValueError
        Where the bytes are not a glTF 2.0 binary: wrong magic, version or lengths, or a first
        chunk that is not JSON.
    """
    tree, binary = _read_glb(io.BytesIO(data), len(data), name)
    return tree, None if binary is None else data[binary.offset:binary.offset + binary.length]


def _buffers_of(part: str, tree: dict, binary: _FileRange | None) -> list[_FileRange | bytes]:
    """Where the bytes of each buffer of a part are: in the BIN chunk for a GLB buffer, or the
    decoded ``data:`` URI."""
    out = []
    for i, buffer in enumerate(tree.get("buffers", [])):
        length = int(buffer["byteLength"])
        uri = buffer.get("uri")
        if uri is None:
            if i != 0:
                raise ValueError(f"part {part!r}: buffers[{i}] has no uri (only buffers[0] may be the BIN chunk)")
            if binary is None and length > 0:
                raise ValueError(f"part {part!r}: buffers[0] has {length} bytes but the GLB has no BIN chunk")
            held = binary.length if binary else 0
            data = binary._replace(length=min(length, held)) if binary else b""
        elif uri.startswith("data:"):
            data = base64.b64decode(uri.split(",", 1)[1])[:length]
            held = len(data)
        else:
            raise ValueError(f"part {part!r}: buffers[{i}] refers to an external file {uri!r}; "
                             "merge_glb merges self-contained GLBs only")
        if held < length:
            raise ValueError(f"part {part!r}: buffers[{i}] holds {held} bytes, byteLength says {length}")
        out.append(data)
    return out


def _copy_of(source: _FileRange | bytes, piece: int = 1 << 20):
    """The bytes of ``source`` in pieces of at most ``piece`` bytes (one buffer, reused: each
    piece is to be written before the next is asked for)."""
    if not isinstance(source, _FileRange):
        yield source
        return
    stream, left = source.stream, source.length
    buffer = memoryview(bytearray(min(piece, left)))
    stream.seek(source.offset)
    while left:
        n = stream.readinto(buffer[:min(left, len(buffer))])
        if not n:
            raise OSError(f"{getattr(stream, 'name', 'a part')} ended {left} bytes early while it was copied")
        yield buffer[:n]
        left -= n


# --- index arithmetic -------------------------------------------------------------------------

def _offset_textures(value, textures: int) -> None:
    """Offset ``index`` of every textureInfo (a dict under a key ending in "Texture"), recursively."""
    if isinstance(value, dict):
        for key, item in value.items():
            if key.endswith("Texture") and isinstance(item, dict) and "index" in item:
                item["index"] += textures
            _offset_textures(item, textures)
    elif isinstance(value, list):
        for item in value:
            _offset_textures(item, textures)


def _remap(part: str, tree: dict, base: dict[str, int], view_offset: list[tuple[int, int]]) -> dict:
    """A deep copy of the part's arrays with every index offset by ``base`` (per root array);
    ``view_offset[i]`` is the merged byte offset of the part's buffer i."""
    tree = copy.deepcopy(tree)
    for used in tree.get("extensionsUsed", []):
        if not _extension_known(used):
            raise ValueError(f"part {part!r} uses the extension {used!r}, whose indices merge_glb "
                             "does not know how to offset")
    for key in tree.get("extensions", {}):
        if key != "KHR_lights_punctual":
            raise ValueError(f"part {part!r}: root extension {key!r} cannot be merged")

    def acc(i):
        return i + base["accessors"]

    for node in tree.get("nodes", []):
        if "children" in node:
            node["children"] = [c + base["nodes"] for c in node["children"]]
        for key in ("mesh", "skin", "camera"):
            if key in node:
                node[key] += base[key + ("es" if key == "mesh" else "s")]
        ext = node.get("extensions", {})
        if "KHR_lights_punctual" in ext:
            ext["KHR_lights_punctual"]["light"] += base["lights"]
        if "EXT_mesh_gpu_instancing" in ext:
            attributes = ext["EXT_mesh_gpu_instancing"].get("attributes", {})
            for k in attributes:
                attributes[k] = acc(attributes[k])
    for mesh in tree.get("meshes", []):
        for primitive in mesh.get("primitives", []):
            attributes = primitive.get("attributes", {})
            for k in attributes:
                attributes[k] = acc(attributes[k])
            for target in primitive.get("targets", []):
                for k in target:
                    target[k] = acc(target[k])
            if "indices" in primitive:
                primitive["indices"] = acc(primitive["indices"])
            if "material" in primitive:
                primitive["material"] += base["materials"]
            draco = primitive.get("extensions", {}).get("KHR_draco_mesh_compression")
            if draco is not None:
                # its "attributes" are Draco attribute ids, not accessors: left alone
                draco["bufferView"] += base["bufferViews"]
    for material in tree.get("materials", []):
        _offset_textures(material, base["textures"])
    for texture in tree.get("textures", []):
        if "sampler" in texture:
            texture["sampler"] += base["samplers"]
        if "source" in texture:
            texture["source"] += base["images"]
        for ext in texture.get("extensions", {}).values():
            if isinstance(ext, dict) and "source" in ext:
                ext["source"] += base["images"]
    for i, image in enumerate(tree.get("images", [])):
        if "bufferView" in image:
            image["bufferView"] += base["bufferViews"]
        elif not str(image.get("uri", "")).startswith("data:"):
            raise ValueError(f"part {part!r}: images[{i}] refers to an external file {image.get('uri')!r}; "
                             "merge_glb merges self-contained GLBs only")
    for accessor in tree.get("accessors", []):
        if "bufferView" in accessor:
            accessor["bufferView"] += base["bufferViews"]
        sparse = accessor.get("sparse")
        if sparse is not None:
            sparse["indices"]["bufferView"] += base["bufferViews"]
            sparse["values"]["bufferView"] += base["bufferViews"]
    for view in tree.get("bufferViews", []):
        buffer = view.get("buffer", 0)
        view["byteOffset"] = view.get("byteOffset", 0) + view_offset[buffer]
        view["buffer"] = 0
        # "byteOffset" is kept in its place among the keys where the part had it; else last
    for skin in tree.get("skins", []):
        if "inverseBindMatrices" in skin:
            skin["inverseBindMatrices"] = acc(skin["inverseBindMatrices"])
        if "skeleton" in skin:
            skin["skeleton"] += base["nodes"]
        skin["joints"] = [j + base["nodes"] for j in skin.get("joints", [])]
    for animation in tree.get("animations", []):
        # channel.sampler indexes the animation's own samplers: unchanged
        for channel in animation.get("channels", []):
            if "node" in channel.get("target", {}):
                channel["target"]["node"] += base["nodes"]
        for sampler in animation.get("samplers", []):
            sampler["input"], sampler["output"] = acc(sampler["input"]), acc(sampler["output"])
    return tree


def _scene_roots(tree: dict) -> tuple[list[int], dict]:
    """Root nodes and extras of the part's default scene; without scenes, the nodes no node has as a child."""
    scenes = tree.get("scenes", [])
    if scenes:
        scene = scenes[tree.get("scene", 0)]
        return list(scene.get("nodes", [])), scene.get("extras", {})
    children = {c for node in tree.get("nodes", []) for c in node.get("children", [])}
    return [i for i in range(len(tree.get("nodes", []))) if i not in children], {}


# --- buildings --------------------------------------------------------------------------------

def _footprint(name: str, polygon) -> np.ndarray:
    """(k, 2) vertices of a simple footprint, counter-clockwise, no closing or repeated vertex."""
    from shapely.geometry import Polygon
    from shapely.validation import explain_validity

    xy = np.asarray(polygon, dtype=np.float64)
    if xy.ndim != 2 or xy.shape[1] != 2 or not np.all(np.isfinite(xy)):
        raise ValueError(f"building {name!r}: polygon: expected finite (n, 2) site metres, got shape {xy.shape}")
    if len(xy) > 1:
        repeated = np.all(xy == np.roll(xy, -1, axis=0), axis=1)      # closing vertex, doubled points
        xy = xy[~repeated] if not repeated.all() else xy[:1]
    if len(xy) < 3:
        raise ValueError(f"building {name!r}: polygon: a footprint needs at least 3 distinct points")
    shape = Polygon(xy)
    if not shape.is_valid or shape.area <= 0.0:
        raise ValueError(f"building {name!r}: polygon is not a simple polygon of positive area "
                         f"({explain_validity(shape)})")
    x, y = xy[:, 0], xy[:, 1]
    if np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y) < 0:     # clockwise: reverse
        xy = xy[::-1].copy()
    return xy


def building_prism(polygon, base_m: float, height_m: float, *, name: str = "building"):
    """Flat-shaded prism over a footprint: (positions, normals, faces), glTF frame.

    Parameters
    ----------
    polygon : (n, 2) float
        Footprint in site metres (x east, y north), a simple polygon, either winding; the
        closing vertex is optional.
    base_m, height_m : float
        Site height of the base and the prism's height (> 0), metres.

    Returns
    -------
    positions, normals : (v, 3) float32
        (X, Y, Z) = (x, z, −y); each wall quad and each cap has vertices of its own, with the
        face's outward unit normal.
    faces : (4n − 4, 3) uint32
        Counter-clockwise seen from outside: 2 per wall, n − 2 per cap (earcut).
    """
    from shapely.geometry import Polygon
    from trimesh.creation import triangulate_polygon

    if not (math.isfinite(base_m) and math.isfinite(height_m) and height_m > 0):
        raise ValueError(f"building {name!r}: base_m must be finite and height_m finite and > 0, "
                         f"got {base_m!r} and {height_m!r}")
    ring = _footprint(name, polygon)
    n = len(ring)
    bottom, top = float(base_m), float(base_m) + float(height_m)

    # walls: edge p_i → p_(i+1) of the counter-clockwise ring; its outward normal is (dy, −dx)
    p, q = ring, np.roll(ring, -1, axis=0)
    d = q - p
    outward = np.stack([d[:, 1], -d[:, 0], np.zeros(n)], axis=1) / np.hypot(d[:, 0], d[:, 1])[:, None]
    quad = np.stack([np.c_[p, np.full(n, bottom)], np.c_[q, np.full(n, bottom)],
                     np.c_[q, np.full(n, top)], np.c_[p, np.full(n, top)]], axis=1)    # (n, 4, 3)
    wall_v = quad.reshape(-1, 3)
    wall_n = np.repeat(outward, 4, axis=0)
    k = 4 * np.arange(n)[:, None]
    wall_f = np.concatenate([k + [0, 1, 2], k + [0, 2, 3]], axis=1).reshape(-1, 3)

    # caps: earcut on the footprint, counter-clockwise from above for the roof, reversed for the floor
    cap_xy, cap_f = triangulate_polygon(Polygon(ring), engine="earcut")
    cap_xy, inverse = np.unique(np.asarray(cap_xy, dtype=np.float64), axis=0, return_inverse=True)
    cap_f = inverse.reshape(-1)[np.asarray(cap_f)]
    ab, ac = cap_xy[cap_f[:, 1]] - cap_xy[cap_f[:, 0]], cap_xy[cap_f[:, 2]] - cap_xy[cap_f[:, 0]]
    clockwise = ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0] < 0
    cap_f[clockwise] = cap_f[clockwise][:, ::-1]
    m = len(cap_xy)
    roof_v, floor_v = np.c_[cap_xy, np.full(m, top)], np.c_[cap_xy, np.full(m, bottom)]
    up = np.tile([0.0, 0.0, 1.0], (m, 1))

    enu_v = np.concatenate([wall_v, roof_v, floor_v])
    enu_n = np.concatenate([wall_n, up, -up])
    faces = np.concatenate([wall_f, cap_f + len(wall_v), cap_f[:, ::-1] + len(wall_v) + m])
    # ENU → glTF, (x, y, z) ↦ (x, z, −y), is a proper rotation: windings and normals carry over
    positions = SiteGrid.to_gltf(enu_v[:, 0], enu_v[:, 1], enu_v[:, 2]).astype(np.float32)
    normals = SiteGrid.to_gltf(enu_n[:, 0], enu_n[:, 1], enu_n[:, 2]).astype(np.float32)
    return positions, normals, faces.astype(np.uint32)


def _check_buildings(buildings: list[dict]) -> list[tuple[str, tuple]]:
    out, names = [], set()
    for i, building in enumerate(buildings):
        if not isinstance(building, dict):
            raise ValueError(f"buildings[{i}]: expected a dict, got {type(building).__name__}")
        missing = {"name", "polygon", "base_m", "height_m"} - set(building)
        if missing:
            raise ValueError(f"buildings[{i}]: missing {sorted(missing)}")
        name = str(building["name"])
        if name in names:
            raise ValueError(f"building names must be unique, {name!r} repeats")
        names.add(name)
        out.append((name, building_prism(building["polygon"], float(building["base_m"]),
                                         float(building["height_m"]), name=name)))
    return out


# --- counting ---------------------------------------------------------------------------------

def _primitive_triangles(tree: dict, primitive: dict) -> int:
    accessors = tree.get("accessors", [])
    if "indices" in primitive:
        count = accessors[primitive["indices"]]["count"]
    elif "POSITION" in primitive.get("attributes", {}):
        count = accessors[primitive["attributes"]["POSITION"]]["count"]
    else:
        return 0
    mode = primitive.get("mode", 4)
    return count // 3 if mode == 4 else max(count - 2, 0) if mode in (5, 6) else 0


def _mesh_triangles(tree: dict) -> list[int]:
    return [sum(_primitive_triangles(tree, p) for p in mesh.get("primitives", [])) for mesh in tree.get("meshes", [])]


def _instanced_triangles(tree: dict, roots: list[int], per_mesh: list[int]) -> int:
    nodes, total, stack = tree.get("nodes", []), 0, list(roots)
    while stack:
        node = nodes[stack.pop()]
        if "mesh" in node:
            total += per_mesh[node["mesh"]]
        stack.extend(node.get("children", []))
    return total


# --- writing ----------------------------------------------------------------------------------

def _length_of(data: _FileRange | bytes) -> int:
    return data.length if isinstance(data, _FileRange) else len(data)


def _merged_binary(pieces: list[tuple[int, _FileRange | bytes]]):
    """The merged buffer's bytes in pieces: each part's data at its offset, zeros between."""
    position = 0
    for offset, data in pieces:
        if offset > position:
            yield bytes(offset - position)
        yield from _copy_of(data)
        position = offset + _length_of(data)


def merge_glb(parts: list[tuple[str, str | Path]], path, *, extras: dict, generator: str,
              buildings: list[dict] | None = None) -> dict:
    """Merge already-written GLB files, and optionally buildings, into one GLB.

    Parameters
    ----------
    parts : list of (name, path)
        Each GLB becomes one top-level node ``name`` (unique, not "buildings" when there are
        buildings) whose children are the root nodes of the part's default scene; the part's
        scene extras become that node's extras. A part may have no BIN chunk and no meshes.
        Only self-contained parts (no external buffer or image files) are accepted.
    path : str or Path
        The .glb written.
    extras : dict
        JSON-serialisable; stored on the merged scene.
    generator : str
        ``asset.generator``.
    buildings : list of dict, optional
        ``{"name": str, "polygon": (n, 2) site metres, "base_m": float, "height_m": float}``:
        a flat-shaded prism each (:func:`building_prism`), one mesh and node per building
        (named after it) under a node ``buildings``, sharing one grey PBR material.

    Returns
    -------
    dict
        ``parts`` (names, in order), ``nodes``, ``meshes``, ``triangles`` (stored in the
        meshes), ``instanced_triangles`` (drawn: counting every node that uses a mesh),
        ``bytes`` (file size) and ``frame``.

    Raises
    ------
    ValueError
        For repeated or reserved part names, a file that is not a GLB, a part that refers to
        external files or uses an extension whose indices cannot be offset (KHR_materials_variants,
        EXT_meshopt_compression, unknown ones), a part that is the output file itself, a
        malformed building, or extras that are not JSON-serialisable. Nothing is written then.
    """
    _check_json("extras", extras)
    names = [str(name) for name, _ in parts]
    if len(set(names)) != len(names):
        raise ValueError(f"part names must be unique, got {names}")
    if buildings and BUILDINGS_NODE in names:
        raise ValueError(f"part name {BUILDINGS_NODE!r} is reserved for the buildings")
    prisms = _check_buildings(buildings or [])

    with ExitStack() as files:
        opened = []
        for name, file in parts:
            stream = files.enter_context(open(file, "rb"))
            if Path(path).exists() and os.path.samestat(os.fstat(stream.fileno()), os.stat(path)):
                raise ValueError(f"part {name!r}: {Path(file).name} is also the output (its bytes are copied "
                                 "while the output is written)")
            opened.append((str(name), f"part {name!r} ({Path(file).name})", stream))
        out, scene_nodes, pieces, length = _merge_trees(opened, prisms, extras=extras, generator=generator)
        size = _write_glb(Path(path), out, _merged_binary(pieces), length)
    per_mesh = _mesh_triangles(out)
    return {
        "parts": names,
        "nodes": len(out.get("nodes", [])),
        "meshes": len(out.get("meshes", [])),
        "triangles": int(sum(per_mesh)),
        "instanced_triangles": _instanced_triangles(out, scene_nodes, per_mesh),
        "bytes": size,
        "frame": FRAME,
    }


def _merge_trees(parts: list[tuple[str, str, BinaryIO]], prisms: list[tuple[str, tuple]], *, extras: dict,
                 generator: str) -> tuple[dict, list[int], list[tuple[int, _FileRange | bytes]], int]:
    """(merged JSON, scene root nodes, merged buffer as (offset, bytes there), its length) of the
    parts, each (name, label for messages, GLB open for reading), and the buildings' prisms."""
    merged = {key: [] for key in _ARRAYS}
    lights: list = []
    used: set[str] = set()
    required: set[str] = set()
    pieces: list[tuple[int, _FileRange | bytes]] = []     # the merged buffer: (byte offset, bytes there)
    length = 0
    scene_nodes: list[int] = []
    part_nodes: list[dict] = []

    def place(data: _FileRange | bytes) -> int:
        """Append ``data`` to the merged buffer on a 4-byte boundary; its offset."""
        nonlocal length
        length += -length % 4
        pieces.append((length, data))
        length += _length_of(data)
        return pieces[-1][0]

    for name, label, stream in parts:
        tree, chunk = _read_glb(stream, os.fstat(stream.fileno()).st_size, label)
        version = str(tree.get("asset", {}).get("version", ""))
        if not version.startswith("2."):
            raise ValueError(f"part {name!r}: glTF version {version!r}, expected 2.x")
        offsets = [place(data) for data in _buffers_of(name, tree, chunk)]
        base = {key: len(merged[key]) for key in _ARRAYS}
        base["lights"] = len(lights)
        part = _remap(name, tree, base, offsets)
        roots, part_extras = _scene_roots(tree)
        for key in _ARRAYS:
            merged[key].extend(part.get(key, []))
        lights.extend(part.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", []))
        used.update(tree.get("extensionsUsed", []))
        required.update(tree.get("extensionsRequired", []))
        node = {"name": name}
        if roots:
            node["children"] = [r + base["nodes"] for r in roots]
        if part_extras:
            node["extras"] = part_extras
        part_nodes.append(node)

    if prisms:
        material = len(merged["materials"])
        merged["materials"].append(copy.deepcopy(BUILDING_MATERIAL))
        children = []
        for name, (positions, normals, faces) in prisms:
            views = []
            for array, target in ((faces, _ELEMENT_ARRAY_BUFFER), (positions, _ARRAY_BUFFER),
                                  (normals, _ARRAY_BUFFER)):
                data = np.ascontiguousarray(array).astype(array.dtype.newbyteorder("<")).tobytes()
                views.append(len(merged["bufferViews"]))
                merged["bufferViews"].append({"buffer": 0, "byteOffset": place(data),
                                              "byteLength": array.nbytes, "target": target})
            first = len(merged["accessors"])
            merged["accessors"].extend([
                {"bufferView": views[0], "componentType": _UNSIGNED_INT, "count": int(faces.size),
                 "type": "SCALAR", "min": [int(faces.min())], "max": [int(faces.max())]},
                {"bufferView": views[1], "componentType": _FLOAT, "count": len(positions), "type": "VEC3",
                 "min": positions.min(axis=0).astype(float).tolist(),
                 "max": positions.max(axis=0).astype(float).tolist()},
                {"bufferView": views[2], "componentType": _FLOAT, "count": len(normals), "type": "VEC3"},
            ])
            merged["meshes"].append({"name": name, "primitives": [{
                "attributes": {"POSITION": first + 1, "NORMAL": first + 2}, "indices": first,
                "material": material, "mode": 4}]})
            children.append(len(merged["nodes"]))
            merged["nodes"].append({"name": name, "mesh": len(merged["meshes"]) - 1})
        part_nodes.append({"name": BUILDINGS_NODE, "children": children})

    for node in part_nodes:
        scene_nodes.append(len(merged["nodes"]))
        merged["nodes"].append(node)

    out: dict = {"asset": {"version": "2.0", "generator": str(generator)}}
    if used:
        out["extensionsUsed"] = sorted(used)
    if required:
        out["extensionsRequired"] = sorted(required)
    if lights:
        out["extensions"] = {"KHR_lights_punctual": {"lights": lights}}
    scene = {"name": "scene", "nodes": scene_nodes}
    if extras:
        scene["extras"] = extras
    out["scene"] = 0
    out["scenes"] = [scene]
    for key in _ARRAYS:
        if merged[key]:
            out[key] = merged[key]
    if length:
        out["buffers"] = [{"byteLength": length}]

    return out, scene_nodes, pieces, length
