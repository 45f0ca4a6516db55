"""Everything generated from the model: resolved dicts, the JSON Schema for
project files, and the config reference in docs/.

Regenerate the shipped files after changing the model::

    python -m fractscape.config.export
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from .fields import Spec, specs
from .model import ProjectConfig

__all__ = ["PACKAGE", "SCHEMA_FILE", "REFERENCE_FILE", "config_to_dict", "resolved_parameters", "project_json_schema",
           "config_reference_markdown", "schema_text", "main"]

PACKAGE = Path(__file__).resolve().parent.parent
SCHEMA_FILE = PACKAGE / "data" / "project.schema.json"
#: docs/config-reference.md of the checkout this package runs from (an editable install); the
#: tests compare the repository's own file, wherever the package is installed
REFERENCE_FILE = PACKAGE.parent / "docs" / "config-reference.md"


def config_to_dict(config):
    """Every resolved value of a model object, defaults filled in, as plain data.

    Parameters
    ----------
    config : dataclass instance, tuple, list or plain value
        A model object (e.g. a :class:`ProjectConfig`), or any value inside one.

    Returns
    -------
    dict, list or plain value
        A dataclass as a dict of field name → converted value (in field order), a tuple or list
        as a list of converted items, recursively; any other value as it is.
    """
    if dataclasses.is_dataclass(config):
        return {f.name: config_to_dict(getattr(config, f.name)) for f in dataclasses.fields(config)}
    if isinstance(config, (tuple, list)):
        return [config_to_dict(v) for v in config]
    return config


def resolved_parameters(config) -> dict:
    """The report's ``parameters``: the project as resolved, a valid project file that reproduces the run.

    Parameters
    ----------
    config : ProjectConfig
        A validated project.

    Returns
    -------
    dict
        :func:`config_to_dict` of it, with ``site.plan`` null: the plan's features are already in
        their lists (zones, buildings, entrances, paths, water bodies, the boundary), so the
        parameters hold the plan itself instead of pointing at its file (whose sha256 the report's
        ``project.inputs`` keeps). The existing ground stays a file reference.
    """
    out = config_to_dict(config)
    out["site"]["plan"] = None
    return out


def _leaf_schema(spec: Spec) -> dict:
    kind = spec.kind
    schema: dict = {"description": spec.doc + (f" Unit: {spec.unit}." if spec.unit else "")}
    if kind == "int":
        schema["type"] = "integer"
    elif kind == "float":
        schema["type"] = "number"
    elif kind == "bool":
        schema["type"] = "boolean"
    elif kind == "str":
        schema["type"] = "string"
    elif kind == "choice":
        schema["enum"] = list(spec.choices)
    elif kind == "vec2":
        schema.update(type="array", items={"type": "number"}, minItems=2, maxItems=2)
    elif kind == "points":
        schema.update(type="array", minItems=spec.min_items,
                      items={"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2})
        if spec.max_items:
            schema["maxItems"] = spec.max_items
    for key, attr in (("minimum", "minimum"), ("maximum", "maximum"),
                      ("exclusiveMinimum", "exclusive_minimum"), ("exclusiveMaximum", "exclusive_maximum")):
        if getattr(spec, attr) is not None:
            schema[key] = getattr(spec, attr)
            if kind == "vec2":          # a range: the limits hold for both ends
                schema["items"][key] = schema.pop(key)
    if spec.nullable:
        if "type" in schema:
            schema["type"] = [schema["type"], "null"]
        if "enum" in schema:
            schema["enum"] = schema["enum"] + [None]
    if not spec.required:
        default = spec.default
        schema["default"] = list(default) if isinstance(default, tuple) else default
    return schema


def _section_schema(cls: type) -> dict:
    properties = {}
    required = []
    for name, spec in specs(cls).items():
        if spec.kind == "section":
            sub = _section_schema(spec.section)
            sub["description"] = spec.doc
            sub["type"] = ["object", "null"]      # "terrain:" left empty means all defaults
            properties[name] = sub
            if not spec.nullable and any(s.required for s in specs(spec.section).values()):
                required.append(name)
        elif spec.kind == "list":
            item = _section_schema(spec.section)
            properties[name] = {"description": spec.doc, "type": ["array", "null"], "items": item,
                                "maxItems": spec.max_items, "default": []}
        else:
            properties[name] = _leaf_schema(spec)
            if spec.required:
                required.append(name)
    schema = {"type": "object", "description": (cls.__doc__ or "").strip(),
              "properties": properties, "additionalProperties": False}
    if required:
        schema["required"] = required
    return schema


def project_json_schema() -> dict:
    """JSON Schema (draft 2020-12) of a project file, for editors and CI."""
    schema = _section_schema(ProjectConfig)
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "$id": "https://fractscape.invalid/schemas/project.schema.json",
            "title": "fractscape project file", **schema}


def _fmt(value) -> str:
    if isinstance(value, tuple):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return f'"{value}"'
    return f"{value:g}" if isinstance(value, float) else str(value)


def _reference_section(cls: type, key: str, doc: str, lines: list[str]) -> None:
    """One table for the leaves of ``cls``, then one per nested section or list."""
    prefix = f"{key}." if key else ""
    lines += ["", f"### `{key}`" if key else "### top level", ""]
    if doc:
        lines += [doc, ""]
    lines += ["| key | type | default | allowed | recommended | description |", "|---|---|---|---|---|---|"]
    nested = []
    for name, spec in specs(cls).items():
        full = f"{prefix}{name}"
        if spec.kind == "section":
            nested.append((spec.section, full, spec.doc))
            continue
        if spec.kind == "list":
            lines.append(f"| `{full}` | list | `[]` | {spec.describe_expected()}, at most {spec.max_items}; "
                         f"each as `{full}[]` below | | {spec.doc} |")
            nested.append((spec.section, f"{full}[]", spec.doc))
            continue
        default = "**required**" if spec.required else f"`{_fmt(spec.default)}`"
        if spec.default is None:
            default = "`null`"
        rec = (f"{spec.recommended[0]:g}–{spec.recommended[1]:g} ({spec.source})"
               if spec.recommended else "")
        unit = f" ({spec.unit})" if spec.unit else ""
        lines.append(f"| `{full}` | {spec.kind}{unit} | {default} | {spec.describe_expected()} | {rec} | {spec.doc} |")
    for sub_cls, sub_key, sub_doc in nested:
        _reference_section(sub_cls, sub_key, f"{sub_doc} {(sub_cls.__doc__ or '').strip()}".strip(), lines)


def config_reference_markdown() -> str:
    """docs/config-reference.md, generated from the model."""
    lines = ["# Project file reference", "",
             "<!-- generated by `python -m fractscape.config.export`; do not edit by hand -->", "",
             "A project file is one YAML mapping. Unknown keys are errors; values outside *allowed* "
             "are errors (exit code 2); values outside *recommended* give a warning and the run "
             "goes on. Coordinates use the site frame (docs/site-frame.md)."]
    _reference_section(ProjectConfig, "", "", lines)
    return "\n".join(lines) + "\n"


def schema_text() -> str:
    return json.dumps(project_json_schema(), indent=2, ensure_ascii=False) + "\n"


def main() -> None:
    """Rewrite the shipped schema and docs/config-reference.md; run from a checkout with an
    editable install (``pip install -e .``), so that both land in the repository."""
    if not (PACKAGE.parent / "pyproject.toml").is_file():
        raise SystemExit(f"{PACKAGE} is not a checkout: run this with an editable install (pip install -e .)")
    SCHEMA_FILE.write_text(schema_text(), encoding="utf-8")
    REFERENCE_FILE.write_text(config_reference_markdown(), encoding="utf-8")
    print(f"wrote {SCHEMA_FILE} and {REFERENCE_FILE}")


if __name__ == "__main__":
    main()
