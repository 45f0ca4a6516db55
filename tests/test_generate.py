"""End to end: project file in, files that real readers open out."""

import hashlib
import json
import os
import re
import signal
import subprocess
import sys
import time

import jsonschema
import numpy as np
import OpenEXR
import pytest
from click.testing import CliRunner
from PIL import Image

from fractscape import outputs as outputs_registry
from fractscape import pipeline
from fractscape.cli import main
from fractscape.io.exr import read_exr
from fractscape.io.report import schema_path
from tests.conftest import CONFIGS, MINIMAL, ROOT

REPORT_SCHEMA = json.loads(schema_path().read_text())


def generate(project, out, *extra):
    result = CliRunner().invoke(main, ["generate", str(project), "-o", str(out), *map(str, extra)],
                                catch_exceptions=False)
    return result


def sha256(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def check_report(out):
    report = json.loads((out / "report.json").read_text())
    jsonschema.validate(report, REPORT_SCHEMA, cls=jsonschema.Draft202012Validator,
                        format_checker=jsonschema.FormatChecker())
    for record in report["outputs"]:
        path = out / record["path"]
        assert path.stat().st_size == record["bytes"] and sha256(path) == record["sha256"]
    return report


@pytest.mark.slow
def test_community_a_end_to_end(shipped_runs):
    out, result = shipped_runs["community_a"]          # the session's run, shared with the golden check
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["terrain.exr", "height_y.exr", "preview.png", "splat.png", "normal.png", "albedo.png", "terrain.glb",
         "water.glb", *(f"ripple.{i:04d}.exr" for i in range(1, 25)),
         "vegetation.glb", "plants.csv", "planting_schedule.csv", "scene.glb", "height16.png", "height.r16", "unity_height.r16", "unreal_height.png", "report.json"])
    report = check_report(out)

    # the EXR, read back with the OpenEXR bindings themselves
    with OpenEXR.File(str(out / "terrain.exr")) as exr:
        header = dict(exr.header())
        channels = {name: np.array(ch.pixels) for name, ch in exr.channels().items()}
    assert set(channels) == {"height", "slope", "dimension", "zone", "path", "material", "vegetation", "water_mask",
                             "water_depth"}
    assert channels["height"].shape == (164, 200) and channels["height"].dtype == np.float32
    assert header["fractscape.cell_size_m"] == "0.5"
    assert header["fractscape.seed"] == "20240101"
    assert header["fractscape.width_m"] == "100.0" and header["fractscape.depth_m"] == "82.0"
    assert header["fractscape.origin_m"] == "0.0 0.0"
    assert header["fractscape.units"] == ("height=m;slope=deg;dimension=1;zone=zone index + 1 (0: no zone; names in "
                                          "the report);water_mask=1 on water, 0 dry;water_depth=m;path=1 on a path, "
                                          "0 off;material=index (0 grass, 1 soil, 2 stone, 3 sand);"
                                          "vegetation=share of cell under canopy (0–1)")
    assert header["fractscape.version"] == report["fractscape_version"]
    assert header["compression"] == OpenEXR.ZIP_COMPRESSION
    t = report["parameters"]["terrain"]
    dry = channels["water_mask"] == 0          # eq. (5) bounds the terrain; the pond's bed lies below
    assert t["h_min_m"] <= channels["height"][dry].min() and channels["height"].max() <= t["h_max_m"]
    body = report["metrics"]["water"]["bodies"][0]
    wet = channels["height"][~dry]
    assert wet.min() >= body["level_m"] - report["parameters"]["water"]["bodies"][0]["depth_m"] - 1e-5
    assert np.allclose(channels["water_depth"][~dry], body["level_m"] - wet, atol=1e-5)
    m = report["metrics"]["terrain"]
    assert channels["height"].max() == pytest.approx(m["height_m"]["max"])
    assert float(channels["slope"].max()) == pytest.approx(m["slope_deg"]["max"], rel=1e-6)

    y_only, _ = read_exr(out / "height_y.exr")
    assert list(y_only) == ["Y"] and np.array_equal(y_only["Y"], channels["height"])

    with Image.open(out / "preview.png") as png:
        assert png.format == "PNG" and png.width >= 1200 and png.height >= 400


@pytest.mark.slow
@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: p.stem)
def test_every_shipped_config_generates(shipped_runs, config):
    out, result = shipped_runs[config.stem]
    assert result.exit_code == 0, result.output
    report = check_report(out)
    # the paper's own inconsistencies, kept as the paper writes them (docs/design-layer.md, docs/water.md)
    expected = {"community_c": ["frequency_hz 0.8 Hz is outside the paper's dynamic range"]}
    warnings = report["warnings"]
    assert len(warnings) == len(expected.get(config.stem, [])), warnings
    for text in expected.get(config.stem, []):
        assert any(text in w for w in warnings), (text, warnings)
    assert report["metrics"]["design"]["passed"], report["metrics"]["design"]["failed"]
    site = report["parameters"]["site"]
    assert report["grid"]["rows"] * report["grid"]["columns"] * 0.25 == site["width_m"] * site["depth_m"]


