"""Exception hierarchy. Library code raises these; only the CLI turns them into
exit codes and one-line messages (see ``fractscape.cli``)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["FractscapeError", "Problem", "ConfigError", "UsageError", "ResourceError", "OutputError"]


class FractscapeError(Exception):
    """Root of every error fractscape raises on purpose."""

    exit_code = 1


@dataclass(frozen=True)
class Problem:
    """One thing wrong (or doubtful) in a project file.

    ``line`` and ``column`` are 1-based; ``None`` where the problem has no
    place in the file (a ``--set`` override, a missing key, a cross-field rule
    whose place is its parent section).
    """

    path: str          # dotted key path, e.g. "terrain.n_max" ("" for the document)
    message: str       # what was expected and what was found
    file: str | None = None
    line: int | None = None
    column: int | None = None
    source: str | None = None  # "--set" for overrides

    def format(self, *, severity: str = "error") -> str:
        where = self.file or "<project>"
        if self.source:
            where = f"{where} ({self.source})"
        elif self.line is not None:
            where = f"{where}:{self.line}"
            if self.column is not None:
                where = f"{where}:{self.column}"
        key = f"{self.path}: " if self.path else ""
        if severity == "error":
            return f"{where}: {key}{self.message}"
        return f"{where}: {severity}: {key}{self.message}; continuing"


class ConfigError(FractscapeError, ValueError):
    """A project file (or override) is invalid. Carries every problem found."""

    exit_code = 2

    def __init__(self, problems: list[Problem]):
        self.problems = list(problems)
        super().__init__("\n".join(p.format() for p in self.problems))


class UsageError(FractscapeError, ValueError):
    """A command-line argument is invalid (bad --threads, output clash...)."""

    exit_code = 2


class ResourceError(FractscapeError, ValueError):
    """A run would exceed memory or another resource limit; refused before allocating."""

    exit_code = 2


class OutputError(FractscapeError):
    """Outputs could not be written; nothing half-written is left behind."""

    exit_code = 1
