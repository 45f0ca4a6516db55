"""Zone presets: the paper's parameter templates, its "basic database" (Table 1), and how a zone
resolves them. (The paper calls them templates; here they are presets, the word a user of a
design tool expects, and `fractscape presets` lists them.)

A zone starts from the template of its function (leisure, ecological, social; paper IV.A.1)
and of its population group (children, elderly, youth; IV.A.2), stored in
``fractscape/data/templates.yaml``. The two intersect: an upper limit takes the smaller
value, a lower limit the larger, a count or angle range the overlap, and a setting that
only one of them gives (a coverage target, N_max, the growth length) comes from the group
when both give it, the group being the more specific demand. Keys the zone sets itself
override both. Every resolved value keeps its source, so the report can say where each
limit came from.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from importlib import resources

import numpy as np

from ..config.fields import domain_rule
from ..config.model import ProjectConfig, ZoneConfig
from ..config.polygons import holds_a_cell_centre

__all__ = ["COMBINE", "TEMPLATE_KEYS", "FALLBACK", "ENTRANCE_EDGE_M", "database", "ResolvedZone", "resolve_zone",
           "limit_conflicts", "site_plan_problems", "templates_table", "percentile", "complement", "within",
           "terrain_checks", "DOMAIN_RULES"]

#: how two templates combine a key: "min" (upper limits), "max" (lower limits), "range" (overlap),
#: "any" (a requirement either asks for), "specific" (the group's value when both give one)
COMBINE = {
    "slope_max_deg": "min", "relief_max_m": "min", "coverage_max": "min",
    "slope_min_deg": "max", "open_space_m2": "max",
    "arbor_species": "range", "shrub_species": "range", "theta_range_deg": "range",
    "dynamic_water": "any",
    "coverage": "specific", "n_max": "specific", "elevation_coefficient": "specific", "perturbation": "specific",
    "growth_length": "specific", "ripple_frequency_hz": "specific", "allow_water": "specific",
    "flat_shrub_share": "specific",
}
TEMPLATE_KEYS = tuple(COMBINE)
#: values when neither the templates nor the zone give one
FALLBACK = {"elevation_coefficient": 1.0, "allow_water": True, "dynamic_water": False}
ENTRANCE_EDGE_M = 1.0


@functools.lru_cache(maxsize=1)
def database() -> dict:
    """The shipped templates: {"functions": {name: entry}, "groups": {name: entry}}; an entry maps each
    key to {"value", "source"} and has a "doc"."""
    import yaml

    text = resources.files("fractscape").joinpath("data/templates.yaml").read_text(encoding="utf-8")
    return yaml.safe_load(text)


@dataclass(frozen=True)
class ResolvedZone:
    """A zone's every limit and setting with where it came from."""

    index: int
    name: str
    function: str
    group: str | None
    polygon: tuple
    values: dict          # key -> value (None: not set anywhere)
    sources: dict         # key -> "zone", "leisure template (paper IV.A.1: …)", …
    statistic: str
    lower_statistic: str

    def __getattr__(self, key):
        values = object.__getattribute__(self, "values")
        if key in values:
            return values[key]
        raise AttributeError(key)

    @property
    def label(self) -> str:
        return f"{self.function}" + (f" · {self.group}" if self.group else "")

    def report(self) -> dict:
        return {"name": self.name, "function": self.function, "group": self.group,
                "statistic": self.statistic, "lower_statistic": self.lower_statistic,
                "parameters": {k: {"value": list(v) if isinstance(v, tuple) else v, "source": self.sources[k]}
                               for k, v in self.values.items() if v is not None}}


def _entry_value(entry: dict, key: str):
    item = entry.get(key)
    if item is None:
        return None
    value = item["value"]
    return tuple(value) if isinstance(value, list) else value


def _combine(key: str, a, b):
    """Combine the function's value a with the group's value b (either may be None)."""
    if a is None or b is None:
        return b if a is None else a
    how = COMBINE[key]
    if how == "min":
        return min(a, b)
    if how == "max":
        return max(a, b)
    if how == "range":
        return (max(a[0], b[0]), min(a[1], b[1]))
    if how == "any":
        return bool(a or b)
    return b


