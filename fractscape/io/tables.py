"""CSV tables (plant table, planting schedule): UTF-8, comma-separated, one header row."""

from __future__ import annotations

import csv
from pathlib import Path

__all__ = ["write_csv"]


def write_csv(path: str | Path, rows: list[dict], columns: list[str]) -> None:
    """Write ``rows`` (dicts) with the given ``columns`` in order; missing values are blank."""
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in columns})
