"""Project files: every problem gets one line naming file, line, key path and expectation."""

from pathlib import Path

import pytest

from fractscape.project import load_project, parse_project
from fractscape.errors import ConfigError
from tests.conftest import CONFIGS, MINIMAL


def problems(text, overrides=()):
    with pytest.raises(ConfigError) as info:
        parse_project(text, "p.yaml", overrides)
    return [p.format() for p in info.value.problems]


def test_minimal_project_fills_in_defaults():
    project = parse_project(MINIMAL, "p.yaml")
    t = project.config.terrain
    assert (t.method, t.smooth, t.h_min_m, t.h_max_m, t.elevation_coefficient) == ("mandelbrot", True, 0.0, 3.0, 1.0)
    assert t.window.centre == (-0.75, 0.0) and project.config.site.rows == 30
    assert project.warnings == []


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_shipped_configs_are_valid_without_warnings(path):
    project = load_project(path)
    assert project.warnings == []
    if path.stem.startswith("community_"):       # the paper's communities A, B, C (Table 2)
        assert project.config.site.width_m * project.config.site.depth_m in (8200.0, 15600.0, 22400.0)


def test_unknown_key_names_line_and_suggests():
    lines = problems(MINIMAL.replace("  n_max: 60", "  n_maxx: 60"))
    assert lines == ["p.yaml:8:3: terrain.n_maxx: unknown key; did you mean 'n_max'?"]


def test_wrong_type_names_the_key_path_and_expectation():
    lines = problems(MINIMAL.replace("n_max: 60", "n_max: many"))
    assert lines == ["p.yaml:8:10: terrain.n_max: expected an integer ≥ 1 and ≤ 100000, got string 'many'"]


def test_out_of_range_value():
    assert problems(MINIMAL.replace("n_max: 60", "n_max: 0")) == [
        "p.yaml:8:10: terrain.n_max: expected an integer ≥ 1 and ≤ 100000, got 0"]


def test_all_problems_are_reported_together():
    text = MINIMAL.replace("width_m: 20", "width_m: -3").replace("n_max: 60", "n_max: 2.5") + "colour: red\n"
    lines = problems(text)
    assert len(lines) == 3
    assert any("site.width_m: expected a number > 0, got -3" in line for line in lines)
    assert any("terrain.n_max" in line for line in lines)
    assert any(line.startswith("p.yaml:9:1: colour: unknown key") for line in lines)


@pytest.mark.parametrize("value, expect", [
    (".nan", "not a finite number"), (".inf", "not a finite number"), ("true", "got boolean true"),
    ("[1, 2]", "got a list of 2"), ("", "got nothing (null)")])
def test_non_numbers_are_refused(value, expect):
    (line,) = problems(MINIMAL.replace("width_m: 20", f"width_m: {value}"))
    assert "site.width_m" in line and expect in line


def test_h_max_must_exceed_h_min():
    (line,) = problems(MINIMAL + "  h_min_m: 2.0\n  h_max_m: 1.0\n")
    assert line == "p.yaml:10:12: terrain.h_max_m: must be greater than h_min_m (2 m), got 1 m"


def test_site_must_be_a_multiple_of_the_cell():
    (line,) = problems(MINIMAL.replace("depth_m: 15", "depth_m: 15.2"))
    assert "site.depth_m: 15.2 m is not a whole multiple" in line and "try 15" in line


def test_missing_required_keys():
    assert problems("name: x\nsite: {width_m: 10}\n") == [
        "p.yaml:2:7: site: missing required key 'depth_m' (a number > 0)"]
    assert problems("seed: 3\n") == [
        "p.yaml:1:1: missing required key 'name' (a string)",
        "p.yaml:1:1: site: missing required key 'width_m' (a number > 0)",
        "p.yaml:1:1: site: missing required key 'depth_m' (a number > 0)"]


def test_choice_with_suggestion():
    (line,) = problems(MINIMAL + "  method: mandelbrott\n")
    assert line.endswith("terrain.method: expected one of 'mandelbrot', 'layered', got 'mandelbrott'; did you mean 'mandelbrot'?")


def test_recommended_range_gives_a_warning_not_an_error():
    project = parse_project(MINIMAL.replace("n_max: 60", "n_max: 2000"), "p.yaml")
    (warning,) = project.warnings
    assert warning.format(severity="warning") == (
        "p.yaml:8:10: warning: terrain.n_max: 2000 is outside the recommended range 50–500 "
        "(paper II.B (200–300 at 1920×1080) and III.B.1 (50–500 across scales)); continuing")


