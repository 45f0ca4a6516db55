"""Turn a parsed :class:`Document` into typed model objects, collecting every problem.

Errors (wrong type, out of limits, unknown or missing keys, cross-field rules)
are all gathered and raised together as one :class:`ConfigError`; values that
are valid but outside their recommended range become warnings.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from types import SimpleNamespace
from typing import Any

from ..errors import ConfigError, Problem
from .fields import Spec, format_number, rules, specs
from .yaml_loader import Document, Path, format_path

__all__ = ["INVALID", "build"]


def _describe(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"string {value!r}"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    return repr(value)


INVALID = object()   # a value that failed validation (its problem is already recorded)
_NUMBER = Spec(kind="float", doc="")
_POINT = Spec(kind="vec2", doc="")


class _Validator:
    def __init__(self, doc: Document, domain_rules=None):
        self.doc = doc
        self.domain_rules = domain_rules or {}
        self.errors: list[Problem] = []
        self.warnings: list[Problem] = []

    def error(self, path: Path, message: str, *, at_key: bool = False) -> None:
        self.errors.append(self.doc.problem(path, message, at_key=at_key))

    def section(self, cls: type, data: Any, path: Path):
        fields = specs(cls)
        if data is None:
            data = {}
        if not isinstance(data, dict):
            self.error(path, f"expected a mapping with keys {', '.join(fields)}, got {_describe(data)}")
            return INVALID
        for key in data:
            if key not in fields:
                hint = difflib.get_close_matches(str(key), list(fields), n=1)
                tip = f"; did you mean {hint[0]!r}?" if hint else f"; expected one of {', '.join(fields)}"
                self.error(path + (key,), f"unknown key{tip}", at_key=True)
        values = {}
        for name, spec in fields.items():
            sub = path + (name,)
            if name not in data:
                if spec.kind == "section" and not spec.nullable:
                    value = self.section(spec.section, None, sub)
                elif spec.required:
                    self.error(path, f"missing required key {name!r} ({spec.describe_expected()})")
                    value = INVALID
                else:
                    value = spec.default
            else:
                value = self.value(spec, data[name], sub)
            values[name] = value
        ok = all(v is not INVALID for v in values.values())
        for check in rules(cls) + list(self.domain_rules.get(cls, ())):
            if all(values[f] is not INVALID for f in check.rule_fields):
                for subpath, message in check(SimpleNamespace(**values)):
                    target = path + tuple(subpath)
                    external = any(target[:k] in self.doc.external for k in range(1, len(target) + 1))
                    if target not in self.doc.positions and not external:   # e.g. a default: point at a key that is there
                        given = [path + (f,) for f in check.rule_fields if path + (f,) in self.doc.positions]
                        target = given[0] if given else target
                    located = self.doc.problem(target, message)
                    self.errors.append(dataclasses.replace(located, path=format_path(path + tuple(subpath))))
                    ok = False
        return cls(**values) if ok else INVALID

    def value(self, spec: Spec, value: Any, path: Path):
        """A given value of any kind (``INVALID`` after reporting a problem)."""
        if value is None and spec.nullable:
            return None
        if spec.kind == "section":
            return self.section(spec.section, value, path)
        if spec.kind == "list":
            if value is None:
                return spec.default
            if not isinstance(value, list):
                self.error(path, f"expected {spec.describe_expected()}, got {_describe(value)}")
                return INVALID
            if spec.max_items is not None and len(value) > spec.max_items:
                self.error(path, f"expected at most {spec.max_items} entries, got {len(value)}")
                return INVALID
            items = [self.section(spec.section, item, path + (i,)) for i, item in enumerate(value)]
            return INVALID if any(item is INVALID for item in items) else tuple(items)
        if spec.kind == "points":
            if not isinstance(value, list) or len(value) < spec.min_items:
                self.error(path, f"expected {spec.describe_expected()}, got {_describe(value)}")
                return INVALID
            if spec.max_items is not None and len(value) > spec.max_items:
                self.error(path, f"expected at most {spec.max_items} points, got {len(value)}")
                return INVALID
            points = [self.leaf(_POINT, item, path + (i,)) for i, item in enumerate(value)]
            return INVALID if any(p is INVALID for p in points) else tuple(points)
        return self.leaf(spec, value, path)

    def leaf(self, spec: Spec, value: Any, path: Path):
        expected = spec.describe_expected()
        kind = spec.kind
        if kind == "bool":
            if isinstance(value, bool):
                return value
        elif kind == "str":
            if isinstance(value, str):
                return value
        elif kind == "choice":
            if not isinstance(value, (bool, list, dict)) and value in spec.choices:
                return spec.choices[spec.choices.index(value)]
            if isinstance(value, str) and all(isinstance(c, str) for c in spec.choices):
                hint = difflib.get_close_matches(value, list(spec.choices), n=1)
                if hint:
                    self.error(path, f"expected {expected}, got {value!r}; did you mean {hint[0]!r}?")
                    return INVALID
        elif kind == "vec2":
            if isinstance(value, list) and len(value) == 2:
                numbers = [self.leaf(_NUMBER, item, path + (i,)) for i, item in enumerate(value)]
                if any(n is INVALID for n in numbers):
                    return INVALID
                # a vec2 with limits (a parameter range) checks each end against them
                end = dataclasses.replace(spec, kind="float", nullable=False)
                numbers = [self.in_range(end, n, path + (i,)) for i, n in enumerate(numbers)]
                return INVALID if any(n is INVALID for n in numbers) else tuple(numbers)
        elif kind in ("int", "float"):
            number_ok = isinstance(value, int) if kind == "int" else isinstance(value, (int, float))
            if number_ok and not isinstance(value, bool):
                if isinstance(value, float) and not math.isfinite(value):
                    self.error(path, f"expected {expected}, got {value!r} (not a finite number)")
                    return INVALID
                try:
                    number = int(value) if kind == "int" else float(value)
                except OverflowError:
                    self.error(path, f"expected {expected}, got an integer of {len(str(value))} digits")
                    return INVALID
                return self.in_range(spec, number, path)
            if kind == "int" and isinstance(value, float) and value.is_integer():
                self.error(path, f"expected {expected}, got {value!r} (write {int(value)})")
                return INVALID
        self.error(path, f"expected {expected}, got {_describe(value)}")
        return INVALID

    def in_range(self, spec: Spec, value, path: Path):
        bad = ((spec.minimum is not None and value < spec.minimum)
               or (spec.maximum is not None and value > spec.maximum)
               or (spec.exclusive_minimum is not None and value <= spec.exclusive_minimum)
               or (spec.exclusive_maximum is not None and value >= spec.exclusive_maximum))
        if bad:
            unit = f" {spec.unit}" if spec.unit else ""
            self.error(path, f"expected {spec.describe_expected()}, got {format_number(value)}{unit}")
            return INVALID
        if spec.recommended is not None:
            low, high = spec.recommended
            if not (low <= value <= high):
                unit = f" {spec.unit}" if spec.unit else ""
                self.warnings.append(self.doc.problem(
                    path, f"{format_number(value)}{unit} is outside the recommended range "
                    f"{low:g}–{high:g}{unit} ({spec.source})"))
        return value


def build(cls: type, doc: Document, domain_rules=None):
    """Validate ``doc`` against model class ``cls``.

    Parameters
    ----------
    cls : type
        The model dataclass of the document's top level (e.g. ``ProjectConfig``).
    doc : Document
        The parsed document (:func:`fractscape.config.yaml_loader.parse_document`), with the
        places of its values.
    domain_rules : dict, optional
        Maps a model class to more cross-field rules (functions marked with
        :func:`fractscape.config.fields.rule`'s ``rule_fields``) that the feature packages own, such
        as species completeness and preset conflicts; they run like the class's own rules, so their
        problems carry the same file, line and key path.

    Returns
    -------
    config : cls
        The model object, defaults filled in.
    warnings : list of Problem
        Values that are valid but outside their recommended range.

    Raises
    ------
    ConfigError
        With every problem found, sorted by line and column: an empty document, a top level that
        is not a mapping, wrong types, values out of limits, unknown or missing keys, broken
        cross-field rules.
    """
    validator = _Validator(doc, domain_rules)
    if doc.data is None:
        raise ConfigError([Problem("", f"the file is empty; expected a mapping with keys "
                                       f"{', '.join(specs(cls))}", file=doc.file)])
    if not isinstance(doc.data, dict):
        raise ConfigError([doc.problem((), f"expected a mapping at the top level (keys "
                                           f"{', '.join(specs(cls))}), got {_describe(doc.data)}")])
    config = validator.section(cls, doc.data, ())
    if validator.errors or config is INVALID:
        problems = validator.errors or [Problem("", "invalid project", file=doc.file)]
        raise ConfigError(sorted(problems, key=lambda p: (p.line or 0, p.column or 0)))
    return config, validator.warnings