def resolve_zone(zone, index: int = 0) -> ResolvedZone:
    """A zone's limits and settings, each with its source.

    Parameters
    ----------
    zone : ZoneConfig
        The zone as the project gives it.
    index : int
        Its position in ``zones`` (for the report).

    Returns
    -------
    ResolvedZone
        Every key from the zone itself where it gives it, else from its function's and its
        group's presets combined (``COMBINE``: the tighter limit wins, ranges intersect, the
        group's setting is the more specific), else the fallback; ``sources`` says which.
    """
    db = database()
    function = db["functions"][zone.function]
    group = db["groups"][zone.group] if zone.group else {}
    values, sources = {}, {}
    for key in TEMPLATE_KEYS:
        own = getattr(zone, key)
        if own is not None:
            values[key], sources[key] = own, "zone"
            continue
        a, b = _entry_value(function, key), _entry_value(group, key)
        value = _combine(key, a, b)
        if value is None:
            values[key] = FALLBACK.get(key)
            sources[key] = "fractscape default" if key in FALLBACK else None
            continue
        names = []
        if a is not None and (value == a or COMBINE[key] == "range"):
            names.append(f"{zone.function} template ({function[key]['source']})")
        if b is not None and (value == b or COMBINE[key] == "range"):
            names.append(f"{zone.group} template ({group[key]['source']})")
        values[key], sources[key] = value, " and ".join(names)
    return ResolvedZone(index=index, name=zone.name, function=zone.function, group=zone.group,
                        # a rule over the limits runs even when the polygon is invalid (reported apart)
                        polygon=tuple(zone.polygon) if isinstance(zone.polygon, (tuple, list)) else (),
                        values=values, sources=sources,
                        statistic=zone.statistic, lower_statistic=zone.lower_statistic)


def limit_conflicts(zone) -> list:
    """Limits of a zone that cannot hold together, one (sub_path, message) each.

    Parameters
    ----------
    zone : ZoneConfig or types.SimpleNamespace
        The zone as the project gives it (as a rule, a namespace of its values); its limits are
        resolved with its presets (:func:`resolve_zone`).

    Returns
    -------
    list of (tuple of str, str)
        The key below the zone and the message, for ``slope_min_deg`` above ``slope_max_deg``,
        ``coverage`` above ``coverage_max``, and an empty ``arbor_species``, ``shrub_species`` or
        ``theta_range_deg`` range; each message names the values' sources. Empty when they hold.
    """
    r = resolve_zone(zone)
    out = []

    def conflict(key_low, key_high, what):
        lo, hi = r.values[key_low], r.values[key_high]
        if lo is not None and hi is not None and lo > hi:
            out.append(((key_low,), f"{what} {lo:g} ({r.sources[key_low]}) exceeds {key_high} {hi:g} "
                                    f"({r.sources[key_high]}); set {key_low} or {key_high} on the zone"))

    conflict("slope_min_deg", "slope_max_deg", "slope_min_deg")
    conflict("coverage", "coverage_max", "coverage")
    for key in ("arbor_species", "shrub_species", "theta_range_deg"):
        value = r.values[key]
        if value is not None and value[0] > value[1]:
            out.append(((key,), f"the range is empty: [{value[0]:g}, {value[1]:g}] ({r.sources[key]})"))
    return out


