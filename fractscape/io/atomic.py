"""An output directory that changes only when a run succeeds.

Files are written into a hidden staging folder beside the output directory (on
the same file system, named ``.NAME.partial-PID-XXXX``) and moved into place at
the end, each with an atomic rename. A run that fails or is interrupted removes
its staging folder, so the output directory never holds a half-written file.
Staging folders of processes that no longer run (killed with SIGKILL) are
removed by the next run into the same directory.

Replacing outputs of an earlier run (``force``): the old report is removed
first and the new report is moved in last, so a report, when present, always
describes the files beside it; files the earlier report listed that this run
does not write are removed, so no stale output survives.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path, PurePosixPath

from ..errors import OutputError, UsageError


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class StagedOutput:
    """``with StagedOutput(out, names, report=...) as stage: write stage.path(name); stage.commit()``."""

    def __init__(self, out_dir: str | Path, names, *, report: str, force: bool = False):
        self.final = Path(out_dir)
        self.names = [self._check_name(n) for n in names]
        self.report = self._check_name(report)
        self.all_names = self.names + [self.report]
        if self.final.exists() and not self.final.is_dir():
            raise UsageError(f"output path {self.final} exists and is not a directory")
        clash = [n for n in self.all_names if (self.final / n).exists()]
        if clash and not force:
            raise UsageError(f"{self.final} already holds {', '.join(clash)}; "
                             "pass --force to overwrite")
        self.staging: Path | None = None

    @staticmethod
    def _check_name(name: str) -> str:
        pure = PurePosixPath(name)
        if pure.is_absolute() or ".." in pure.parts or len(pure.parts) != 1:
            raise ValueError(f"output name {name!r} must be a plain file name")
        return name

    def _remove_dead_staging(self, parent: Path) -> None:
        for folder in parent.glob(f".{self.final.name}.partial-*"):
            try:
                pid = int(folder.name.rsplit(".partial-", 1)[1].split("-", 1)[0])
            except (ValueError, IndexError):
                continue
            if not _pid_alive(pid):
                shutil.rmtree(folder, ignore_errors=True)

    def __enter__(self) -> "StagedOutput":
        parent = self.final.absolute().parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            self._remove_dead_staging(parent)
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

    def _previous_outputs(self) -> list[str]:
        try:
            report = json.loads((self.final / self.report).read_text(encoding="utf-8"))
            listed = [o["path"] for o in report.get("outputs", [])]
        except (OSError, ValueError, TypeError, KeyError, AttributeError):
            return []
        safe = []
        for name in listed:
            try:
                safe.append(self._check_name(str(name)))
            except ValueError:
                continue      # never delete outside the folder on the word of a report
        return safe

    def commit(self) -> None:
        missing = [n for n in self.all_names if not (self.staging / n).is_file()]
        if missing:
            raise OutputError(f"internal error: outputs not written: {', '.join(missing)}")
        try:
            if not self.final.exists():
                os.rename(self.staging, self.final)
            else:
                stale = [n for n in self._previous_outputs() if n not in self.all_names]
                (self.final / self.report).unlink(missing_ok=True)
                for name in self.names:
                    os.replace(self.staging / name, self.final / name)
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
