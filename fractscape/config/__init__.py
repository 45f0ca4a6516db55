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


def parse_project(raw: bytes | str, file: str = "<string>", overrides=(), *, domain_rules=None) -> LoadedProject:
    """Validate project-file content; raise :class:`ConfigError` listing every problem.

    Without ``domain_rules`` only the model's own rules run (types, ranges, cross-field rules
    of the config itself); :func:`fractscape.project.parse_project` adds the feature packages'.
    """
    data = raw.encode("utf-8") if isinstance(raw, str) else raw
    doc = parse_document(data, file=file)
    applied = apply_overrides(doc, list(overrides))
    config, warnings = build(ProjectConfig, doc, domain_rules)
    return LoadedProject(config=config, file=file, sha256=hashlib.sha256(data).hexdigest(),
                         overrides=applied, warnings=warnings)


def load_project(path: str | Path, overrides=(), *, domain_rules=None) -> LoadedProject:
    """Read and validate a project file (``domain_rules`` as for :func:`parse_project`)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError([Problem("", f"cannot read the file: {exc.strerror}", file=str(path))]) from None
    return parse_project(raw, file=str(path), overrides=overrides, domain_rules=domain_rules)
