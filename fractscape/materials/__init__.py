"""Materials: splat weights by slope and height, the albedo, normals and their 8-bit maps."""

__all__: list[str] = []   # the stage: fractscape.materials.stage.MaterialsStage
