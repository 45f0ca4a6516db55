"""``fractscape init``: write a commented starter project."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import click

from ..errors import UsageError
from .options import force_option, handle_errors

__all__ = ["STARTER", "init_command"]

STARTER = Path(__file__).resolve().parent.parent / "data" / "starter.yaml"


@click.command("init")
@click.argument("path", default="project.yaml", type=click.Path(dir_okay=False))
@click.option("--name", default="My residential site", show_default=True, help="Project name.")
@force_option
@handle_errors
def init_command(path, name, force) -> None:
    """Write a commented starter project file to PATH (default project.yaml)."""
    target = Path(path)
    if target.exists() and not force:
        raise UsageError(f"{target} exists; pass --force to overwrite it")
    # a JSON string is a valid YAML double-quoted scalar: quotes, backslashes, newlines escaped
    text = STARTER.read_text(encoding="utf-8").replace('"My residential site"', json.dumps(name))
    directory = target.absolute().parent
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    click.echo(f"wrote {target}; next: fractscape generate {target} -o out/")