@pytest.mark.parametrize("value", [120, 50, 200, 300, 500])
def test_values_the_paper_uses_never_warn(value):
    text = MINIMAL.replace("n_max: 60", f"n_max: {value}") + "  elevation_coefficient: 0.4\n"
    assert parse_project(text, "p.yaml").warnings == []


def test_yaml_1_2_exponent_floats_are_numbers():
    project = parse_project(MINIMAL + "  bailout_radius: 1e4\n", "p.yaml")
    assert project.config.terrain.bailout_radius == 10000.0


@pytest.mark.parametrize("text, expect", [
    ("", "p.yaml: the file is empty; expected a mapping with keys name, seed, site, terrain, materials, water, vegetation, zones, buildings, entrances, paths, design, output"),
    ("- a\n- b\n", "p.yaml:1:1: expected a mapping at the top level"),
    ("just text\n", "p.yaml:1:1: expected a mapping at the top level"),
    ("name: a\nname: b\n", "p.yaml:2:1: name: duplicate key (first defined on line 1)"),
    ("name: !!python/object/apply:os.system ['true']\n", "p.yaml:1:7: name: YAML tag"),
    ("name: [unclosed\n", "p.yaml:2:1: YAML syntax error"),
    ("a: 1\n---\nb: 2\n", "more than one YAML document"),
])
def test_malformed_documents(text, expect):
    (line,) = problems(text)
    assert line.startswith(expect) or expect in line


def test_non_utf8_bytes_are_located():
    (line,) = problems(b"name: caf\xe9\n")
    assert line.startswith("p.yaml:1:10: file is not UTF-8 text (byte 0xe9")


def test_alias_bomb_is_refused_quickly():
    bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]\n" for i in range(8))
    (line,) = problems(bomb)
    assert "aliases" in line or "nodes" in line


def test_overrides_apply_before_validation_and_are_recorded():
    project = parse_project(MINIMAL, "p.yaml", ["terrain.n_max=250", "terrain.window.centre=[-0.5, 0.1]"])
    assert project.config.terrain.n_max == 250
    assert project.config.terrain.window.centre == (-0.5, 0.1)
    assert project.overrides == [{"key": "terrain.n_max", "value": 250},
                                 {"key": "terrain.window.centre", "value": [-0.5, 0.1]}]


def test_bad_override_is_named_as_such():
    assert problems(MINIMAL, ["terrain.n_max=zero"]) == [
        "p.yaml (--set): terrain.n_max: expected an integer ≥ 1 and ≤ 100000, got string 'zero'"]
    assert problems(MINIMAL, ["terrain.nmax=3"]) == [
        "p.yaml (--set): terrain.nmax: unknown key; did you mean 'n_max'?"]
    assert problems(MINIMAL, ["n_max"]) == [
        "p.yaml (--set): --set expects key.path=value (list items as key[0]), got 'n_max'"]


def test_overrides_reach_into_lists_with_the_paths_errors_print():
    text = MINIMAL + "water:\n  bodies:\n    - {area_m2: 30}\n"
    project = parse_project(text, "p.yaml", overrides=["water.bodies[0].dimension=1.25"])
    assert project.config.water.bodies[0].dimension == 1.25
    assert project.overrides == [{"key": "water.bodies[0].dimension", "value": 1.25}]
    assert problems(text, ["water.bodies[2].dimension=1.2"]) == [
        "p.yaml (--set): water.bodies[2]: water.bodies has 1 entries; cannot set 'water.bodies[2].dimension'"]
    assert problems(text, ["water.bodies[0].dimension=1.9"]) == [
        "p.yaml (--set): water.bodies[0].dimension: expected a number ≥ 1.1 and ≤ 1.7, got 1.9"]


def test_cross_field_rules_run_even_when_another_key_is_wrong_and_lines_are_in_order():
    lines = problems(MINIMAL.replace("n_max: 60", "n_max: lots\n  h_min_m: 5\n  h_max_m: 1")
                     .replace("seed: 7", "seed: -1"))
    assert lines == [
        "p.yaml:2:7: seed: expected an integer ≥ 0 and ≤ 9223372036854775807, got -1",
        "p.yaml:8:10: terrain.n_max: expected an integer ≥ 1 and ≤ 100000, got string 'lots'",
        "p.yaml:10:12: terrain.h_max_m: must be greater than h_min_m (5 m), got 1 m",
    ]


