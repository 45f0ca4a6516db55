"""``fractscape watch``: one warm process that regenerates the output folder on every save.

The project file's folder (and the folders of the files its first good version reads: existing
ground, plans) are watched with watchfiles, not the files themselves: editors save by writing a
new file and renaming it over the old one, which a watch on the file would lose. A save that
leaves the project's bytes and its inputs' bytes as they were is ignored. An input a later
version names in a folder not watched yet is read, but its own saves are seen only after a save
of the project file. Every save is validated first: its problems are printed one per line and
the previous outputs stay. A valid save runs `generate` with a stage cache kept in this process
(:class:`fractscape.stage_cache.MemoryStageCache`) and the process memos on
(:mod:`fractscape.memo`), so only what the save changed is computed again. preview.png is written
as soon as the stages it reads have run and put in place alone (one rename), so it may be newer
than the rest for as long as the later stages and writers take (1–2 s on community C); the rest
of the folder is then replaced as one, as `generate` replaces it, so report.json and every other
file always come from the same run. Ctrl-C ends it.
"""

from __future__ import annotations

import hashlib
import time
from pathlib import Path

import click

from ..errors import ConfigError, FractscapeError
from ..project import load_project
from .options import echo_err, handle_errors, set_option, threads_option

__all__ = ["watch_command", "watch_project"]


def _fingerprint(project) -> str:
    """sha256 of the project file's bytes as loaded and of every file it read."""
    digest = hashlib.sha256(project.sha256.encode())
    if project.site_inputs is not None:
        for record in project.site_inputs.files:
            digest.update(str(record.get("sha256", "")).encode())
    return digest.hexdigest()


def _input_files(path: Path, project) -> set[Path]:
    """The project file and the files it read, resolved."""
    files = {path.resolve()}
    if project is not None and project.site_inputs is not None:
        for record in project.site_inputs.files:
            file = Path(record["file"])
            files.add((file if file.is_absolute() else path.parent / file).resolve())
    return files


def _watched_dirs(path: Path, project) -> list[Path]:
    return sorted({file.parent for file in _input_files(path, project)})


def watch_project(path, out_dir, *, overrides=(), threads=None, changes=None, echo=click.echo, err=echo_err) -> int:
    """Generate ``path`` into ``out_dir`` now and after every change; returns the runs made.

    Parameters
    ----------
    path, out_dir : str or Path
        The project file and the output folder.
    overrides : sequence of str
        ``--set`` overrides applied to every run.
    threads : int, optional
        Threads for the kernels.
    changes : iterable, optional
        Batches of file events (watchfiles' ``watch`` of the watched folders when None); each batch
        is a set of (change, path) pairs. A test passes its own.
    echo, err : callable
        Where a run's one-line summary and the problems go.
    """
    from ..pipeline import generate
    from ..stage_cache import MemoryStageCache
    from .. import memo

    path, out_dir = Path(path), Path(out_dir)
    cache = MemoryStageCache()
    last = None
    project = None
    relevant = _input_files(path, None)     # grows with the files each loaded version reads
    runs = 0

    def problems(exc: FractscapeError) -> None:
        lines = [p.format() for p in exc.problems] if isinstance(exc, ConfigError) else [f"fractscape: {exc}"]
        for line in lines:
            err(line)

    def attempt() -> None:
        nonlocal last, project, runs, relevant
        try:
            candidate = load_project(path, list(overrides))
        except FractscapeError as exc:
            problems(exc)
            err(f"{path}: not regenerated; {out_dir}/ still holds the last good run")
            last = None                    # the next valid save runs even if it restores old bytes
            return
        except OSError as exc:             # mid-rename: the next event brings the new file
            err(f"{path}: {exc.strerror or exc}")
            return
        relevant |= _input_files(path, candidate)
        mark = _fingerprint(candidate)     # of the bytes loaded, not of a save that came after
        if mark == last:
            return                         # saved without a change
        started = time.perf_counter()
        try:
            result = generate(candidate, out_dir, threads=threads, force=True, cache=cache, early=("preview.png",))
        except FractscapeError as exc:
            problems(exc)
            return
        project, last = candidate, mark
        runs += 1
        stages = result.report["run"]["stage_cache"]["stages"]
        redone = [s for s, how in stages.items() if how == "computed"]
        echo(f"{time.strftime('%H:%M:%S')} wrote {out_dir}/ in {time.perf_counter() - started:.2f} s "
             f"(ran {', '.join(redone) or 'no stage'}; reused {len(stages) - len(redone)})")
        for warning in result.warnings:
            err(f"{path}: warning: {warning}")

    memo.enable()                          # what an edit leaves as it was is not computed again
    try:
        attempt()
        if changes is None:
            import watchfiles

            changes = watchfiles.watch(*_watched_dirs(path, project), debounce=50, step=20, rust_timeout=0,
                                       raise_interrupt=False)
        for batch in changes:
            if {Path(p).resolve() for _, p in batch} & relevant:
                attempt()
    finally:
        memo.enable(0)
    return runs


@click.command("watch")
@click.argument("project_file", type=click.Path(dir_okay=False, exists=True))
@click.option("--output", "-o", "out_dir", required=True, type=click.Path(file_okay=False),
              help="Output directory: after every save its preview.png first, then the rest as one.")
@set_option
@threads_option
@handle_errors
def watch_command(project_file, out_dir, overrides, threads) -> None:
    """Regenerate PROJECT_FILE into --output on every save, rerunning only the stages it changes (Ctrl-C stops)."""
    click.echo(f"watching {project_file} (Ctrl-C stops)")
    watch_project(project_file, out_dir, overrides=overrides, threads=threads)
    click.echo("stopped")
