"""Regression checks: regenerate a saved report's project and compare (``fractscape check``).

Same environment (the report's ``versions`` equal this one's): every output must match
byte for byte (sha256) and every metric exactly. Another environment (other NumPy, Numba,
LLVM, zlib … releases) may change bytes and the last bits of floats, so then the EXR
grids are decoded and compared with a tolerance, and metrics with a relative tolerance;
byte differences of other files are listed as notes, not failures.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._versions import versions
from .project import parse_project

__all__ = ["compare_runs", "GRID_ATOL", "METRIC_RTOL", "METRIC_ATOL", "CheckResult", "check_report"]

#: tolerances across environments
GRID_ATOL = {"height": 1e-4, "slope": 1e-2, "dimension": 1e-3, "material": 0.0, "Y": 1e-4}
METRIC_RTOL = 1e-4
METRIC_ATOL = 1e-7


@dataclass
class CheckResult:
    same_environment: bool
    differences: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.differences


def _compare_metrics(old, new, path: str, exact: bool, out: list[str]) -> None:
    if isinstance(old, dict) and isinstance(new, dict):
        for key in sorted(set(old) | set(new)):
            if key not in new or key not in old:
                out.append(f"{path}.{key}: {'missing now' if key not in new else 'new'}")
            else:
                _compare_metrics(old[key], new[key], f"{path}.{key}", exact, out)
    elif isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        for i, (a, b) in enumerate(zip(old, new)):
            _compare_metrics(a, b, f"{path}[{i}]", exact, out)
    elif (isinstance(old, (int, float)) and isinstance(new, (int, float))
          and not isinstance(old, bool) and not isinstance(new, bool)):
        same = old == new if exact else math.isclose(old, new, rel_tol=METRIC_RTOL, abs_tol=METRIC_ATOL)
        if not same:
            out.append(f"{path}: {old!r} → {new!r}")
    elif old != new:
        out.append(f"{path}: {old!r} → {new!r}")


def _compare_exr(old_path: Path, new_path: Path, name: str, out: list[str]) -> None:
    from .io.exr import read_exr

    old, _ = read_exr(old_path)
    new, _ = read_exr(new_path)
    for channel in sorted(set(old) | set(new)):
        if channel not in old or channel not in new or old[channel].shape != new[channel].shape:
            out.append(f"{name}: channel {channel!r} missing or resized")
            continue
        diff = float(np.max(np.abs(old[channel].astype(np.float64) - new[channel].astype(np.float64))))
        if diff > GRID_ATOL.get(channel, 1e-4):
            out.append(f"{name}: channel {channel!r} differs by up to {diff:.3g} "
                       f"(tolerance {GRID_ATOL.get(channel, 1e-4):g})")


def check_report(report_path: str | Path, *, threads: int | None = None) -> CheckResult:
    """Regenerate the project of a saved report and compare (``fractscape check``).

    Parameters
    ----------
    report_path : str or Path
        A report.json; files beside it (such as terrain.exr) are compared when bytes differ in
        another environment.
    threads : int, optional
        Threads for the regeneration (the outputs do not depend on it).

    Returns
    -------
    CheckResult
        As :func:`compare_runs`; the project is rebuilt from the report's ``parameters`` and keeps
        the original file's sha256, which the outputs record; a real site's input files are read
        relative to the original project file (``project.file``, as given on the command line, so
        run the check from the same folder); the ground's and breaklines' files must still have the
        sha256 the report records. The plan's features are in the parameters themselves
        (:func:`fractscape.config.export.resolved_parameters`), so its file is not read again.
    """
    from .pipeline import generate

    report_path = Path(report_path)
    saved = json.loads(report_path.read_text(encoding="utf-8"))
    # a real site's input files are relative to the project file, as named on the command line
    project = parse_project(json.dumps(saved["parameters"]), file=f"{report_path} (parameters)",
                            base_dir=Path(saved["project"]["file"]).parent)
    # the outputs record the original file's checksum (EXR header, glTF extras): keep it
    project = dataclasses.replace(project, sha256=saved["project"]["sha256"])
    with tempfile.TemporaryDirectory(prefix="fractscape-check-") as tmp:
        run = generate(project, Path(tmp) / "out", threads=threads)
        return compare_runs(saved, report_path.parent, run.report, run.out_dir)


def compare_runs(saved: dict, saved_dir: str | Path, new: dict, new_dir: str | Path) -> CheckResult:
    """Compare a new run (its report and folder) with a saved report (and the files beside it).

    Parameters
    ----------
    saved, new : dict
        The saved and the new report.json, parsed.
    saved_dir, new_dir : path
        Where their files lie (the saved folder may hold only some of them, such as the goldens'
        terrain.exr; other files are then compared by checksum or, in another environment, not).

    Returns
    -------
    CheckResult
        Byte for byte (sha256) and exact metrics where the recorded versions equal this
        environment's; decoded EXR grids and metrics within tolerances otherwise. Run metadata
        (``run``, ``timings_s``, ``generated_at``) is never compared.
    """
    saved_dir, new_dir = Path(saved_dir), Path(new_dir)
    result = CheckResult(same_environment=saved.get("versions") == versions())
    inputs = {i["file"]: i["sha256"] for i in new["project"].get("inputs", ())}
    for item in saved["project"].get("inputs", ()):       # the survey, raster and plan files
        if item["file"] in inputs and inputs[item["file"]] != item["sha256"]:
            result.differences.append(f"{item['file']} ({item['role']}): the input file changed "
                                      f"(sha256 {item['sha256'][:12]}… → {inputs[item['file']][:12]}…)")
    _compare_metrics(saved["metrics"], new["metrics"], "metrics", result.same_environment, result.differences)
    new_outputs = {o["path"]: o for o in new["outputs"]}
    for old in saved["outputs"]:
        name = old["path"]
        if name not in new_outputs:
            result.differences.append(f"{name}: no longer written")
            continue
        if new_outputs[name]["sha256"] == old["sha256"]:
            continue
        if result.same_environment:
            result.differences.append(f"{name}: sha256 {old['sha256'][:12]}… → {new_outputs[name]['sha256'][:12]}…")
            continue
        saved_file = saved_dir / name
        if name.endswith(".exr") and saved_file.is_file():
            _compare_exr(saved_file, new_dir / name, name, result.differences)
        else:
            result.notes.append(f"{name}: bytes differ (another environment; compared by metrics only)")
    for name in sorted(set(new_outputs) - {o["path"] for o in saved["outputs"]}):
        result.notes.append(f"{name}: new output")
    if not result.same_environment:
        changed = sorted(k for k in set(saved.get("versions", {})) | set(versions())
                         if saved.get("versions", {}).get(k) != versions().get(k))
        result.notes.insert(0, f"environment differs ({', '.join(changed)}): comparing with tolerances")
    return result