@pytest.mark.parametrize("text, expect", [
    ("site: {width_m: 1" + "0" * 330 + ", depth_m: 10}",
     "p.yaml:2:17: site.width_m: expected a number > 0, got an integer of 331 digits"),
    ("site: {width_m: 1e300, depth_m: 10, cell_size_m: 1e-300}",
     "p.yaml:2:17: site.width_m: 1e+300 m in cells of 1e-300 m is more than 64,000,000 cells"),
    ("site: {width_m: 10, depth_m: 10}\nterrain: &t\n  window: *t",
     "p.yaml:3:10: an alias refers to a collection that contains it"),
    ("site: {width_m: 10, depth_m: 10}\nterrain: {window: {centre: [0, foo]}}",
     "p.yaml:3:32: terrain.window.centre[1]: expected a number, got string 'foo'"),
    ("site: {width_m: 10, depth_m: 10}\nterrain: {h_min_m: 4}",   # h_max_m is the default 3
     "p.yaml:3:20: terrain.h_max_m: must be greater than h_min_m (4 m), got 3 m"),
    ("seed: 99999999999999999999999\nsite: {width_m: 10, depth_m: 10}",
     "p.yaml:2:7: seed: expected an integer ≥ 0 and ≤ 9223372036854775807, got 99999999999999999999999"),
])
def test_hostile_values_give_one_clean_line(text, expect):
    lines = problems("name: x\n" + text + "\n")
    assert lines[0].startswith(expect), lines


def test_errors_in_overridden_sections_are_blamed_on_the_override():
    assert problems(MINIMAL, ["terrain.window={centre: [1, 2, 3]}"]) == [
        "p.yaml (--set): terrain.window.centre: expected a list of two numbers, got a list of 3"]


def test_integers_are_printed_as_written():
    (line,) = problems(MINIMAL.replace("n_max: 60", "n_max: 1234567"))
    assert line.endswith("got 1234567")


def test_the_starters_commented_layered_example_is_valid_when_uncommented():
    import re
    from fractscape.cli.init import STARTER
    text = STARTER.read_text(encoding="utf-8").replace("method: mandelbrot        #", "method: layered        #")
    text = re.sub(r"\n  # (dimension|layers|post|  - )", lambda m: "\n  " + m.group(1), text)
    project = parse_project(text, "starter.yaml")
    assert project.config.terrain.method == "layered" and len(project.config.terrain.layers) == 2
    assert project.warnings == []


@pytest.mark.parametrize("value", ["''", "abc", "33.5", "true", "[33]"])
def test_numeric_choices_refuse_other_values_cleanly(value):
    (line,) = problems(MINIMAL + f"output: {{unity_size: {value}}}\n")
    assert "output.unity_size: expected one of 33, 65, 129" in line


def test_the_starters_commented_water_example_is_valid_when_uncommented():
    import re
    from fractscape.cli.init import STARTER
    text = re.sub(r"\n# (water:)", r"\n\1", STARTER.read_text(encoding="utf-8"))
    text = re.sub(r"\n#   (bodies:)", r"\n  \1", text)
    text = re.sub(r"\n#     (- )", r"\n    \1", text)
    project = parse_project(text, "starter.yaml")
    assert project.config.water.bodies[0].area_m2 == 200 and project.warnings == []


def test_the_starters_commented_site_plan_is_valid_when_uncommented():
    import re
    from fractscape.cli.init import STARTER
    text = re.sub(r"\n# (entrances:|buildings:|zones:)", r"\n\1", STARTER.read_text(encoding="utf-8"))
    text = re.sub(r"\n#   (- )", r"\n  \1", text)
    project = parse_project(text, "starter.yaml")
    assert [z.function for z in project.config.zones] == ["leisure", "ecological", "social"]
    assert project.config.entrances[0].point == (50.0, 0.0) and project.warnings == []


@pytest.mark.parametrize("path", ["configs/community_a.yaml", "configs/community_c.yaml",
                                  "fractscape/data/species.yaml", "fractscape/data/templates.yaml"])
def test_libyaml_and_pure_python_parsers_give_the_same_document(path, monkeypatch):
    from fractscape.config import yaml_loader

    raw = (Path(__file__).resolve().parents[1] / path).read_bytes()
    fast = yaml_loader.parse_document(raw, path)
    monkeypatch.setattr(yaml_loader, "_FastLoader", None)
    slow = yaml_loader.parse_document(raw, path)
    assert fast.data == slow.data
    assert fast.positions == slow.positions and fast.key_positions == slow.key_positions


def test_a_document_libyaml_refuses_gets_the_pure_python_message(monkeypatch):
    from fractscape.config import yaml_loader

    fast = problems("site: {width_m: 10, depth_m: 10}\nterrain: [1, 2\n")
    monkeypatch.setattr(yaml_loader, "_FastLoader", None)
    assert fast == problems("site: {width_m: 10, depth_m: 10}\nterrain: [1, 2\n")
