"""Declarative fields for the project-file model.

Each dataclass field of the model carries a :class:`Spec` in its metadata: its
kind, default, hard limits (an error outside them), recommended range (a
warning outside it, with its source) and documentation. The validator, the
JSON Schema and the config reference in docs/ are all generated from these
specs, so the documented defaults cannot drift from the code.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

__all__ = ["REQUIRED", "Spec", "format_number", "option", "section", "rule", "domain_rule", "rules",
           "optional_section", "section_list", "specs"]


class _Required:
    """Sentinel default of a field that the project file must give."""

    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED = _Required()


@dataclass(frozen=True)
class Spec:
    kind: str                         # "int" "float" "bool" "str" "choice" "vec2" "points" "section" "list"
    doc: str
    default: Any = REQUIRED
    unit: str = ""
    minimum: float | None = None      # inclusive
    maximum: float | None = None      # inclusive
    exclusive_minimum: float | None = None
    exclusive_maximum: float | None = None
    recommended: tuple | None = None  # (low, high), inclusive; outside -> warning
    source: str = ""                  # where the recommended range comes from
    choices: tuple = ()
    section: type | None = None       # the dataclass of a nested section, or of a list's items
    nullable: bool = False            # null is allowed (and means "derive it", see the doc)
    max_items: int | None = None      # for "list" and "points"
    min_items: int = 3                # for "points": 3 for a polygon, 2 for a polyline

    @property
    def required(self) -> bool:
        return self.default is REQUIRED and self.kind not in ("section", "list")

    def describe_expected(self) -> str:
        """Human phrase for what the field accepts, e.g. 'an integer ≥ 1'."""
        base = {
            "int": "an integer",
            "float": "a number",
            "bool": "true or false",
            "str": "a string",
            "vec2": "a list of two numbers",
            "points": f"a list of at least {self.min_items} [x, y] points",
            "section": "a mapping",
            "list": "a list of mappings",
        }.get(self.kind)
        if self.kind == "choice":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        bounds = []
        if self.minimum is not None:
            bounds.append(f"≥ {format_number(self.minimum)}")
        if self.exclusive_minimum is not None:
            bounds.append(f"> {format_number(self.exclusive_minimum)}")
        if self.maximum is not None:
            bounds.append(f"≤ {format_number(self.maximum)}")
        if self.exclusive_maximum is not None:
            bounds.append(f"< {format_number(self.exclusive_maximum)}")
        text = base + (" " + " and ".join(bounds) if bounds else "")
        return text + (" or null" if self.nullable else "")


def format_number(value) -> str:
    """A number as the messages and the config reference write it.

    Parameters
    ----------
    value : int or float
        The number (a limit, a value found).

    Returns
    -------
    str
        Integers as written (seed limits), other numbers in short ``g`` form (``f"{value:g}"``).
    """
    return str(value) if isinstance(value, int) else f"{value:g}"


def option(kind: str, doc: str, default: Any = REQUIRED, **kw) -> Any:
    """A leaf field of the model (see :class:`Spec` for the keywords).

    Parameters
    ----------
    kind : str
        The value's kind, a :attr:`Spec.kind`: ``"int"``, ``"float"``, ``"bool"``, ``"str"``,
        ``"choice"``, ``"vec2"`` or ``"points"``.
    doc : str
        Its documentation, shown in the config reference and the JSON Schema.
    default : optional
        The value when the file leaves the key out; ``REQUIRED`` (the default): the file must give it.
    **kw
        Further :class:`Spec` fields: ``unit``, ``minimum``, ``maximum``, ``exclusive_minimum``,
        ``exclusive_maximum``, ``recommended``, ``source``, ``choices``, ``nullable``, ``max_items``,
        ``min_items``.

    Returns
    -------
    dataclasses.Field
        A field with the :class:`Spec` in its ``metadata["spec"]`` and ``default`` as its default;
        no default when ``default`` is ``REQUIRED``.
    """
    spec = Spec(kind=kind, doc=doc, default=default, **kw)
    if default is REQUIRED:
        return dataclasses.field(metadata={"spec": spec})  # no default: the file must give it
    return dataclasses.field(default=default, metadata={"spec": spec})


def section(cls: type, doc: str) -> Any:
    """A nested section; omitted in the file means all its defaults.

    Parameters
    ----------
    cls : type
        The model dataclass of the section.
    doc : str
        Its documentation.

    Returns
    -------
    dataclasses.Field
        A field of default ``cls()`` (``default_factory=cls``) with a :class:`Spec` of kind
        ``"section"`` in its ``metadata["spec"]``.
    """
    spec = Spec(kind="section", doc=doc, section=cls)
    return dataclasses.field(default_factory=cls, metadata={"spec": spec})


def rule(*fields: str):
    """Mark a function of a model class as a cross-field rule over ``fields``.

    Parameters
    ----------
    *fields : str
        The names of the section's fields the rule reads.

    Returns
    -------
    callable
        A decorator: it sets the function's ``rule_fields`` to ``fields`` and returns it as a
        ``staticmethod``, so that :func:`rules` finds it in the class body.

    Notes
    -----
    The validator calls it with a namespace of the section's values once all of
    ``fields`` are valid (so a rule still runs when an unrelated key is wrong);
    it returns ``[(sub_path, message), ...]``, ``sub_path`` a sequence of keys and list
    indices below the section.
    """
    def mark(func):
        func.rule_fields = fields
        return staticmethod(func)
    return mark


def domain_rule(*fields: str):
    """Mark a plain function (of a feature package) as a cross-field rule over ``fields``.

    Parameters
    ----------
    *fields : str
        The names of the fields it reads, of the section it is given for
        (``build(..., domain_rules={Section: [func]})``).

    Returns
    -------
    callable
        A decorator: it sets the function's ``rule_fields`` to ``fields`` and returns the
        function itself (not a ``staticmethod``).

    Notes
    -----
    The validator calls and treats it as a :func:`rule`.
    """
    def mark(func):
        func.rule_fields = fields
        return func
    return mark


def rules(cls: type):
    """The cross-field rules of a model class, in declaration order.

    Parameters
    ----------
    cls : type
        A model dataclass.

    Returns
    -------
    list of callable
        The functions of its ``staticmethod`` members that carry ``rule_fields`` (those marked
        with :func:`rule`).
    """
    return [member.__func__ for member in vars(cls).values()
            if isinstance(member, staticmethod) and hasattr(member.__func__, "rule_fields")]


def optional_section(cls: type, doc: str) -> Any:
    """A nested section that is absent (null) unless the file gives it.

    Parameters
    ----------
    cls : type
        The model dataclass of the section.
    doc : str
        Its documentation.

    Returns
    -------
    dataclasses.Field
        A field of default None with a nullable :class:`Spec` of kind ``"section"`` in its
        ``metadata["spec"]``.
    """
    spec = Spec(kind="section", doc=doc, section=cls, default=None, nullable=True)
    return dataclasses.field(default=None, metadata={"spec": spec})


def section_list(cls: type, doc: str, *, max_items: int = 64) -> Any:
    """A list of sections of class ``cls`` (default: empty).

    Parameters
    ----------
    cls : type
        The model dataclass of each item.
    doc : str
        The list's documentation.
    max_items : int, optional
        The most items the file may give (64 by default).

    Returns
    -------
    dataclasses.Field
        A field of default ``()`` with a :class:`Spec` of kind ``"list"`` in its ``metadata["spec"]``.
    """
    spec = Spec(kind="list", doc=doc, section=cls, default=(), max_items=max_items)
    return dataclasses.field(default=(), metadata={"spec": spec})


def specs(cls: type) -> dict[str, Spec]:
    """The fields of a model dataclass, in declaration order.

    Parameters
    ----------
    cls : type
        A model dataclass whose every field carries a :class:`Spec` (``metadata["spec"]``).

    Returns
    -------
    dict of str → Spec
        Field name → its :class:`Spec`.
    """
    return {f.name: f.metadata["spec"] for f in dataclasses.fields(cls)}
