"""The site's place in the world: its CRS, the offset and rotation of the site frame.

One georeference for every output (``site.crs``, ``site.origin_m``, ``site.vertical_crs``,
``site.rotation_deg``). A site point (x, y) in the site frame (docs/site-frame.md) lies at the
world point

    E = E₀ + x·cos θ − y·sin θ,    N = N₀ + x·sin θ + y·cos θ

(θ the rotation of the site's x axis counter-clockwise from east, (E₀, N₀) = ``origin_m``).
Heights are never changed. Without a CRS the world frame is the site frame shifted by the
origin, and GIS files carry a local engineering CRS in metres (:data:`LOCAL_CRS_WKT`): a GIS file
with no CRS at all is drawn in the wrong place without a warning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config.fields import domain_rule

__all__ = ["LOCAL_CRS_WKT", "Georef", "crs_problem", "same_crs", "DOMAIN_RULES"]

#: the CRS of GIS files of a site without ``site.crs``: a Cartesian frame in metres, east and north
LOCAL_CRS_WKT = ('ENGCRS["fractscape site frame (no CRS given)",EDATUM["site origin"],CS[Cartesian,2],'
                 'AXIS["easting (X)",east,ORDER[1],LENGTHUNIT["metre",1]],'
                 'AXIS["northing (Y)",north,ORDER[2],LENGTHUNIT["metre",1]]]')


def _epsg(text: str) -> int | None:
    head, _, code = text.strip().partition(":")
    if head.upper() != "EPSG" or not code.isdigit():
        return None
    return int(code)


def crs_problem(text: str, *, vertical: bool = False) -> str | None:
    """Why ``text`` is not an acceptable CRS of ``site.crs`` (``vertical``: ``site.vertical_crs``).

    Parameters
    ----------
    text : str
        ``"EPSG:<code>"``.
    vertical : bool
        Check for a vertical CRS in metres instead of a projected CRS in metres.

    Returns
    -------
    str or None
        The message (what was expected, what was found), or None when it is acceptable.
    """
    from pyproj import CRS
    from pyproj.exceptions import CRSError

    code = _epsg(text)
    what = "a vertical CRS" if vertical else "a projected CRS in metres"
    if code is None:
        return f"expected 'EPSG:<code>' of {what}, got {text!r}"
    try:
        crs = CRS.from_epsg(code)
    except CRSError:
        return f"EPSG:{code} is not a CRS in the EPSG database (PROJ)"
    if vertical:
        if not crs.is_vertical:
            return f"EPSG:{code} ({crs.name}) is not a vertical CRS"
    elif not crs.is_projected:
        return (f"EPSG:{code} ({crs.name}) is not a projected CRS; site metres need one in metres "
                "(e.g. a UTM zone)")
    units = {axis.unit_name for axis in crs.axis_info}
    if units != {"metre"}:
        return f"EPSG:{code} ({crs.name}) is in {', '.join(sorted(units))}, not metres"
    return None


@domain_rule("crs", "vertical_crs")
def _crs_is_projected_in_metres(v):
    out = []
    if v.crs:
        problem = crs_problem(v.crs)
        if problem:
            out.append((("crs",), problem))
    if v.vertical_crs:
        problem = crs_problem(v.vertical_crs, vertical=True)
        if problem:
            out.append((("vertical_crs",), problem))
    return out


@dataclass(frozen=True)
class Georef:
    """Where the site frame lies in the world, and the CRS GIS outputs carry."""

    origin_m: tuple = (0.0, 0.0)
    crs: str = ""              # "EPSG:25832" or "" (none: a local engineering CRS)
    vertical_crs: str = ""
    rotation_deg: float = 0.0

    @classmethod
    def from_site(cls, site) -> "Georef":
        """The georeference of a :class:`fractscape.config.SiteConfig`."""
        return cls(origin_m=(float(site.origin_m[0]), float(site.origin_m[1])), crs=site.crs,
                   vertical_crs=site.vertical_crs, rotation_deg=float(site.rotation_deg))

    @property
    def is_real(self) -> bool:
        """Whether a projected CRS places the site on the Earth."""
        return bool(self.crs)

    @property
    def rotated(self) -> bool:
        return self.rotation_deg != 0.0

    def _cos_sin(self) -> tuple[float, float]:
        theta = math.radians(self.rotation_deg)
        return (math.cos(theta), math.sin(theta)) if self.rotated else (1.0, 0.0)

    def to_world(self, x, y):
        """World (E, N) of site points (x, y), in metres."""
        c, s = self._cos_sin()
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        return self.origin_m[0] + c * x - s * y, self.origin_m[1] + s * x + c * y

    def to_site(self, e, n):
        """Site (x, y) of world points (E, N), in metres (the inverse of :meth:`to_world`)."""
        c, s = self._cos_sin()
        de = np.asarray(e, dtype=np.float64) - self.origin_m[0]
        dn = np.asarray(n, dtype=np.float64) - self.origin_m[1]
        return c * de + s * dn, -s * de + c * dn

    def crs_wkt(self) -> str:
        """The CRS of GIS outputs as WKT2: site.crs, compound with site.vertical_crs where given,
        or the local engineering CRS."""
        from pyproj import CRS

        if not self.crs:
            return LOCAL_CRS_WKT
        if self.vertical_crs:
            return CRS.from_user_input(f"{self.crs}+{_epsg(self.vertical_crs)}").to_wkt()
        return CRS.from_user_input(self.crs).to_wkt()

    def horizontal_crs(self):
        """site.crs as a ``pyproj.CRS`` (None without one)."""
        from pyproj import CRS

        return CRS.from_user_input(self.crs) if self.crs else None


def same_crs(a, b) -> bool:
    """Whether two ``pyproj.CRS`` are the same horizontal CRS (EPSG codes when both have one)."""
    if a is None or b is None:
        return a is b
    a, b = (c.sub_crs_list[0] if c.is_compound else c for c in (a, b))
    ca, cb = a.to_epsg(min_confidence=70), b.to_epsg(min_confidence=70)
    if ca is not None and cb is not None:
        return ca == cb
    return a.equals(b, ignore_axis_order=True)


#: model class -> the georeference's rules
def _domain_rules():
    from ..config.model import SiteConfig

    return {SiteConfig: [_crs_is_projected_in_metres]}


DOMAIN_RULES = _domain_rules()
