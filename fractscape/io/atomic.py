"""An output directory that changes only when a run succeeds, and then as a whole.

Files are written into a hidden staging folder beside the output directory (same
file system, ``.NAME.partial-PID-XXXX``). When the run has succeeded:

* no output directory yet (or an empty one): the staging folder is renamed into place;
* a previous fractscape result (a ``report.json`` of fractscape's, and nothing in the
  folder that it does not list): the old folder is renamed aside
  (``.NAME.old-PID-XXXX``), the staging folder renamed into place, the old one deleted.
  Two renames, so readers see the old result or the new one, never a mix, and no file
  of the old run survives beside the new one;
* a folder holding anything else: refused unless ``force``; then each file is replaced
  by an atomic rename, the report last, files the old report listed that this run does
  not write are removed, and files fractscape did not write are left alone.

A run that fails or is interrupted (an exception, Ctrl-C, SIGTERM) deletes its staging
folder, so the output directory keeps its previous content. Leftovers of processes that
died by SIGKILL are cleaned up by the next run: their staging folders are removed, and an
``.old`` folder whose swap was cut between its two renames is put back.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path, PurePosixPath

from ..errors import OutputError, UsageError

__all__ = ["fractscape_outputs", "StagedOutput"]


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _pid_of(folder: Path, marker: str) -> int | None:
    try:
        return int(folder.name.rsplit(marker, 1)[1].split("-", 1)[0])
    except (ValueError, IndexError):
        return None


def fractscape_outputs(folder: Path, report: str) -> list[str] | None:
    """The files a fractscape report in ``folder`` lists (report included), or None if it has none.

    Parameters
    ----------
    folder : pathlib.Path
        Output folder to look in.
    report : str
        File name of the report inside ``folder`` (e.g. ``"report.json"``).

    Returns
    -------
    list of str or None
        The ``path`` of every entry of the report's ``outputs``, followed by ``report``
        itself. None when the report cannot be read, is not JSON, or lacks ``outputs``
        (with a ``path`` each) or ``fractscape_version``: the folder holds no fractscape
        result.

    Notes
    -----
    Only plain file names inside the folder are kept: absolute paths, names with a
    folder part, ``.`` and ``..`` are dropped, so the caller never acts outside the
    folder on the word of a report.
    """
    try:
        data = json.loads((folder / report).read_text(encoding="utf-8"))
        listed = [str(o["path"]) for o in data["outputs"]]
        data["fractscape_version"]
    except (OSError, ValueError, TypeError, KeyError):
        return None
    safe = []
    for name in listed:
        pure = PurePosixPath(name)
        if not pure.is_absolute() and len(pure.parts) == 1 and pure.parts[0] not in ("..", "."):
            safe.append(name)          # never act outside the folder on the word of a report
    return safe + [report]


class StagedOutput:
    """``with StagedOutput(out, names, report=...) as stage: write stage.path(name); stage.commit()``."""

    def __init__(self, out_dir: str | Path, names, *, report: str, force: bool = False):
        self.final = Path(out_dir)
        self.names = [self._check_name(n) for n in names]
        self.report = self._check_name(report)
        self.all_names = self.names + [self.report]
        self.force = force
        self.mode = self._classify()
        self.staging: Path | None = None

    def _classify(self) -> str:
        """How the output folder will be updated: new, empty, swap or merge (UsageError if refused)."""
        if self.final.is_symlink():
            raise UsageError(f"output path {self.final} is a symbolic link; fractscape does not write through links")
        if self.final.exists() and not self.final.is_dir():
            raise UsageError(f"output path {self.final} exists and is not a directory")
        mode = "new"
        if self.final.is_dir():
            present = sorted(p.name for p in self.final.iterdir())
            previous = fractscape_outputs(self.final, self.report)
            if not present:
                mode = "empty"
            elif previous is not None and set(present) <= set(previous):
                mode = "swap"
            elif self.force:
                mode = "merge"
            else:
                foreign = [n for n in present if previous is None or n not in previous]
                raise UsageError(f"{self.final} holds files that are not a fractscape result "
                                 f"({', '.join(foreign[:5])}{' …' if len(foreign) > 5 else ''}); "
                                 "choose another folder or pass --force to write beside them")
        return mode

    @staticmethod
    def _check_name(name: str) -> str:
        pure = PurePosixPath(name)
        if pure.is_absolute() or ".." in pure.parts or len(pure.parts) != 1:
            raise ValueError(f"output name {name!r} must be a plain file name")
        return name

    def _clean_leftovers(self, parent: Path) -> None:
        for folder in parent.glob(f".{self.final.name}.partial-*"):
            pid = _pid_of(folder, ".partial-")
            if pid is not None and not _pid_alive(pid):
                shutil.rmtree(folder, ignore_errors=True)
        for folder in parent.glob(f".{self.final.name}.old-*"):
            pid = _pid_of(folder, ".old-")
            if pid is None or _pid_alive(pid):
                continue
            if not self.final.exists():
                os.rename(folder, self.final)           # a swap cut between its renames: undo it
            else:
                shutil.rmtree(folder, ignore_errors=True)
        self.mode = self._classify()

    def __enter__(self) -> "StagedOutput":
        parent = self.final.absolute().parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            self._clean_leftovers(parent)
            self.staging = Path(tempfile.mkdtemp(prefix=f".{self.final.name}.partial-{os.getpid()}-",
                                                 dir=parent))
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(self.staging, 0o777 & ~umask)  # mkdtemp makes it 0700
        except OSError as exc:
            raise OutputError(f"cannot create output directory {self.final}: {exc.strerror}") from None
        return self

    def path(self, name: str) -> Path:
        if name not in self.all_names:
            raise ValueError(f"{name!r} was not declared as an output")
        return self.staging / name

    def publish_early(self, name: str) -> bool:
        """Put the staged ``name`` into the output folder now, replacing its old copy in one rename,
        where the folder holds a previous fractscape result (``swap``); the rest follows at
        :meth:`commit`. Returns whether it did (``fractscape watch``'s preview first)."""
        if self.mode != "swap":
            return False
        tmp = self.final / f".{name}.early-{os.getpid()}"
        try:
            shutil.copyfile(self.path(name), tmp)
            os.replace(tmp, self.final / name)
        except OSError:
            tmp.unlink(missing_ok=True)
            return False
        return True

    def commit(self) -> None:
        missing = [n for n in self.all_names if not (self.staging / n).is_file()]
        if missing:
            raise OutputError(f"internal error: outputs not written: {', '.join(missing)}")
        try:
            if self.mode in ("new", "empty"):
                if self.mode == "empty":
                    self.final.rmdir()
                os.rename(self.staging, self.final)
            elif self.mode == "swap":
                old = Path(tempfile.mkdtemp(prefix=f".{self.final.name}.old-{os.getpid()}-",
                                            dir=self.final.absolute().parent))
                old.rmdir()
                os.rename(self.final, old)
                os.rename(self.staging, self.final)
                shutil.rmtree(old, ignore_errors=True)
            else:
                stale = [n for n in (fractscape_outputs(self.final, self.report) or []) if n not in self.all_names]
                (self.final / self.report).unlink(missing_ok=True)
                for name in self.names:
                    os.replace(self.staging / name, self.final / name)   # replaces a link, never follows it
                for name in stale:
                    (self.final / name).unlink(missing_ok=True)
                os.replace(self.staging / self.report, self.final / self.report)
                self.staging.rmdir()
        except OSError as exc:
            raise OutputError(f"cannot move outputs into {self.final}: {exc.strerror}") from None
        self.staging = None

    def __exit__(self, exc_type, exc, tb) -> None:
        if self.staging is not None:
            shutil.rmtree(self.staging, ignore_errors=True)
            self.staging = None
