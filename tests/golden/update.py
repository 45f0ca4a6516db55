"""Regenerate the golden reports of the shipped configs (run after an intended change).

    python tests/golden/update.py

For each configs/*.yaml (the communities, the real site) it generates into a temporary folder and keeps
report.json and terrain.exr in tests/golden/<name>/. tests/test_golden.py then checks,
on every CI run, that regenerating each golden report's project gives the same outputs
(`fractscape check`) and that the golden parameters are still those of the shipped config.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from fractscape.project import load_project
from fractscape.pipeline import generate

ROOT = Path(__file__).resolve().parents[2]
KEEP = ("report.json", "terrain.exr")


def main() -> None:
    for config in sorted((ROOT / "configs").glob("*.yaml")):
        target = Path(__file__).resolve().parent / config.stem
        with tempfile.TemporaryDirectory() as tmp:
            generate(load_project(config.relative_to(ROOT)), Path(tmp) / "out")
            target.mkdir(exist_ok=True)
            for name in KEEP:
                shutil.copyfile(Path(tmp) / "out" / name, target / name)
        print(f"updated {target.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
