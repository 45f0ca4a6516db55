"""The site plan read from a GIS or CAD file (``site.plan``), merged into the project before validation.

Zones, buildings, entrances, fixed paths, water outlines and the site boundary come from a
GeoPackage or GeoJSON (through pyogrio) or a DXF (closed LWPOLYLINEs by layer, through ezdxf,
scaled from ``$INSUNITS``), mapped by the layer and attribute names the project gives
(:class:`fractscape.config.model.PlanLayerConfig`). Each feature becomes an item of the project's
lists exactly as if the YAML had given it, and its place (file, layer, feature id) is recorded in
the document (``Document.external``), so the validator checks it like YAML input (valid, closed,
on the site, names not given twice) and every problem names the file, layer and feature.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError, Problem
from .georef import crs_problem

__all__ = ["DEFAULT_LAYERS", "DXF_LAYERS", "ZONE_CODES", "GROUP_CODES", "expand_plan", "zone_layer"]

#: the project lists a plan fills, and the layer of fractscape's own design.gpkg for each
DEFAULT_LAYERS = {"zones": "zones", "buildings": "buildings", "entrances": "entrances", "paths": "paths",
                  "water": "water", "boundary": "boundary"}
#: design.dxf's layers (AIA/NCS names) for each
DXF_LAYERS = {"zones": "L-ZONE", "buildings": "A-BLDG-OTLN", "entrances": "L-SITE-ENTR",
              "paths": "L-WALK-CNTR", "water": "L-WATR-OTLN", "boundary": "L-SITE-BNDY"}
#: a zone's function and group in its CAD layer's name (design.dxf writes them, a plan DXF is read by them)
ZONE_CODES = {"leisure": "LEIS", "ecological": "ECOL", "social": "SOCL"}
GROUP_CODES = {"children": "CHLD", "elderly": "ELDR", "youth": "YUTH"}
_GEOMETRY = {"zones": "polygon", "buildings": "polygon", "water": "polygon", "boundary": "polygon",
             "entrances": "point", "paths": "line"}
_RULE_DEFAULTS = {"name_field": "name", "function": None, "function_field": "function", "group": None,
                  "group_field": "group", "kind": None, "kind_field": "kind", "height_field": "height_m",
                  "width_field": "width_m"}


def zone_layer(prefix: str, function: str, group: str | None) -> str:
    """A zone's CAD layer: ``<prefix>-<FUNCTION>[-<GROUP>]`` (e.g. ``L-ZONE-LEIS-CHLD``)."""
    name = f"{prefix}-{ZONE_CODES[function]}"
    return f"{name}-{GROUP_CODES[group]}" if group else name


def _raw_georef(site: dict):
    """The georeference of the raw (unvalidated) site section; None when it is malformed (the
    validator reports that)."""
    from .georef import Georef

    try:
        origin = site.get("origin_m", (0.0, 0.0))
        return Georef(origin_m=(float(origin[0]), float(origin[1])), crs=str(site.get("crs", "") or ""),
                      rotation_deg=float(site.get("rotation_deg", 0.0) or 0.0))
    except (TypeError, ValueError, IndexError, KeyError):
        return None


def _dxf_default_rules(kind: str, available: set) -> list[dict]:
    """design.dxf's layers for ``kind``: zones by function and group (``L-ZONE-LEIS-CHLD`` …),
    footprints and paving (``A-BLDG-OTLN``, ``L-PAVE-OTLN``), one layer for the rest."""
    if kind == "zones":
        return [{**_RULE_DEFAULTS, "layer": zone_layer("L-ZONE", f, g), "function": f, "group": g, "default": True}
                for f in ZONE_CODES for g in (None, *GROUP_CODES) if zone_layer("L-ZONE", f, g) in available]
    if kind == "buildings":
        return [{**_RULE_DEFAULTS, "layer": DXF_LAYERS["buildings"], "kind": "building", "default": True},
                {**_RULE_DEFAULTS, "layer": "L-PAVE-OTLN", "kind": "hard", "default": True}]
    return [{**_RULE_DEFAULTS, "layer": DXF_LAYERS[kind], "default": True}]


