"""fractscape: fractal landscapes for residential landscape design.

Public API (importing this package does not import Numba)::

    from fractscape import load_project, generate
    project = load_project("configs/community_a.yaml", overrides=["terrain.n_max=250"])
    result = generate(project, "out/a", threads=2)

Kernels: :func:`fractscape.kernels.escape_time.escape_time`, :func:`fractscape.kernels.slope.slope_deg`.
"""

from ._version import __version__
from .config import LoadedProject
from .project import load_project, parse_project
from .errors import ConfigError, FractscapeError

__all__ = ["__version__", "load_project", "parse_project", "LoadedProject", "generate",
           "FractscapeError", "ConfigError"]


def generate(project, out_dir, **kwargs):
    """Run the pipeline (see :func:`fractscape.pipeline.generate`)."""
    from .pipeline import generate as _generate

    return _generate(project, out_dir, **kwargs)
