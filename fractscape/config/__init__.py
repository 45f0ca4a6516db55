"""Project files: safe YAML loading, the typed model, validation and overrides.

Nothing here imports Numba, so ``fractscape validate`` answers at once, and nothing here imports
a feature package: the checks that need domain knowledge (the species library, the zone presets)
are rules the feature packages own, passed in as ``domain_rules``; :mod:`fractscape.project`
loads a project with all of them.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ConfigError, Problem
from .model import OutputConfig, ProjectConfig, SiteConfig, TerrainConfig, WindowConfig
from .overrides import apply_overrides
from .validate import build
from .yaml_loader import parse_document

__all__ = [
    "LoadedProject", "load_project", "parse_project",
    "ProjectConfig", "SiteConfig", "TerrainConfig", "WindowConfig", "OutputConfig",
]


@dataclass(frozen=True)
class LoadedProject:
    """A validated project with what the report needs to know about its origin."""

    config: ProjectConfig
    file: str
    sha256: str
    overrides: list = field(default_factory=list)
    warnings: list = field(default_factory=list)   # list[Problem]
    #: what the project read from other files (the existing ground on the grid, the inputs'
    #: sha256): set by :func:`fractscape.project.load_project`, None without such files
    site_inputs: object = None
    base_dir: str = "."                             # the folder relative input paths start from


def parse_project(raw: bytes | str, file: str = "<string>", overrides=(), *, domain_rules=None, expand=None,
                  base_dir: str | Path = ".") -> LoadedProject:
    """Validate project-file content; raise :class:`ConfigError` listing every problem.

    Parameters
    ----------
    raw : bytes or str
        The project file's content: UTF-8 bytes, or a str (encoded as UTF-8).
    file : str, optional
        The name the problems and the result give the content (default ``"<string>"``).
    overrides : sequence of str, optional
        ``key.path=value`` assignments (``--set``), applied to the parsed document before
        validation (:func:`fractscape.config.overrides.apply_overrides`).
    domain_rules : dict, optional
        Model class → list of more cross-field rules (functions marked with
        :func:`fractscape.config.fields.domain_rule`) that the feature packages own; they run
        like the model's own rules (:func:`fractscape.config.validate.build`).
    expand : callable, optional
        ``expand(doc, base_dir)``, called on the parsed document (after the overrides) before
        validation: it may add items read from other files (a site plan's features), recording
        their places in ``doc.external`` so their problems name that file; it raises
        :class:`ConfigError` for files it cannot read.
    base_dir : str or Path, optional
        The folder input paths of the project are relative to (the project file's folder).

    Returns
    -------
    LoadedProject
        The validated config, ``file``, the SHA-256 (hex) of the content's bytes as given (before
        the overrides), the overrides applied (``[{"key": ..., "value": ...}, ...]``) and the
        warnings (values outside their recommended range).

    Raises
    ------
    ConfigError
        Listing every problem: the YAML (:func:`fractscape.config.yaml_loader.parse_document`),
        the overrides, and the types, ranges and rules of the model.

    Notes
    -----
    Without ``domain_rules`` only the model's own rules run (types, ranges, cross-field rules
    of the config itself); :func:`fractscape.project.parse_project` adds the feature packages'.
    """
    data = raw.encode("utf-8") if isinstance(raw, str) else raw
    doc = parse_document(data, file=file)
    applied = apply_overrides(doc, list(overrides))
    if expand is not None:
        expand(doc, Path(base_dir))
    config, warnings = build(ProjectConfig, doc, domain_rules)
    return LoadedProject(config=config, file=file, sha256=hashlib.sha256(data).hexdigest(),
                         overrides=applied, warnings=warnings, base_dir=str(base_dir))


def load_project(path: str | Path, overrides=(), *, domain_rules=None, expand=None) -> LoadedProject:
    """Read and validate a project file.

    Parameters
    ----------
    path : str or Path
        The project file; its path is the ``file`` of the result and of every problem.
    overrides : sequence of str, optional
        ``key.path=value`` assignments, as for :func:`parse_project`.
    domain_rules, expand : optional
        As for :func:`parse_project`; input paths are relative to the file's folder.

    Returns
    -------
    LoadedProject
        As :func:`parse_project` returns it.

    Raises
    ------
    ConfigError
        When the file cannot be read (one problem naming the OS error), or as
        :func:`parse_project` raises it.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError([Problem("", f"cannot read the file: {exc.strerror}", file=str(path))]) from None
    return parse_project(raw, file=str(path), overrides=overrides, domain_rules=domain_rules, expand=expand,
                         base_dir=path.parent)
