"""report.json: everything a run resolved, measured and wrote.

Its format is ``fractscape/data/report.schema.json`` (documented in
docs/report.md); the tests validate every report against it.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

__all__ = ["REPORT_FORMAT_VERSION", "file_digest", "write_report", "schema_path"]

REPORT_FORMAT_VERSION = 2


def file_digest(path: str | Path) -> tuple[int, str]:
    """(size in bytes, sha256 hex) of a file.

    Parameters
    ----------
    path : str or pathlib.Path
        The file, read in 1 MiB blocks.

    Returns
    -------
    size : int
        File size in bytes.
    sha256 : str
        SHA-256 digest of its content as lower-case hex.
    """
    digest = hashlib.sha256()
    size = 0
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
            size += len(block)
    return size, digest.hexdigest()


def _jsonable(value):
    if isinstance(value, tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, list):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    return value


def write_report(path: str | Path, report: dict) -> None:
    """Write ``report`` as indented UTF-8 JSON (tuples become lists).

    Parameters
    ----------
    path : str or pathlib.Path
        File to write (replaced if present).
    report : dict
        The report tree; tuples become lists and keys become strings. Non-ASCII text is
        written as is, indented by 2, with a final newline.

    Raises
    ------
    ValueError
        If the report holds NaN or an infinity (not valid JSON).
    """
    text = json.dumps(_jsonable(report), indent=2, ensure_ascii=False, allow_nan=False)
    Path(path).write_text(text + "\n", encoding="utf-8")


def schema_path() -> Path:
    return Path(__file__).resolve().parent.parent / "data" / "report.schema.json"
