"""Terrain: one Mandelbrot field (paper II.B) or fractal layers across scales (III.B.1), measured."""

__all__: list[str] = []   # the stage: fractscape.terrain.stage.TerrainStage