def _well_formed(rule) -> bool:
    """A rule the reader can apply: a mapping whose layer and attribute names are strings (anything
    else is left to the validator, which says what is expected)."""
    if not isinstance(rule, dict) or not isinstance(rule.get("layer"), str):
        return False
    return all(isinstance(rule[k], str) for k in _RULE_DEFAULTS if k.endswith("_field") and k in rule) and \
        all(rule.get(k) is None or isinstance(rule[k], str) for k in ("function", "group", "kind"))


def _rules(plan: dict, kind: str, dxf: bool, available: set) -> list[dict] | None:
    given = plan.get(kind) or []
    if not isinstance(given, list) or not all(_well_formed(r) for r in given):
        return None
    if not given:
        if dxf:
            return _dxf_default_rules(kind, available)
        return [{**_RULE_DEFAULTS, "layer": DEFAULT_LAYERS[kind], "default": True}]
    return [{**_RULE_DEFAULTS, **r} for r in given]


class _Reader:
    """Features of one plan file by layer, in site metres."""

    def __init__(self, path: Path, shown: str, plan: dict, georef, problems: list):
        self.path, self.shown, self.problems = path, shown, problems
        self.dxf = path.suffix.lower() == ".dxf"
        self.geojson = path.suffix.lower() in (".geojson", ".json")
        self.georef = georef
        coordinates = plan.get("coordinates")
        self.world = (coordinates == "world") if coordinates in ("site", "world") else bool(georef.crs)
        self.reproject = plan.get("reproject") is True
        self.units = plan.get("units") if isinstance(plan.get("units"), str) else None
        self._entities = None
        self._layers = None

    def fail(self, where: str, message: str) -> None:
        self.problems.append(Problem("site.plan", message, file=self.shown, source=where))

    def to_site(self, points):
        if not self.world:
            return [(round(float(x), 6), round(float(y), 6)) for x, y in points]
        xs, ys = self.georef.to_site([p[0] for p in points], [p[1] for p in points])
        return [(round(float(x), 6), round(float(y), 6)) for x, y in zip(xs, ys)]

    def layer_names(self) -> list[str]:
        if self._layers is None:
            if self.dxf:
                self._layers = sorted({e.layer for e in self.entities()})
            else:
                from ..io.vector import layer_names

                self._layers = layer_names(self.path)
        return self._layers

    def entities(self):
        if self._entities is None:
            from ..io.dxf import read_dxf

            self._entities, _ = read_dxf(self.path, units=self.units)
        return self._entities

    def features(self, layer: str, geometry: str, where_layer: str | None = None):
        """[(place, points, attributes)] of ``layer``: points in site metres (GIS: only the features
        whose ``layer`` property is ``where_layer``, when given)."""
        if self.dxf:
            return self._dxf_features(layer, geometry)
        return self._gis_features(layer, geometry, where_layer)

    def _transformer(self, layer: str, crs_wkt: str | None):
        from pyproj import CRS, Transformer

        from .georef import same_crs

        site_crs = self.georef.horizontal_crs() if self.georef.crs else None
        if site_crs is None or crs_wkt is None or not self.world:
            return None
        layer_crs = CRS.from_user_input(crs_wkt)
        if same_crs(layer_crs, site_crs) or layer_crs.is_engineering:
            return None
        if not self.reproject:
            self.fail(f"layer {layer!r}", f"is in {layer_crs.name}, not site.crs {self.georef.crs} "
                      f"({site_crs.name}); set site.plan.reproject: true to transform it")
            return False
        return Transformer.from_crs(layer_crs, site_crs, always_xy=True)

    def _gis_features(self, layer: str, geometry: str, where_layer: str | None = None):
        import shapely

        from ..io.vector import read_layer

        features, crs_wkt = read_layer(self.path, layer)
        if where_layer is not None:
            features = [f for f in features if f.attributes.get("layer") == where_layer]
        transformer = self._transformer(layer, crs_wkt)
        if transformer is False:
            return []
        out = []
        for f in features:
            place = f"layer {layer!r}, feature {f.fid}"
            g = f.geometry
            if g is None or g.is_empty:
                self.fail(place, "has no geometry, or one GEOS cannot read (a ring needs 4 points, first = last)")
                continue
            if transformer is not None:
                g = shapely.transform(g, lambda xy: _transform(transformer, xy))
            if g.geom_type.startswith("Multi") and len(g.geoms) == 1:
                g = g.geoms[0]
            if geometry == "polygon":
                if g.geom_type != "Polygon":
                    self.fail(place, f"is a {g.geom_type}; this layer holds polygons")
                    continue
                if len(g.interiors):
                    self.fail(place, f"has {len(g.interiors)} hole(s); draw the hole as its own feature "
                              "(a building, water) instead")
                    continue
                points = list(g.exterior.coords)[:-1]
            elif geometry == "line":
                if g.geom_type != "LineString":
                    self.fail(place, f"is a {g.geom_type}; this layer holds lines (path centre lines)")
                    continue
                points = list(g.coords)
            else:
                if g.geom_type != "Point":
                    self.fail(place, f"is a {g.geom_type}; this layer holds points")
                    continue
                points = [(g.x, g.y)]
            out.append((place, self.to_site([p[:2] for p in points]), f.attributes))
        return out

    def _dxf_features(self, layer: str, geometry: str):
        from shapely.geometry import Point, Polygon

        on_layer = [e for e in self.entities() if e.layer == layer]
        labels = [e for e in on_layer if e.kind == "label"]
        out = []
        for e in on_layer:
            place = f"layer {layer!r}, entity #{e.handle}"
            if geometry == "polygon":
                if e.kind == "line":
                    pts = e.points
                    if len(pts) > 3 and pts[0] == pts[-1]:
                        pts = pts[:-1]
                    else:
                        self.fail(place, "is an open polyline; outlines must be closed (close the "
                                  "LWPOLYLINE)")
                        continue
                elif e.kind == "outline":
                    pts = e.points
                else:
                    continue
                name = None
                shape = Polygon(pts) if len(pts) >= 3 else None
                for label in labels:
                    if shape is not None and shape.is_valid and shape.covers(Point(label.points[0])):
                        name = label.text
                        break
            elif geometry == "line":
                if e.kind != "line":
                    continue
                pts, name = e.points, _nearest_label(labels, e.points[0])
            else:
                if e.kind != "point":
                    continue
                pts, name = e.points, _nearest_label(labels, e.points[0], within=2.0)
            out.append((place, self.to_site(pts), {"name": name} if name else {}))
        return out


