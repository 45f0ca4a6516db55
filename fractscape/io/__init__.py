"""Writers, one module per format. They know nothing of fractals: arrays,
metadata and a path in, a complete file out."""
