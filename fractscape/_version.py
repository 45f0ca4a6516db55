"""Single source of the package version (read by pyproject.toml and the cache key)."""

__version__ = "0.1.0"
