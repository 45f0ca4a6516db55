"""An output directory that changes only when a run succeeds.

Files are written into a hidden staging folder beside the output directory (on
the same file system) and moved into place at the end, each with an atomic
rename. A run that fails or is interrupted removes its staging folder, so the
output directory never holds a half-written file.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path, PurePosixPath

from ..errors import OutputError, UsageError


class StagedOutput:
    """Context manager: ``with StagedOutput(out, names, force) as stage: stage.path(name)``."""

    def __init__(self, out_dir: str | Path, names, *, force: bool = False):
        self.final = Path(out_dir)
        self.names = [self._check_name(n) for n in names]
        if self.final.exists() and not self.final.is_dir():
            raise UsageError(f"output path {self.final} exists and is not a directory")
        clash = [n for n in self.names if (self.final / n).exists()]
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

    def __enter__(self) -> "StagedOutput":
        parent = self.final.absolute().parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            self.staging = Path(tempfile.mkdtemp(prefix=f".{self.final.name}.partial-", dir=parent))
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(self.staging, 0o777 & ~umask)  # mkdtemp makes it 0700
        except OSError as exc:
            raise OutputError(f"cannot create output directory {self.final}: {exc.strerror}") from None
        return self

    def path(self, name: str) -> Path:
        if name not in self.names:
            raise ValueError(f"{name!r} was not declared as an output")
        return self.staging / name

    def commit(self) -> None:
        missing = [n for n in self.names if not (self.staging / n).is_file()]
        if missing:
            raise OutputError(f"internal error: outputs not written: {', '.join(missing)}")
        try:
            if not self.final.exists():
                os.rename(self.staging, self.final)
            else:
                for name in self.names:
                    os.replace(self.staging / name, self.final / name)
                self.staging.rmdir()
        except OSError as exc:
            raise OutputError(f"cannot move outputs into {self.final}: {exc.strerror}") from None
        self.staging = None

    def __exit__(self, exc_type, exc, tb) -> None:
        if self.staging is not None:
            shutil.rmtree(self.staging, ignore_errors=True)
            self.staging = None
