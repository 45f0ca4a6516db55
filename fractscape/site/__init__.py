"""The site: its frame (SiteGrid, the one coordinate convention of every output), polygons on the
grid and the site layout, the first step of a run with a site plan."""

__all__: list[str] = []   # import the modules: frame, rasterise, layout, stage