def test_outputs_are_identical_for_one_and_two_threads(tmp_path, write_project):
    project = write_project()
    digests = []
    for threads in (1, 2):
        out = tmp_path / f"t{threads}"
        assert generate(project, out, "-q", "--threads", threads).exit_code == 0
        report = json.loads((out / "report.json").read_text())
        assert report["run"]["threads"] == threads
        digests.append({p.name: sha256(p) for p in out.iterdir() if p.name != "report.json"})
    assert digests[0] == digests[1] and len(digests[0]) == 15


def test_overrides_are_recorded_in_the_report(tmp_path, write_project):
    out = tmp_path / "o"
    assert generate(write_project(), out, "-q", "--set", "terrain.n_max=75").exit_code == 0
    report = check_report(out)
    assert report["overrides"] == [{"key": "terrain.n_max", "value": 75}]
    assert report["parameters"]["terrain"]["n_max"] == 75


def test_rerunning_replaces_a_previous_result_as_a_whole(tmp_path, write_project):
    project, out = write_project(), tmp_path / "o"
    assert generate(project, out, "-q").exit_code == 0
    before = sha256(out / "terrain.exr")
    again = generate(project, out, "-q", "--set", "terrain.n_max=90", "--set", "output.preview=false")
    assert again.exit_code == 0, again.output                     # the README's command works twice
    assert sha256(out / "terrain.exr") != before
    assert not (out / "preview.png").exists()                     # nothing of the old run survives
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o", "project.yaml"]   # no .old / .partial
    check_report(out)


def test_a_folder_with_other_files_needs_force_and_keeps_them(tmp_path, write_project):
    project, out = write_project(), tmp_path / "o"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    refused = generate(project, out, "-q")
    assert refused.exit_code == 2 and "notes.txt" in refused.output and "--force" in refused.output
    assert generate(project, out, "-q", "--force").exit_code == 0
    assert (out / "notes.txt").read_text() == "mine" and (out / "terrain.exr").exists()


def test_a_swap_cut_between_its_renames_is_undone(tmp_path, write_project):
    project, out = write_project(), tmp_path / "o"
    assert generate(project, out, "-q").exit_code == 0
    before = sha256(out / "terrain.exr")
    out.rename(tmp_path / ".o.old-999999999-abcd")                # as if killed after the first rename
    assert generate(project, out, "-q", "--set", "terrain.n_max=90").exit_code == 0
    assert sha256(out / "terrain.exr") != before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o", "project.yaml"]


def test_symlinked_output_folders_are_refused(tmp_path, write_project):
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "real")
    result = generate(write_project(), tmp_path / "link", "-q")
    assert result.exit_code == 2 and "symbolic link" in result.output


def _break_preview(monkeypatch):
    def broken(ctx, path):
        path.write_bytes(b"half a png")
        raise RuntimeError("disk full")
    outputs = tuple(o if o.name != "preview.png" else outputs_registry.Output(o.name, o.role, o.description, broken)
                    for o in outputs_registry.OUTPUTS)
    monkeypatch.setattr(outputs_registry, "OUTPUTS", outputs)


def test_a_failing_run_leaves_nothing_behind(tmp_path, write_project, monkeypatch):
    _break_preview(monkeypatch)
    result = generate(write_project(), tmp_path / "o", "-q")
    assert result.exit_code == 1
    assert "internal error: RuntimeError: disk full (no output was changed" in result.output
    assert list(tmp_path.iterdir()) == [tmp_path / "project.yaml"]   # no out/, no staging folder


