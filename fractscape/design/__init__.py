"""The design layer: zone presets, shaping, paths and routing, the checks and the conventional layout."""

__all__: list[str] = []   # modules: presets, shaping, network, routing, paths, checks, conventional
