"""Site stage, the first step of a run with a site plan: the layout on the grid."""

from __future__ import annotations

from ..stage_spec import StageSpec
from .layout import site_layout

__all__ = ["SiteStage"]


class SiteStage:
    """Adds the object ``layout`` (:class:`fractscape.site.layout.SiteLayout`): zones, buildings and
    hard areas on the grid, read by the terrain (a zone's own N_max), the zones' shaping, water,
    paths, vegetation and the design checks."""

    name = "site"
    channels: dict = {}
    spec = StageSpec(config=("zones", "buildings", "design"), writes_objects=("layout",), kind="pointwise")

    def enabled(self, config) -> bool:
        return bool(config.zones or config.buildings)

    def peak_bytes(self, config) -> int:
        """Part of the design layer's estimate (``DesignChecksStage.peak_bytes``)."""
        return 0

    def run(self, ctx) -> None:
        ctx.objects["layout"] = site_layout(ctx.config, ctx.grid)
