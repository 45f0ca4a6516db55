"""Load a project with every check: the config's own and the feature packages' domain rules.

:mod:`fractscape.config` validates a project file against the typed model and imports no
feature package; the checks that need domain knowledge, species completeness against the species
library (:mod:`fractscape.vegetation.species`) and the zone presets' conflicts and the site
plan's fit (:mod:`fractscape.design.presets`), live with their features and are passed in here.
Every command loads projects through this module.
"""

from __future__ import annotations

from pathlib import Path

from . import config as _config
from .config import LoadedProject
from .design.presets import DOMAIN_RULES as _DESIGN_RULES
from .site.georef import DOMAIN_RULES as _GEOREF_RULES
from .site.plan import expand_plan
from .vegetation.species import DOMAIN_RULES as _VEGETATION_RULES

__all__ = ["DOMAIN_RULES", "LoadedProject", "load_project", "parse_project"]


def _merged(*tables: dict) -> dict:
    out: dict = {}
    for table in tables:
        for cls, rules in table.items():
            out.setdefault(cls, []).extend(rules)
    return out


#: model class -> the feature packages' rules for its sections
DOMAIN_RULES = _merged(_VEGETATION_RULES, _DESIGN_RULES, _GEOREF_RULES)


def _with_site_inputs(project: LoadedProject) -> LoadedProject:
    """The project with its existing ground and boundary on the grid (``site_inputs``)."""
    from dataclasses import replace

    from .site.ground import load_site_inputs

    inputs = load_site_inputs(project.config, project.base_dir)
    return project if inputs is None else replace(project, site_inputs=inputs)


def parse_project(raw: bytes | str, file: str = "<string>", overrides=(), base_dir: str | Path = ".") -> LoadedProject:
    """Validate project-file content with every rule: the config's own and the feature packages'.

    Parameters
    ----------
    raw : bytes or str
        The project file's content (UTF-8 bytes, or text).
    file : str, optional
        The name the problems and the result give the content (default ``"<string>"``).
    overrides : sequence of str, optional
        ``key.path=value`` assignments (``--set``), applied before validation.
    base_dir : str or Path, optional
        The folder the project's input files (``site.plan``, ``site.ground``) are relative to.

    Returns
    -------
    LoadedProject
        As :func:`fractscape.config.parse_project` returns it, validated with ``DOMAIN_RULES``,
        with the site plan's features merged in (:func:`fractscape.site.plan.expand_plan`) and the
        existing ground and boundary on the grid (``site_inputs``,
        :func:`fractscape.site.ground.load_site_inputs`).

    Raises
    ------
    ~fractscape.errors.ConfigError
        Listing every problem (one line each: file, line, key path, what was expected).
    """
    return _with_site_inputs(_config.parse_project(raw, file=file, overrides=overrides, domain_rules=DOMAIN_RULES,
                                                   expand=expand_plan, base_dir=base_dir))


def load_project(path: str | Path, overrides=()) -> LoadedProject:
    """Read and validate a project file with every rule (as :func:`parse_project`).

    Parameters
    ----------
    path : str or Path
        The project file.
    overrides : sequence of str, optional
        ``key.path=value`` assignments (``--set``), applied before validation.

    Returns
    -------
    LoadedProject
        As :func:`parse_project` returns it; input files are relative to the project file's folder.

    Raises
    ------
    ~fractscape.errors.ConfigError
        When the file cannot be read, or listing every problem (as :func:`parse_project`).
    """
    return _with_site_inputs(_config.load_project(path, overrides=overrides, domain_rules=DOMAIN_RULES,
                                                  expand=expand_plan))