def test_a_failing_forced_run_keeps_the_previous_outputs(tmp_path, write_project, monkeypatch):
    project, out = write_project(), tmp_path / "o"
    assert generate(project, out, "-q").exit_code == 0
    before = {p.name: sha256(p) for p in out.iterdir()}
    _break_preview(monkeypatch)
    assert generate(project, out, "-q", "--force", "--set", "terrain.n_max=90").exit_code == 1
    assert {p.name: sha256(p) for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o", "project.yaml"]


def test_forced_run_removes_outputs_it_no_longer_writes(tmp_path, write_project):
    project, out = write_project(), tmp_path / "o"
    (tmp_path / "o").mkdir()
    (out / "notes.txt").write_text("mine")            # not fractscape's: must survive
    assert generate(project, out, "-q", "--force").exit_code == 0
    assert (out / "preview.png").exists()
    assert generate(project, out, "-q", "--force", "--set", "output.preview=false").exit_code == 0
    names = sorted(p.name for p in out.iterdir())
    assert "preview.png" not in names and "notes.txt" in names and "terrain.glb" in names
    check_report(out)


def test_staging_folders_of_dead_runs_are_removed(tmp_path, write_project):
    dead = tmp_path / ".o.partial-999999999-abcd"      # no such pid
    dead.mkdir()
    (dead / "terrain.exr").write_bytes(b"partial")
    alive = tmp_path / f".o.partial-{os.getpid()}-efgh"  # a live process: left alone
    alive.mkdir()
    assert generate(write_project(), tmp_path / "o", "-q").exit_code == 0
    assert not dead.exists() and alive.exists()


@pytest.mark.slow
def test_sigterm_leaves_no_output(tmp_path, write_project):
    project = write_project(MINIMAL.replace("width_m: 20", "width_m: 1000").replace("depth_m: 15", "depth_m: 800")
                            .replace("n_max: 60", "n_max: 5000"))
    process = subprocess.Popen([sys.executable, "-m", "fractscape", "generate", str(project), "-o",
                                str(tmp_path / "o"), "-q"], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list(tmp_path.glob(".o.partial-*")):
        assert process.poll() is None, process.stderr.read()
        assert time.monotonic() < deadline
        time.sleep(0.01)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 143, err
    assert "terminated; no output was changed" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["project.yaml"]


def test_progress_and_summary(tmp_path, write_project):
    result = generate(write_project(), tmp_path / "o")
    assert result.exit_code == 0
    lines = result.output.splitlines()
    for step in ("terrain", "write terrain.exr", "write height_y.exr", "write preview.png", "write report.json"):
        assert any(re.fullmatch(rf"  {re.escape(step)} +\d+\.\d{{3}} s", line) for line in lines), step
    assert any(line.startswith("wrote ") for line in lines)
    assert any(re.fullmatch(r"  report\.json +\d+\.\d KiB", line) for line in lines)
    assert "30 × 40 cells (rows × columns)" in result.output and "under 8°" in result.output
    quiet = generate(write_project(), tmp_path / "q", "-q")
    assert quiet.output == ""


def _interrupt_at(monkeypatch, step, exception):
    """Make one stage or one writer raise ``exception`` halfway (after writing part of its file)."""
    if step in {s.name for s in pipeline.STAGES}:
        stages = []
        for stage in pipeline.STAGES:
            if stage.name == step:
                class Broken(type(stage)):
                    def run(self, ctx):
                        raise exception
                stage = Broken()
            stages.append(stage)
        monkeypatch.setattr(pipeline, "STAGES", tuple(stages))
        return

    def broken(ctx, path):
        path.write_bytes(b"partial")
        raise exception
    monkeypatch.setattr(outputs_registry, "OUTPUTS", tuple(
        outputs_registry.Output(o.name, o.role, o.description, broken) if o.name == step else o for o in outputs_registry.OUTPUTS))


@pytest.mark.parametrize("step", ["terrain", "materials", "terrain.exr", "terrain.glb", "unreal_height.png"])
@pytest.mark.parametrize("exception, code", [(KeyboardInterrupt(), 130), (OSError(28, "No space left on device"), 1)])
def test_an_interrupted_or_failed_run_keeps_the_previous_result(tmp_path, write_project, monkeypatch, step,
                                                                exception, code):
    project, out = write_project(), tmp_path / "o"
    assert generate(project, out, "-q").exit_code == 0
    before = {p.name: sha256(p) for p in out.iterdir()}
    _interrupt_at(monkeypatch, step, exception)
    result = generate(project, out, "-q", "--set", "terrain.n_max=90")
    assert result.exit_code == code, result.output
    if code == 1 and "." in step:
        assert f"cannot write {step}: No space left on device (no output was changed)" in result.output
    assert {p.name: sha256(p) for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o", "project.yaml"]


def test_a_sigterm_swallowed_by_a_finaliser_still_stops_the_run(tmp_path, write_project, monkeypatch):
    # Python ignores an exception raised in __del__ (e.g. llvmlite's while Numba compiles);
    # the handler's flag must stop the run at the next step, before anything is committed.
    from fractscape.cli import options
    project, out = write_project(), tmp_path / "o"
    assert generate(project, out, "-q").exit_code == 0
    before = {p.name: sha256(p) for p in out.iterdir()}
    terrain = next(s for s in pipeline.STAGES if s.name == "terrain")

    class SwallowedTerm(type(terrain)):
        def run(self, ctx):
            super().run(ctx)
            options._termination["requested"] = True      # the signal came; its exception was lost
    monkeypatch.setattr(pipeline, "STAGES", tuple(SwallowedTerm() if s is terrain else s for s in pipeline.STAGES))
    result = generate(project, out, "-q", "--set", "terrain.n_max=90")
    assert result.exit_code == 143 and "terminated; no output was changed" in result.output
    assert {p.name: sha256(p) for p in out.iterdir()} == before


def test_what_a_step_leaves_in_reference_cycles_is_freed_before_the_next_step():
    import gc
    import weakref

    class Node:
        pass

    with pipeline._step_garbage_freed() as free:
        cycle = Node()
        cycle.self, cycle.grid = cycle, np.zeros(1000)
        alive = weakref.ref(cycle)
        kept = [Node() for _ in range(3)]
        del cycle
        free()
        assert alive() is None                      # the cycle went with its step
        assert gc.get_freeze_count() >= len(kept)   # survivors are set aside, not rescanned
    assert gc.get_freeze_count() == 0               # and handed back when the run ends


def test_a_run_leaves_the_collector_as_it_found_it(tmp_path):
    import gc

    from fractscape.project import parse_project

    pipeline.generate(parse_project(MINIMAL), tmp_path / "o")
    assert gc.get_freeze_count() == 0 and gc.isenabled()