def _transform(transformer, xy):
    import numpy as np

    x, y = transformer.transform(xy[:, 0], xy[:, 1])
    return np.column_stack([x, y])


def _nearest_label(labels, point, within: float = 1.0) -> str | None:
    import math

    best = None
    for label in labels:
        d = math.dist(label.points[0], point)
        if d <= within and (best is None or d < best[0]):
            best = (d, label.text)
    return best[1] if best else None


def _value(attributes: dict, rule: dict, key: str):
    """A constant of the rule, else the attribute the rule names (None when missing or blank)."""
    if rule.get(key) is not None:
        return rule[key]
    value = attributes.get(rule.get(f"{key}_field") or key)
    return None if value in (None, "") else value


def _number(value):
    """An attribute meant as a number: a numeric string (a spreadsheet's export) is read as one; other
    values are left for the validator to judge."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def _item(kind: str, points: list, attributes: dict, rule: dict, layer_index: int) -> dict:
    name = attributes.get(rule["name_field"]) or None
    if kind == "zones":
        item = {"name": str(name) if name else f"{rule['layer']}_{layer_index}",
                "function": _value(attributes, rule, "function"), "polygon": [list(p) for p in points]}
        group = _value(attributes, rule, "group")
        if group is not None:
            item["group"] = group
        return item
    if kind == "buildings":
        item = {"polygon": [list(p) for p in points], "kind": _value(attributes, rule, "kind") or "building"}
        height = _number(attributes.get(rule["height_field"]))
        if height not in (None, "") and height == height:          # NaN: a null
            item["height_m"] = height
    elif kind == "entrances":
        item = {"point": list(points[0])}
    elif kind == "paths":
        item = {"points": [list(p) for p in points]}
        width = _number(attributes.get(rule["width_field"]))
        if width not in (None, "") and width == width:
            item["width_m"] = width
    else:   # water
        item = {"outline": [list(p) for p in points]}
    if name:
        item["name"] = str(name)
    return item


def expand_plan(doc, base_dir: Path) -> None:
    """Add ``site.plan``'s features to the document's lists (the ``expand`` hook of
    :func:`fractscape.config.parse_project`).

    Parameters
    ----------
    doc : fractscape.config.yaml_loader.Document
        The parsed project; its ``site.plan`` (raw) says what to read. Items are appended to
        ``zones``, ``buildings``, ``entrances``, ``paths``, ``water.bodies`` and set as
        ``site.boundary``, with their places in ``doc.external``.
    base_dir : Path
        The folder the plan's path is relative to.

    Raises
    ------
    ConfigError
        One problem per file, layer or feature that cannot be read: a missing or unreadable file, a
        CRS mismatch, a DXF without units, a geometry of the wrong type or an open outline, a
        boundary given twice. A malformed ``site.plan`` section is left to the validator.
    """
    data = doc.data
    site = data.get("site") if isinstance(data, dict) else None
    plan = site.get("plan") if isinstance(site, dict) else None
    if not isinstance(plan, dict) or not isinstance(plan.get("file"), str):
        return
    path = (base_dir / plan["file"]) if not Path(plan["file"]).is_absolute() else Path(plan["file"])
    shown = str(path)
    if not path.is_file():
        raise ConfigError([doc.problem(("site", "plan", "file"), f"{shown}: no such file")])
    if path.suffix.lower() not in (".gpkg", ".geojson", ".json", ".dxf"):
        raise ConfigError([doc.problem(("site", "plan", "file"), f"{shown}: expected a GeoPackage (.gpkg), "
                                       "GeoJSON (.geojson) or DXF (.dxf) file")])
    georef = _raw_georef(site)
    if georef is None or (georef.crs and crs_problem(georef.crs)):
        return                  # the validator reports the site's georeference first
    from ..io.dxf import UNIT_CODES

    if plan.get("units") is not None and plan.get("units") not in UNIT_CODES:
        return                  # malformed: the validator says what is expected
    problems: list[Problem] = []
    added = 0
    reader = _Reader(path, shown, plan, georef, problems)
    try:
        available = set(reader.layer_names())
    except ValueError as exc:
        raise ConfigError([Problem("site.plan.file", str(exc), file=shown)]) from None
    for kind in DEFAULT_LAYERS:
        rules = _rules(plan, kind, reader.dxf, available)
        if rules is None:
            continue            # malformed: the validator says so
        for rule in rules:
            if reader.geojson and rule.get("default") and rule["layer"] not in available:
                # a GeoJSON holds one layer, named after its file: fractscape's design.geojson says
                # each feature's layer in its "layer" property
                rule = {**rule, "layer": next(iter(available)), "where_layer": rule["layer"]}
            if rule["layer"] not in available:
                if not rule.get("default"):
                    problems.append(Problem(f"site.plan.{kind}", f"has no layer {rule['layer']!r} (layers: "
                                            f"{', '.join(sorted(available)) or 'none'})", file=shown))
                continue
            try:
                features = reader.features(rule["layer"], _GEOMETRY[kind], rule.get("where_layer"))
            except ValueError as exc:
                problems.append(Problem(f"site.plan.{kind}", str(exc), file=shown))
                continue
            for n, (place, points, attributes) in enumerate(features, start=1):
                if kind == "paths" and rule.get("default") and attributes.get("kind") == "routed":
                    continue        # design.gpkg's routed paths are the design's, not the plan's
                added += 1
                if kind == "boundary":
                    if site.get("boundary") is not None or n > 1:
                        problems.append(Problem("site.boundary", "the site boundary is given twice (the "
                                                "project file or another feature gives one); keep one",
                                                file=shown, source=place))
                        continue
                    site["boundary"] = [list(p) for p in points]
                    doc.external[("site", "boundary")] = (shown, place)
                    continue
                item = _item(kind, points, attributes, rule, n)
                if kind == "water":
                    water = data.setdefault("water", {})
                    if not isinstance(water, dict):
                        continue
                    target, key = water.setdefault("bodies", []), ("water", "bodies")
                else:
                    target, key = data.setdefault(kind, []), (kind,)
                if not isinstance(target, list):
                    continue
                target.append(item)
                doc.external[key + (len(target) - 1,)] = (shown, place)
    if not problems and not added:
        problems.append(Problem("site.plan", f"holds no feature the plan reads (its layers: "
                                f"{', '.join(sorted(available)) or 'none'}); name them in site.plan.zones, "
                                "site.plan.buildings … (docs/real-sites.md)", file=shown))
    if problems:
        raise ConfigError(problems)
