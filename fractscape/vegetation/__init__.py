"""Vegetation: the species library, the paper's tree model as L-system productions, planting regions,
placement by slope, and the planting schedule."""

__all__: list[str] = []   # modules: stage, regions, species, tree, lsystem, schedule
