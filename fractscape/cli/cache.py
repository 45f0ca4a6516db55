"""``fractscape cache``: where the stage cache lives, how big it is, and emptying it."""

from __future__ import annotations

import click

from ..stage_cache import DiskStageCache, default_cache_dir

__all__ = ["cache_command"]

_DIR = click.option("--cache", "cache_dir", metavar="DIR", default="default", type=click.Path(file_okay=False),
                    help="The cache folder; `default` (the default): the user cache folder, as `generate --cache "
                         "default`.")


def _folder(cache_dir: str):
    return default_cache_dir() if cache_dir == "default" else cache_dir


@click.group("cache")
def cache_command() -> None:
    """The stage cache of `generate --cache` (docs/performance.md)."""


@cache_command.command("path")
def cache_path() -> None:
    """Print the default cache folder."""
    click.echo(str(default_cache_dir()))


@cache_command.command("info")
@_DIR
def cache_info(cache_dir) -> None:
    """Entries and bytes held."""
    cache = DiskStageCache(_folder(cache_dir))
    entries = cache.entries() if cache.directory.is_dir() else []
    click.echo(f"{cache.directory}: {len(entries)} entries, {sum(size for _, size, _ in entries) / 2 ** 20:.1f} MiB")


@cache_command.command("clear")
@_DIR
def cache_clear(cache_dir) -> None:
    """Remove every entry."""
    cache = DiskStageCache(_folder(cache_dir))
    count, size = cache.clear()
    click.echo(f"removed {count} entries ({size / 2 ** 20:.1f} MiB) from {cache.directory}")
