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
    """Run the pipeline (see :func:`fractscape.pipeline.generate`).

    Parameters
    ----------
    project : LoadedProject
        A validated project (:func:`load_project`).
    out_dir : str or Path
        The output folder.
    **kwargs
        Passed on to :func:`fractscape.pipeline.generate`: ``threads``, ``force``, ``progress``,
        ``max_memory_bytes``.

    Returns
    -------
    RunResult
        As :func:`fractscape.pipeline.generate` returns it.

    Raises
    ------
    ResourceError, OutputError
        As :func:`fractscape.pipeline.generate` raises them.

    Notes
    -----
    :mod:`fractscape.pipeline` (and with it Numba) is imported only when this is called.
    """
    from .pipeline import generate as _generate

    return _generate(project, out_dir, **kwargs)
