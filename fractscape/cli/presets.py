"""``fractscape presets``: the zone presets (the paper's templates, its "basic database") and their sources.

``fractscape templates`` is the same command under the name earlier releases used."""

from __future__ import annotations

import json

import click

from .options import handle_errors

__all__ = ["presets_command", "templates_command"]


def _value(value) -> str:
    if isinstance(value, list):
        return "–".join(f"{v:g}" for v in value)
    if isinstance(value, bool):
        return "yes" if value else "no"
    return f"{value:g}" if isinstance(value, (int, float)) else str(value)


@click.command("presets")
@click.argument("name", required=False)
@click.option("--json", "as_json", is_flag=True, help="Print the presets as JSON.")
@handle_errors
def presets_command(name, as_json) -> None:
    """List the zone presets: each function's and population group's limits and settings,
    with where in the paper each value comes from. A zone starts from its function's and
    group's presets (the tighter limit wins) and its own keys override them.

    NAME shows one preset (e.g. leisure, children).
    """
    from ..errors import UsageError
    from ..design.presets import templates_table

    rows = templates_table()
    if name is not None:
        rows = [r for r in rows if r["template"] == name]
        if not rows:
            known = sorted({r["template"] for r in templates_table()})
            raise UsageError(f"no template {name!r}; known: {', '.join(known)}")
    if as_json:
        click.echo(json.dumps(rows, indent=2, ensure_ascii=False))
        return
    current = None
    for r in rows:
        if r["template"] != current:
            current = r["template"]
            click.echo(f"{'' if current == rows[0]['template'] else chr(10)}{current} ({r['kind']}): {r['doc']}")
        click.echo(f"  {r['key']:<22} {_value(r['value']):>10}   {r['source']}")


#: the earlier name, kept so scripts that call it still work (hidden from --help)
templates_command = click.Command("templates", callback=presets_command.callback, params=presets_command.params,
                                  help=presets_command.help, hidden=True)
