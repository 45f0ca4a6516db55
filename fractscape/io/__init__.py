"""Writers, one module per format. They know nothing of fractals: arrays,
metadata and a path in, a complete file out."""

__all__ = ["atomic", "exr", "glb", "png", "raw", "report", "scene_gltf", "tables", "terrain_gltf",
           "vegetation_gltf", "water_gltf"]
