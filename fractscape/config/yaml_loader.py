"""Safe YAML loading that keeps the place of every value.

PyYAML's ``safe_load`` accepts duplicate keys silently (the last one wins) and
builds alias bombs ("billion laughs") as shared references that explode only
when the document is walked. This loader composes the node tree itself, so it

* rejects duplicate keys, naming both lines;
* caps the number of aliases and the number of nodes the document expands to;
* refuses tags that would construct Python objects (only YAML's core tags);
* reads ``1e3`` as a float (PyYAML follows YAML 1.1 and reads it as a string);
* records the (line, column) of every key and value, so that validation errors
  can name the place in the file.

Paths are tuples of mapping keys (str) and sequence indices (int).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

import yaml

from ..errors import ConfigError, Problem

__all__ = ["Path", "MAX_ALIASES", "MAX_NODES", "format_path", "Document", "parse_document", "parse_scalar_text"]

Path = tuple  # tuple[str | int, ...]

MAX_ALIASES = 100
MAX_NODES = 100_000

_CORE_TAGS = {
    "tag:yaml.org,2002:map",
    "tag:yaml.org,2002:seq",
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
}


def format_path(path: Path) -> str:
    """A key path as messages show it: ``("terrain", "window", "centre", 0)`` -> ``"terrain.window.centre[0]"``.

    Parameters
    ----------
    path : tuple of str and int
        Mapping keys (str) and sequence indices (int), from the top level down.

    Returns
    -------
    str
        The keys joined by dots, each index as ``[i]``; ``""`` for the empty path.
    """
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


@dataclass
class Document:
    """A loaded YAML document: plain Python data plus where each piece came from."""

    data: Any
    file: str
    positions: dict = field(default_factory=dict)       # path -> (line, col) of the value
    key_positions: dict = field(default_factory=dict)   # path -> (line, col) of the key
    sources: dict = field(default_factory=dict)         # path -> "--set" for overrides
    external: dict = field(default_factory=dict)        # path -> (file, place): items read from another
                                                        # file (a site plan's features)

    def problem(self, path: Path, message: str, *, at_key: bool = False) -> Problem:
        """A Problem located at ``path``, or at its nearest located ancestor; an item read from
        another file (``external``) names that file and the place in it."""
        probe = tuple(path)
        for cut in range(len(probe), 0, -1):
            if probe[:cut] in self.external:
                file, place = self.external[probe[:cut]]
                return Problem(format_path(path), message, file=file, source=place)
        for cut in range(len(probe), 0, -1):   # a value set (or inside a section set) by --set
            if probe[:cut] in self.sources:
                return Problem(format_path(path), message, file=self.file, source=self.sources[probe[:cut]])
        while True:
            table = self.key_positions if at_key and probe in self.key_positions else self.positions
            if probe in table:
                line, col = table[probe]
                return Problem(format_path(path), message, file=self.file, line=line, column=col)
            if not probe:
                return Problem(format_path(path), message, file=self.file)
            probe = probe[:-1]


class _Limit(Exception):
    def __init__(self, message: str, mark=None):
        super().__init__(message)
        self.line = mark.line + 1 if mark is not None else None
        self.column = mark.column + 1 if mark is not None else None


class _Loader(yaml.SafeLoader):
    """SafeLoader that counts aliases while composing."""

    def __init__(self, stream):
        super().__init__(stream)
        self.alias_count = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self.alias_count += 1
            if self.alias_count > MAX_ALIASES:
                raise _Limit(f"more than {MAX_ALIASES} aliases; a project file needs none "
                             "(refusing a possible alias bomb)", self.peek_event().start_mark)
        return super().compose_node(parent, index)


# libyaml's parser, where PyYAML was built with it: it composes a project in a fraction of a
# millisecond where the pure-Python composer takes 10–20 ms, which every run pays three times
# (project, species library, templates). Documents it cannot take cleanly go through _Loader,
# so every message a user sees comes from one parser.
_FastLoader = getattr(yaml, "CSafeLoader", None)
if _FastLoader is not None:
    _FastLoader = type("_FastLoader", (_FastLoader,), {})

# YAML 1.2 floats such as 1e3 or 2E-4 (no dot) are strings under PyYAML's 1.1 rules.
for _cls in filter(None, (_Loader, _FastLoader)):
    _cls.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
        list("-+0123456789"),
    )


def _alias_count(root) -> int:
    """References to a node already met, in a composed tree: the document's aliases."""
    seen, count, todo = {id(root)}, 0, [root]
    while todo:
        node = todo.pop()
        if not isinstance(node, (yaml.MappingNode, yaml.SequenceNode)):
            continue
        children = [n for pair in node.value for n in pair] if isinstance(node, yaml.MappingNode) else node.value
        for child in children:
            if id(child) in seen:
                count += 1
            else:
                seen.add(id(child))
                todo.append(child)
    return count


def _fast_root(text: str):
    """(loader, root node) from libyaml, or None where it is missing or the document is not clean
    (a syntax error, several documents, too many aliases): the pure-Python loader then reports it."""
    if _FastLoader is None:
        return None
    loader = _FastLoader(text)
    try:
        root = loader.get_single_node()
    except yaml.YAMLError:
        loader.dispose()
        return None
    if root is not None and _alias_count(root) > MAX_ALIASES:
        loader.dispose()
        return None
    return loader, root


def _pos(node) -> tuple[int, int]:
    return node.start_mark.line + 1, node.start_mark.column + 1


