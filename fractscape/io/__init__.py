"""Writers, one module per format. They know nothing of fractals: arrays,
metadata and a path in, a complete file out."""

__all__ = ["atomic", "dxf", "exr", "geotiff", "glb", "png", "raw", "report", "scene_gltf", "tables", "terrain_gltf", "vector",
           "vegetation_gltf", "water_gltf"]
