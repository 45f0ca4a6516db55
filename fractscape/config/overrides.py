"""``--set key.path=value`` overrides, applied to the parsed document before validation."""

from __future__ import annotations

from ..errors import ConfigError, Problem
from .yaml_loader import Document, parse_scalar_text


def apply_overrides(doc: Document, assignments: list[str]) -> list[dict]:
    """Apply ``key.path=value`` strings to ``doc`` in place.

    Values are read with the project file's YAML rules (``250`` is an int,
    ``[-0.7, 0.2]`` a list, ``true`` a bool). Returns the list recorded in the
    report: ``[{"key": "terrain.n_max", "value": 250}, ...]``.
    """
    problems: list[Problem] = []
    applied: list[dict] = []
    if assignments and doc.data is None:
        doc.data = {}
    for text in assignments:
        key, sep, raw = text.partition("=")
        parts = tuple(p.strip() for p in key.split("."))
        if not sep or not all(parts):
            problems.append(Problem("", f"--set expects key.path=value, got {text!r}",
                                    file=doc.file, source="--set"))
            continue
        try:
            value = parse_scalar_text(raw)
        except ConfigError as exc:
            problems.append(Problem(key, f"cannot read value {raw!r}: {exc.problems[0].message}",
                                    file=doc.file, source="--set"))
            continue
        if not isinstance(doc.data, dict):
            problems.append(Problem(key, "the document is not a mapping", file=doc.file, source="--set"))
            continue
        node = doc.data
        for i, part in enumerate(parts[:-1]):
            child = node.get(part)
            if child is None:
                child = node[part] = {}
            if not isinstance(child, dict):
                problems.append(Problem(".".join(parts[: i + 1]), "is not a section; cannot set "
                                        f"{key!r} inside it", file=doc.file, source="--set"))
                break
            node = child
        else:
            node[parts[-1]] = value
            doc.sources[parts] = "--set"
            applied.append({"key": key, "value": value})
    if problems:
        raise ConfigError(problems)
    return applied
