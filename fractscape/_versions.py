"""Versions of Python and the libraries that shape fractscape's outputs."""

from __future__ import annotations

import platform
import sys
from importlib import metadata

from ._version import __version__

__all__ = ["DEPENDENCIES", "versions", "show_versions"]

#: every installed distribution whose release can change an output's bytes (array maths, JIT,
#: geometry, triangulation, contouring, layout, image and EXR encoding, GeoTIFF, GeoPackage and DXF
#: writing with their bundled GDAL and PROJ, survey reading), and the two that parse the project; ``fractscape check`` compares byte for byte only where all of them are equal
DEPENDENCIES = ("numpy", "numba", "llvmlite", "scipy", "shapely", "contourpy", "mapbox-earcut", "OpenEXR",
                "trimesh", "fast-simplification", "matplotlib", "kiwisolver", "pyparsing", "fonttools", "Pillow",
                "PyYAML", "click", "platformdirs", "rasterio", "pyogrio", "pyproj", "ezdxf", "laspy", "pythoncdt")


def versions() -> dict[str, str]:
    """``{"fractscape": …, "python": …, "numpy": …, …}``; "not installed" where missing."""
    out = {"fractscape": __version__, "python": platform.python_version()}
    for name in DEPENDENCIES:
        try:
            out[name.lower()] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name.lower()] = "not installed"
    return out


def show_versions() -> str:
    lines = [f"{k:<13}{v}" for k, v in versions().items()]
    lines.append(f"{'platform':<13}{platform.platform()} ({sys.platform})")
    return "\n".join(lines)
