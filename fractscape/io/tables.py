"""CSV tables (plant table, planting schedule): UTF-8, comma-separated, one header row."""

from __future__ import annotations

import csv
from pathlib import Path

__all__ = ["write_csv"]


def write_csv(path: str | Path, rows: list[dict], columns: list[str]) -> None:
    """Write ``rows`` (dicts) with the given ``columns`` in order; missing values are blank.

    Parameters
    ----------
    path : str or pathlib.Path
        CSV file to write (replaced if present): UTF-8, comma-separated, ``\\n`` line ends.
    rows : list of dict
        One dict a row, column name → value. Keys not in ``columns`` are ignored; a
        missing key or a None value is written blank.
    columns : list of str
        Column names, in order; written as the one header row.
    """
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in columns})