def site_plan_problems(v) -> list:
    """Zones that overlap, entrances off the site's edge, fixed paths off the site, repeated names.

    Parameters
    ----------
    v : ProjectConfig or types.SimpleNamespace
        The project's values (as a rule, a namespace of them): ``site``, ``zones``, ``buildings``,
        ``entrances`` and ``paths``.

    Returns
    -------
    list of (tuple, str)
        The key path below the project (e.g. ``("zones", 1, "polygon")``) and the message, for:
        zones overlapping by more than 0.5 m² (zones may touch); a zone that covers no cell centre;
        a repeated zone name; an entrance outside the site, more than ``ENTRANCE_EDGE_M`` (1 m)
        from its edge, or on a building of kind ``"building"`` (its point or its cell's centre); a
        fixed path that leaves the site; zones without any entrance. Empty when the plan fits.
    """
    from shapely.geometry import LineString, Point, Polygon, box

    out = []
    width, depth = v.site.width_m, v.site.depth_m
    shapes = []
    for i, zone in enumerate(v.zones):
        poly = Polygon(zone.polygon)
        if not poly.is_valid:          # reported by the polygon rule
            shapes.append(None)
            continue
        for j, shape in enumerate(shapes):
            if shape is None:
                continue
            other, earlier = shape
            if poly.intersection(earlier).area > 0.5:
                out.append((("zones", i, "polygon"), f"overlaps zone {other!r} (zones[{j}]) by "
                            f"{poly.intersection(earlier).area:.1f} m²; zones may touch but not overlap"))
        shapes.append((zone.name, poly))
    cell = v.site.cell_size_m
    for i, zone in enumerate(v.zones):
        if shapes[i] is not None and not holds_a_cell_centre(shapes[i][1], cell, depth):
            out.append((("zones", i, "polygon"), f"covers no cell centre of the {cell:g} m grid "
                        f"({shapes[i][1].area:.2g} m²); enlarge it or remove the zone"))
    seen = {}
    for i, zone in enumerate(v.zones):
        if zone.name in seen:
            out.append((("zones", i, "name"), f"{zone.name!r} is already the name of zones[{seen[zone.name]}]"))
        seen.setdefault(zone.name, i)
    boundary = Polygon(v.site.boundary) if v.site.boundary is not None else None
    if boundary is not None and not boundary.is_valid:
        boundary = None                 # reported by the boundary's own rule
    area = boundary if boundary is not None else box(0.0, 0.0, width, depth)
    what = "site boundary" if boundary is not None else "site"
    if boundary is not None:
        for i, shape in enumerate(shapes):
            if shape is None:
                continue
            name, poly = shape
            outside = poly.difference(boundary).area
            if outside > 0.5:
                out.append((("zones", i, "polygon"), f"zone {name!r} reaches {outside:.1f} m² beyond the site "
                            "boundary; the design stays inside it"))
        for i, body in enumerate(v.water.bodies if v.water is not None else ()):
            if body.outline is not None and Polygon(body.outline).is_valid:
                outside = Polygon(body.outline).difference(boundary).area
                if outside > 0.5:
                    out.append((("water", "bodies", i, "outline"), f"reaches {outside:.1f} m² beyond the site "
                                "boundary"))
    edge = area.exterior
    for i, entrance in enumerate(v.entrances):
        x, y = entrance.point
        if not (0.0 <= x <= width and 0.0 <= y <= depth):
            out.append((("entrances", i, "point"), f"({x:g}, {y:g}) lies outside the {width:g} × {depth:g} m site"))
        elif edge.distance(Point(x, y)) > ENTRANCE_EDGE_M:
            out.append((("entrances", i, "point"), f"({x:g}, {y:g}) is {edge.distance(Point(x, y)):.1f} m from the "
                        f"{what}'s edge; an entrance lies on it (within {ENTRANCE_EDGE_M:g} m)"))
        else:
            # the entrance's grid cell (its centre) must not lie in a building: routes start there
            col = min(int(x / cell), int(round(width / cell)) - 1)
            row = min(int((depth - y) / cell), int(round(depth / cell)) - 1)
            centre = Point((col + 0.5) * cell, depth - (row + 0.5) * cell)
            for b, building in enumerate(v.buildings):
                footprint = Polygon(building.polygon).buffer(0)
                if building.kind == "building" and (footprint.covers(Point(x, y)) or footprint.covers(centre)):
                    out.append((("entrances", i, "point"), f"lies on building {building.name or b + 1!r}; "
                                "move it to open ground"))
    for i, path in enumerate(v.paths):
        line = LineString(path.points)
        if not area.buffer(ENTRANCE_EDGE_M if boundary is not None else 1e-9).contains(line):
            out.append((("paths", i, "points"), f"leaves the {width:g} × {depth:g} m site" if boundary is None
                        else "leaves the site boundary"))
    for key, items in (("buildings", v.buildings), ("entrances", v.entrances), ("paths", v.paths),
                       ("water", v.water.bodies if v.water is not None else ())):
        named = {}
        for i, item in enumerate(items):
            if item.name is None:
                continue
            if item.name in named:
                path = ("water", "bodies", i, "name") if key == "water" else (key, i, "name")
                where = f"water.bodies[{named[item.name]}]" if key == "water" else f"{key}[{named[item.name]}]"
                out.append((path, f"{item.name!r} is already the name of {where}"))
            named.setdefault(item.name, i)
    if v.zones and not v.entrances:
        out.append((("entrances",), "zones are given but no entrance: paths and accessibility start at an "
                                    "entrance on the site's edge"))
    return out


def templates_table() -> list[dict]:
    """Every preset as rows {template, kind, key, value, source} for `fractscape presets`."""
    rows = []
    db = database()
    for kind in ("functions", "groups"):
        for name, entry in db[kind].items():
            for key, item in entry.items():
                if key == "doc":
                    continue
                rows.append({"template": name, "kind": kind[:-1], "key": key, "value": item["value"],
                             "source": item["source"], "doc": entry["doc"]})
    return rows