class _Builder:
    def __init__(self, loader: _Loader, doc: Document):
        self.loader = loader
        self.doc = doc
        self.nodes = 0
        self.problems: list[Problem] = []
        self.open: set[int] = set()   # ids of the collections being built (cycle check)

    def build(self, node, path: Path) -> Any:
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise _Limit(
                f"the document expands to more than {MAX_NODES} nodes "
                "(aliases referring to aliases?); refusing to walk it"
            )
        self.doc.positions[path] = _pos(node)
        if node.tag not in _CORE_TAGS:
            self.problems.append(self.doc.problem(
                path, f"YAML tag {node.tag!r} is not allowed (only plain values, lists and mappings)"))
            return None
        if isinstance(node, (yaml.MappingNode, yaml.SequenceNode)):
            if id(node) in self.open:
                raise _Limit("an alias refers to a collection that contains it (a recursive "
                             "document); a project file cannot be recursive", node.start_mark)
            self.open.add(id(node))
            try:
                return self.build_collection(node, path)
            finally:
                self.open.discard(id(node))
        try:
            return self.loader.construct_object(node, deep=True)
        except yaml.YAMLError as exc:  # e.g. an invalid timestamp
            self.problems.append(self.doc.problem(path, f"cannot read value: {exc}"))
            return None

    def build_collection(self, node, path: Path) -> Any:
        if isinstance(node, yaml.MappingNode):
            out: dict = {}
            seen: dict = {}
            for key_node, value_node in node.value:
                if not isinstance(key_node, yaml.ScalarNode):
                    self.problems.append(self.doc.problem(path, "mapping keys must be plain strings"))
                    continue
                key = key_node.value
                kpath = path + (key,)
                if key in seen:
                    line, col = _pos(key_node)
                    self.problems.append(Problem(
                        format_path(kpath),
                        f"duplicate key (first defined on line {seen[key]})",
                        file=self.doc.file, line=line, column=col))
                    continue
                seen[key] = _pos(key_node)[0]
                self.doc.key_positions[kpath] = _pos(key_node)
                out[key] = self.build(value_node, kpath)
            return out
        return [self.build(item, path + (i,)) for i, item in enumerate(node.value)]


def _decode(raw: bytes, file: str) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = raw[: exc.start]
        line = before.count(b"\n") + 1
        col = exc.start - (before.rfind(b"\n") + 1) + 1
        raise ConfigError([Problem(
            "", f"file is not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})",
            file=file, line=line, column=col)]) from None


def _reader_problem(exc, text: str, file: str) -> Problem:
    """A Problem for characters YAML does not allow (control characters, NUL …)."""
    position = getattr(exc, "position", 0) or 0
    line = text.count("\n", 0, position) + 1
    column = position - (text.rfind("\n", 0, position) + 1) + 1
    character = getattr(exc, "character", "")
    code = f"U+{ord(character):04X}" if isinstance(character, str) and character else repr(character)
    return Problem("", f"character {code} is not allowed in a YAML file", file=file, line=line, column=column)


def parse_document(raw: bytes | str, file: str = "<string>") -> Document:
    """Parse one YAML document into a :class:`Document`.

    Parameters
    ----------
    raw : bytes or str
        The document: UTF-8 bytes, or text.
    file : str, optional
        The name its problems give (default ``"<string>"``).

    Returns
    -------
    Document
        Its plain data (mappings, lists and scalars) and the 1-based (line, column) of every value
        and key. An empty document gives ``data=None``.

    Raises
    ------
    ConfigError
        For non-UTF-8 bytes, characters YAML does not allow, syntax errors, several documents
        in one file, duplicate keys, forbidden tags and alias bombs (more than ``MAX_ALIASES``
        aliases, or more than ``MAX_NODES`` nodes once expanded).
    """
    text = _decode(raw, file) if isinstance(raw, bytes) else raw
    doc = Document(data=None, file=file)
    try:
        loader = _Loader(text)
    except yaml.reader.ReaderError as exc:
        raise ConfigError([_reader_problem(exc, text, file)]) from None
    fast = _fast_root(text)
    if fast is not None:
        loader.dispose()
        loader, root = fast
    try:
        try:
            if fast is None:
                root = loader.get_single_node()
        except yaml.composer.ComposerError as exc:
            if "expected a single document" in str(exc):
                mark = exc.problem_mark
                raise ConfigError([Problem(
                    "", "the file holds more than one YAML document; a project file is one mapping",
                    file=file, line=mark.line + 1 if mark else None)]) from None
            raise
        if root is None:
            return doc
        builder = _Builder(loader, doc)
        doc.data = builder.build(root, ())
        if builder.problems:
            raise ConfigError(builder.problems)
        return doc
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        what = exc.problem or str(exc)
        if exc.context:
            what = f"{exc.context}, {what}"
        raise ConfigError([Problem(
            "", f"YAML syntax error: {what}", file=file,
            line=mark.line + 1 if mark else None,
            column=mark.column + 1 if mark else None)]) from None
    except yaml.reader.ReaderError as exc:
        raise ConfigError([_reader_problem(exc, text, file)]) from None
    except _Limit as exc:
        raise ConfigError([Problem("", str(exc), file=file, line=exc.line, column=exc.column)]) from None
    except yaml.YAMLError as exc:
        raise ConfigError([Problem("", f"YAML error: {exc}", file=file)]) from None
    finally:
        loader.dispose()


def parse_scalar_text(text: str) -> Any:
    """Parse the value part of ``--set key=value`` with the same YAML rules.

    Parameters
    ----------
    text : str
        The value as given on the command line.

    Returns
    -------
    object
        Its plain data (int, float, bool, str, list, dict), None for an empty value.

    Raises
    ------
    ConfigError
        As :func:`parse_document` raises it (its file is ``"--set"``).
    """
    doc = parse_document(text, file="--set")
    return doc.data
