"""DXF through ezdxf: site plans read from CAD, design drawings written for CAD.

Reading takes closed LWPOLYLINEs (and closed 2D/3D POLYLINEs) as outlines, open ones as lines,
POINTs as points and TEXT/MTEXT as labels, by layer, scaled to metres from ``$INSUNITS`` (or the
units the caller states for a drawing without them). Writing makes an R2010 drawing in metres
(``$INSUNITS`` = 6) whose every entity lies on a named layer; ezdxf's audit must find no error.
"""

from __future__ import annotations

import io
import re
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["INSUNITS_METRES", "UNIT_CODES", "DxfBlock", "DxfDrawing", "DxfEntity", "DxfLayerStyle", "read_dxf",
           "save_reproducibly", "write_dxf"]

#: $INSUNITS code -> metres per drawing unit (the codes a site plan uses)
INSUNITS_METRES = {1: 0.0254, 2: 0.3048, 4: 0.001, 5: 0.01, 6: 1.0, 7: 1000.0, 10: 0.9144, 21: 1200.0 / 3937.0}
#: ezdxf's "written by" marker: its version, then " @ " and the time of writing
_MARKER_TIME = re.compile(r"^(\d+\.\d+\.\d+\S*) @ \d{4}-\d\d-\d\dT[0-9:.+\-]+$", re.MULTILINE)
#: the names a project file gives units by -> their $INSUNITS code
UNIT_CODES = {"in": 1, "ft": 2, "mm": 4, "cm": 5, "m": 6, "km": 7, "yd": 10, "us_ft": 21}


@dataclass
class DxfEntity:
    """One entity read: kind ("outline", "line", "point", "label"), layer, handle, points in metres."""

    kind: str
    layer: str
    handle: str
    points: list            # [(x, y), ...] in metres (one for a point or label)
    z: list | None = None   # heights per point, where the entity has them (3D polylines, elevation)
    text: str = ""


def read_dxf(path: str | Path, *, units: str | None = None) -> tuple[list[DxfEntity], float]:
    """The modelspace's outlines, lines, points and labels, in metres.

    Parameters
    ----------
    path : str or Path
        The DXF file.
    units : str, optional
        A key of :data:`UNIT_CODES`: the drawing's units when its ``$INSUNITS`` is 0 (unitless).

    Returns
    -------
    entities : list of DxfEntity
    metres_per_unit : float

    Raises
    ------
    ValueError
        When ezdxf cannot read the file, or the drawing has no units and none are given, or its
        units are not a length a site is drawn in.
    """
    import ezdxf

    try:
        doc = ezdxf.readfile(str(path))
    except (OSError, ezdxf.DXFStructureError, ezdxf.DXFVersionError) as exc:
        raise ValueError(f"ezdxf cannot read it as DXF ({exc})") from None
    # a drawing without the variable (a bare ENTITIES section) has no units either, whatever
    # default ezdxf shows for it
    code = int(doc.header.get("$INSUNITS", 0) or 0) if _declares_units(path) else 0
    if units is not None and units not in UNIT_CODES:
        raise ValueError(f"units {units!r}: expected one of {', '.join(UNIT_CODES)}")
    if code == 0:
        if units is None:
            raise ValueError("the drawing has no units ($INSUNITS is 0); state them with site.plan.units "
                             "(e.g. units: m)")
        code = UNIT_CODES[units]
    if code not in INSUNITS_METRES:
        raise ValueError(f"$INSUNITS = {code} is not a length unit a site plan is drawn in "
                         f"(expected one of {sorted(INSUNITS_METRES)})")
    scale = INSUNITS_METRES[code]
    out = []
    for e in doc.modelspace():
        kind = e.dxftype()
        layer = e.dxf.get("layer", "0")
        handle = e.dxf.handle
        # heights (``z``) only where the entity has them: a 3D polyline's vertices, a 2D polyline's
        # elevation when it is set, a LINE off the z = 0 plane; a plain 2D outline has none
        if kind == "LWPOLYLINE":
            pts = _open_ring([(x * scale, y * scale) for x, y in e.get_points("xy")], e.closed)
            z = [float(e.dxf.elevation) * scale] * len(pts) if e.dxf.hasattr("elevation") else None
            out.append(DxfEntity("outline" if e.closed else "line", layer, handle, pts, z))
        elif kind == "POLYLINE" and not (e.is_poly_face_mesh or e.is_polygon_mesh):
            vertices = list(e.points())
            if e.is_closed and len(vertices) > 3 and vertices[0].isclose(vertices[-1]):
                vertices = vertices[:-1]
            pts = [(v.x * scale, v.y * scale) for v in vertices]
            out.append(DxfEntity("outline" if e.is_closed else "line", layer, handle, pts,
                                 [v.z * scale for v in vertices] if e.is_3d_polyline else None))
        elif kind == "LINE":
            s, t = e.dxf.start, e.dxf.end
            out.append(DxfEntity("line", layer, handle, [(s.x * scale, s.y * scale), (t.x * scale, t.y * scale)],
                                 [s.z * scale, t.z * scale] if (s.z or t.z) else None))
        elif kind == "POINT":
            p = e.dxf.location
            out.append(DxfEntity("point", layer, handle, [(p.x * scale, p.y * scale)], [p.z * scale]))
        elif kind in ("TEXT", "MTEXT"):
            p = e.dxf.insert
            text = e.dxf.text if kind == "TEXT" else e.plain_text()
            out.append(DxfEntity("label", layer, handle, [(p.x * scale, p.y * scale)], text=text.strip()))
        elif kind == "INSERT":
            p = e.dxf.insert
            out.append(DxfEntity("point", layer, handle, [(p.x * scale, p.y * scale)], [p.z * scale]))
    return out, scale


