"""`fractscape watch` (fractscape/cli/watch.py): a save regenerates, an unchanged save is ignored, a
broken save is reported line by line and leaves the last good outputs in place."""

import json

from fractscape.cli.watch import watch_project
from fractscape.pipeline import generate
from fractscape.project import load_project
from tests.conftest import EVERY_STAGE
from tests.test_stage_cache import same_outputs


def test_watch_reruns_only_what_a_save_changes_and_keeps_the_last_good_run_through_a_broken_save(tmp_path):
    project, out = tmp_path / "site.yaml", tmp_path / "out"
    project.write_text(EVERY_STAGE, encoding="utf-8")
    lines = []
    seen = {}

    def saves():
        yield {(1, str(project))}                                        # saved, bytes unchanged
        project.write_text(EVERY_STAGE.replace("seed: 5", "seed: 5\ncolour: blue"), encoding="utf-8")
        yield {(2, str(project))}                                        # broken
        seen["kept"] = (out / "report.json").read_bytes()
        seen["outputs"] = [o["path"] for o in json.loads(seen["kept"])["outputs"]]
        project.write_text(EVERY_STAGE.replace("area_m2: 16", "area_m2: 20"), encoding="utf-8")
        yield {(2, str(project))}                                        # a water edit
        yield {(2, str(tmp_path / "notes.txt"))}                         # another file: nothing to do

    runs = watch_project(project, out, changes=saves(), echo=lines.append, err=lines.append)
    assert runs == 2
    errors = [line for line in lines if "colour" in line]
    assert len(errors) == 1 and "site.yaml" in errors[0]
    assert any("still holds the last good run" in line for line in lines)
    first, last = [line for line in lines if " wrote " in line]
    assert "reused 0" in first
    assert "ran water, paths, materials, vegetation, design checks; reused 3" in last
    report = json.loads((out / "report.json").read_text())
    assert report["parameters"]["water"]["bodies"][0]["area_m2"] == 20
    assert json.loads(seen["kept"])["parameters"]["water"]["bodies"][0]["area_m2"] == 16
    # the preview is written first and put in place alone; the report lists the outputs as ever
    assert [o["path"] for o in report["outputs"]] == seen["outputs"]
    timings = list(report["timings_s"])
    assert timings.index("write preview.png") < timings.index("design checks")     # drawn before the checks
    generate(load_project(project), tmp_path / "clean")
    same_outputs(out, tmp_path / "clean")                 # and every file as a clean run writes it