def percentile(values, statistic: str) -> float:
    """The named statistic (p5 … p99, min, max) of ``values``.

    Parameters
    ----------
    values : array_like of float
        The sample (e.g. a zone's slopes).
    statistic : str
        ``"min"``, ``"max"`` or ``"p"`` and a percentile (``"p95"``).

    Returns
    -------
    float
        The minimum, maximum, or ``np.percentile`` at that percentile (NumPy's default linear
        interpolation).
    """
    import numpy as np

    if statistic == "max":
        return float(np.max(values))
    if statistic == "min":
        return float(np.min(values))
    return float(np.percentile(values, float(statistic[1:])))


def complement(statistic: str) -> str:
    """The lower percentile that pairs with an upper one for a spread (p95 → p5, max → min).

    Parameters
    ----------
    statistic : str
        ``"max"`` or ``"p"`` and an integer percentile (``"p95"``).

    Returns
    -------
    str
        ``"min"`` for ``"max"``, else ``"p"`` and 100 minus the percentile.
    """
    return "min" if statistic == "max" else f"p{100 - int(statistic[1:])}"


def within(value: float, low: float | None, high: float | None) -> bool:
    """Whether ``value`` is finite and lies within [low, high], with a tolerance of 1e-9.

    Parameters
    ----------
    value : float
        The measured value.
    low, high : float or None
        The bounds, inclusive; None: no bound on that side.

    Returns
    -------
    bool
        True when ``value`` ≥ ``low`` − 1e-9, ``value`` ≤ ``high`` + 1e-9 and ``value`` is finite.
    """
    return (low is None or value >= low - 1e-9) and (high is None or value <= high + 1e-9) and math.isfinite(value)



def terrain_checks(zone, height: np.ndarray, slope: np.ndarray, inside: np.ndarray) -> list[dict]:
    """A zone's terrain limits measured on its cells.

    Parameters
    ----------
    zone : ResolvedZone
        Its limits (``slope_max_deg``, ``slope_min_deg``, ``relief_max_m``) and the statistics
        they are checked at (``statistic``, ``lower_statistic``: a percentile or the maximum).
    height, slope : (rows, cols) float arrays
        The ground (m) and its slope (degrees, eq. (6)).
    inside : (rows, cols) bool array
        The zone's cells to measure (its ground, without buildings and banks).

    Returns
    -------
    list of dict
        One check per limit the zone has: ``constraint``, ``statistic``, ``target``, ``limit``,
        ``measured``, ``passed``, ``source``; none where ``inside`` holds no cell.
    """
    out = []
    if not inside.any():
        return out
    s = slope[inside]
    h = height[inside]
    if zone.slope_max_deg is not None:
        value = percentile(s, zone.statistic)
        out.append({"constraint": "slope_max_deg", "statistic": f"{zone.statistic} of slope (eq. (6))",
                    "target": f"≤ {zone.slope_max_deg:g}°", "limit": zone.slope_max_deg, "measured": value,
                    "passed": within(value, None, zone.slope_max_deg), "source": zone.sources["slope_max_deg"]})
    if zone.slope_min_deg is not None:
        value = percentile(s, zone.lower_statistic)
        out.append({"constraint": "slope_min_deg", "statistic": f"{zone.lower_statistic} of slope (eq. (6))",
                    "target": f"≥ {zone.slope_min_deg:g}°", "limit": zone.slope_min_deg, "measured": value,
                    "passed": within(value, zone.slope_min_deg, None), "source": zone.sources["slope_min_deg"]})
    if zone.relief_max_m is not None:
        low = complement(zone.statistic)
        value = percentile(h, zone.statistic) - percentile(h, low)
        out.append({"constraint": "relief_max_m", "statistic": f"{zone.statistic} − {low} of height",
                    "target": f"≤ {zone.relief_max_m:g} m", "limit": zone.relief_max_m, "measured": value,
                    "passed": within(value, None, zone.relief_max_m), "source": zone.sources["relief_max_m"]})
    return out

@domain_rule("function", "group", "slope_max_deg", "slope_min_deg", "coverage", "coverage_max", "arbor_species",
             "shrub_species", "theta_range_deg")
def _limits_meet(v):
    return limit_conflicts(v)


@domain_rule("site", "zones", "buildings", "entrances", "paths", "water")
def _site_plan_fits(v):
    return site_plan_problems(v)


#: the rules this package adds to the project's validation (fractscape.project)
DOMAIN_RULES = {ZoneConfig: [_limits_meet], ProjectConfig: [_site_plan_fits]}