def _open_ring(points: list, closed: bool) -> list:
    """A closed outline's vertices without a repeated closing vertex (a common CAD export)."""
    if closed and len(points) > 3 and points[0] == points[-1]:
        return points[:-1]
    return points


def _declares_units(path) -> bool:
    """Whether the DXF's header sets $INSUNITS (ezdxf reports a default for a file that does not)."""
    with open(path, "rb") as f:
        return b"$INSUNITS" in f.read()


@dataclass
class DxfLayerStyle:
    """A layer of the drawing: its name, ACI colour, lineweight (1/100 mm) and description."""

    name: str
    colour: int = 7
    lineweight: int = 25
    description: str = ""


@dataclass
class DxfBlock:
    """A block (one per plant species): a unit-radius canopy circle and attribute definitions."""

    name: str
    layer: str
    attributes: tuple = ()          # tags
    colour: int = 3


@dataclass
class DxfDrawing:
    """What :func:`write_dxf` draws, in metres (world coordinates)."""

    layers: list = field(default_factory=list)          # DxfLayerStyle
    polylines: list = field(default_factory=list)       # (layer, [(x, y), ...], closed, elevation or None)
    labels: list = field(default_factory=list)          # (layer, (x, y), text, height_m)
    points: list = field(default_factory=list)          # (layer, (x, y, z))
    blocks: list = field(default_factory=list)          # DxfBlock
    inserts: list = field(default_factory=list)         # (block name, layer, (x, y, z), scale, {tag: value})
    header: dict = field(default_factory=dict)          # extra header variables (e.g. $PROJECTNAME)


def write_dxf(path: str | Path, drawing: DxfDrawing) -> dict:
    """Write an R2010 DXF in metres; returns its audit's error and fix counts (both 0 expected).

    Parameters
    ----------
    path : str or Path
        The file (replaced if present).
    drawing : DxfDrawing
        Layers, polylines (LWPOLYLINE with elevation), labels (TEXT), points, blocks and their
        inserts (with attributes, scaled uniformly).
    """
    import ezdxf
    from ezdxf import units

    doc = ezdxf.new("R2010", setup=True)
    doc.units = units.M
    doc.header["$INSUNITS"] = 6
    doc.header["$MEASUREMENT"] = 1          # metric
    doc.header["$LUNITS"] = 2               # decimal
    for key, value in drawing.header.items():
        doc.header[key] = value
    for style in drawing.layers:
        layer = doc.layers.add(style.name, color=style.colour)
        layer.dxf.lineweight = style.lineweight
        if style.description:
            layer.description = style.description
    for block in drawing.blocks:
        b = doc.blocks.new(name=block.name)
        b.add_circle((0.0, 0.0), 1.0, dxfattribs={"layer": "0", "color": 0})       # ByBlock colour
        b.add_point((0.0, 0.0), dxfattribs={"layer": "0", "color": 0})
        for k, tag in enumerate(block.attributes):
            b.add_attdef(tag, (0.0, -0.25 * (k + 1)), dxfattribs={"height": 0.2, "layer": "0", "invisible": k > 0})
    msp = doc.modelspace()
    for layer, points, closed, elevation in drawing.polylines:
        attribs = {"layer": layer}
        if elevation is not None:
            attribs["elevation"] = float(elevation)
        msp.add_lwpolyline([(float(x), float(y)) for x, y in points], close=closed, dxfattribs=attribs)
    for layer, (x, y), text, height in drawing.labels:
        msp.add_text(text, height=height, dxfattribs={"layer": layer}).set_placement(
            (float(x), float(y)), align=ezdxf.enums.TextEntityAlignment.MIDDLE_CENTER)
    for layer, (x, y, z) in drawing.points:
        msp.add_point((float(x), float(y), float(z)), dxfattribs={"layer": layer})
    colours = {b.name: b.colour for b in drawing.blocks}
    for name, layer, (x, y, z), scale, values in drawing.inserts:
        ref = msp.add_blockref(name, (float(x), float(y), float(z)),
                               dxfattribs={"layer": layer, "xscale": scale, "yscale": scale, "zscale": scale,
                                           "color": colours.get(name, 256)})
        ref.add_auto_attribs(values)
    auditor = doc.audit()
    save_reproducibly(doc, path)
    return {"audit_errors": len(auditor.errors), "audit_fixes": len(auditor.fixes)}


def save_reproducibly(doc, path) -> None:
    """Save an ezdxf drawing so that the same drawing gives the same bytes.

    The CLASS entries are added in a fixed order (ezdxf adds those of the entity types in use from a
    set, whose order changes with Python's string hashing), the creation dates and GUIDs are ezdxf's
    fixed ones instead of now and random ones (its option for reproducible files), and ezdxf's
    "written by" marker loses its time stamp.
    """
    import ezdxf

    for dxftype in sorted(doc.entitydb.dxf_types_in_use()):     # before ezdxf walks its set of them
        doc.classes.add_class(dxftype)
    doc.classes.add_required_classes(doc.dxfversion)
    fixed = ezdxf.options.write_fixed_meta_data_for_testing
    ezdxf.options.write_fixed_meta_data_for_testing = True
    try:
        stream = io.StringIO()
        doc.write(stream)
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = fixed
    text = _MARKER_TIME.sub(r"\1", stream.getvalue())
    with open(path, "w", encoding=doc.output_encoding, errors="strict", newline="") as f:
        f.write(text)
