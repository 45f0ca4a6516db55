"""``--set key.path=value`` overrides, applied to the parsed document before validation."""

from __future__ import annotations

from ..errors import ConfigError, Problem
from .yaml_loader import Document, parse_scalar_text

__all__ = ["apply_overrides", "parse_key"]


def apply_overrides(doc: Document, assignments: list[str]) -> list[dict]:
    """Apply ``key.path=value`` strings to ``doc`` in place.

    Parameters
    ----------
    doc : Document
        The parsed project document. Its ``data`` is changed in place (an empty document becomes
        a mapping when there are assignments; a missing or null section on the way is created
        as an empty mapping), and each path set is recorded in ``doc.sources`` as ``"--set"``.
    assignments : list of str
        ``key.path=value`` strings, list items as ``key[0]`` (:func:`parse_key`).

    Returns
    -------
    list of dict
        The list recorded in the report, in the order applied:
        ``[{"key": "terrain.n_max", "value": 250}, ...]``.

    Raises
    ------
    ConfigError
        Listing every assignment that is malformed, whose value cannot be read, or that cannot be
        set (no such list entry, a path through a value that is not a section); each problem has
        source ``"--set"``.

    Notes
    -----
    Values are read with the project file's YAML rules (``250`` is an int,
    ``[-0.7, 0.2]`` a list, ``true`` a bool; :func:`fractscape.config.yaml_loader.parse_scalar_text`).
    """
    problems: list[Problem] = []
    applied: list[dict] = []
    if assignments and doc.data is None:
        doc.data = {}
    for text in assignments:
        key, sep, raw = text.partition("=")
        parts = parse_key(key)
        if not sep or parts is None:
            problems.append(Problem("", f"--set expects key.path=value (list items as key[0]), got {text!r}",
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
            where = _format(parts[: i + 1])
            if isinstance(part, int):
                if not isinstance(node, list) or not -len(node) <= part < len(node):
                    size = f"has {len(node)} entries" if isinstance(node, list) else "is not a list"
                    problems.append(Problem(where, f"{_format(parts[:i]) or 'the document'} {size}; cannot set "
                                            f"{key!r}", file=doc.file, source="--set"))
                    break
                child = node[part]
            else:
                if not isinstance(node, dict):
                    problems.append(Problem(where, "is not a section; cannot set "
                                            f"{key!r} inside it", file=doc.file, source="--set"))
                    break
                child = node.get(part)
                if child is None:
                    child = node[part] = {}
            if not isinstance(child, (dict, list)):
                problems.append(Problem(where, "is not a section; cannot set "
                                        f"{key!r} inside it", file=doc.file, source="--set"))
                break
            node = child
        else:
            last = parts[-1]
            if isinstance(last, int):
                if not isinstance(node, list) or not -len(node) <= last < len(node):
                    problems.append(Problem(key, "no such list entry", file=doc.file, source="--set"))
                    continue
            elif not isinstance(node, dict):
                problems.append(Problem(key, "is not inside a section", file=doc.file, source="--set"))
                continue
            node[last] = value
            doc.sources[parts] = "--set"
            applied.append({"key": key, "value": value})
    if problems:
        raise ConfigError(problems)
    return applied


def parse_key(key: str) -> tuple | None:
    """Split a key path into its parts: 'water.bodies[0].dimension' → ('water', 'bodies', 0, 'dimension').

    Parameters
    ----------
    key : str
        Dot-separated names (``[A-Za-z_][A-Za-z0-9_]*``), each followed by any list indices
        in brackets (``[0]``); whitespace around the key and its pieces is ignored.

    Returns
    -------
    tuple of str and int, or None
        The names (str) and indices (int) in order; None if malformed.
    """
    import re

    parts: list = []
    for piece in key.strip().split("."):
        match = re.fullmatch(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)", piece.strip())
        if not match:
            return None
        parts.append(match.group(1))
        parts.extend(int(i) for i in re.findall(r"\[(\d+)\]", match.group(2)))
    return tuple(parts) if parts else None


def _format(parts) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out
