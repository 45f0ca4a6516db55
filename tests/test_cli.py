"""Command line: exit codes, messages, and commands that must stay light."""

import json
import subprocess
import sys
import textwrap

import jsonschema
import pytest
import yaml
from click.testing import CliRunner

from fractscape.cli import main
from tests.conftest import CONFIGS, MINIMAL


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_help_and_validate_do_not_import_numba(write_project):
    path = write_project()
    code = textwrap.dedent(f"""
        import sys
        from click.testing import CliRunner
        from fractscape.cli import main
        assert CliRunner().invoke(main, ["--help"]).exit_code == 0
        result = CliRunner().invoke(main, ["validate", {str(path)!r}])
        assert result.exit_code == 0, result.output
        heavy = [m for m in ("numba", "llvmlite", "matplotlib", "OpenEXR") if m in sys.modules]
        assert not heavy, heavy
    """)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr


def test_validate_ok(write_project):
    result = invoke("validate", write_project())
    assert result.exit_code == 0
    assert "ok (20 × 15 m, grid 30 × 40 cells (rows × columns) of 0.5 m, 0 warning(s))" in result.output


@pytest.mark.parametrize("edit, key", [
    (("n_max: 60", "n_maxx: 60"), "terrain.n_maxx"),         # bad key
    (("n_max: 60", "n_max: lots"), "terrain.n_max"),         # bad type
    (("width_m: 20", "width_m: 0"), "site.width_m"),          # bad range
])
def test_bad_project_exits_2_with_one_line_naming_the_key(write_project, edit, key):
    path = write_project(MINIMAL.replace(*edit))
    for command in ("validate", "generate"):
        args = [command, path] + (["-o", path.parent / "out"] if command == "generate" else [])
        result = invoke(*args)
        assert result.exit_code == 2
        lines = result.output.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"{path}:") and f" {key}: " in lines[0]
        assert "Traceback" not in result.output
    assert not (path.parent / "out").exists()


def test_missing_file_is_a_clean_error(tmp_path):
    result = invoke("validate", tmp_path / "nope.yaml")
    assert result.exit_code == 2 and "cannot read the file" in result.output


def test_warnings_do_not_fail_validation(write_project):
    result = invoke("validate", write_project(MINIMAL.replace("n_max: 60", "n_max: 5000")))
    assert result.exit_code == 0 and "warning: terrain.n_max: 5000 is outside the recommended range" in result.output


def test_set_override_is_validated(write_project):
    result = invoke("validate", write_project(), "--set", "terrain.n_max=-4")
    assert result.exit_code == 2 and "(--set): terrain.n_max: expected an integer ≥ 1" in result.output


def test_init_writes_a_valid_commented_starter(tmp_path):
    target = tmp_path / "site.yaml"
    assert invoke("init", target, "--name", "Riverside").exit_code == 0
    text = target.read_text()
    assert text.startswith("#") and 'name: "Riverside"' in text
    assert invoke("validate", target).exit_code == 0
    again = invoke("init", target)
    assert again.exit_code == 2 and "pass --force" in again.output


def test_schema_command_and_shipped_configs_agree():
    schema = json.loads(invoke("schema").output)
    jsonschema.Draft202012Validator.check_schema(schema)
    for path in CONFIGS:
        jsonschema.validate(yaml.safe_load(path.read_text()), schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"name": "x", "site": {"width_m": 10, "depth_m": 10}, "terain": {}}, schema)
    assert invoke("schema", "--path").output.strip().endswith("project.schema.json")
    json.loads(invoke("schema", "--report").output)


def test_show_versions():
    result = invoke("--show-versions")
    assert result.exit_code == 0
    for name in ("fractscape", "python", "numpy", "numba", "openexr"):
        assert name in result.output


def test_threads_beyond_the_limit_are_refused(write_project, tmp_path):
    result = invoke("generate", write_project(), "-o", tmp_path / "out", "--threads", "999")
    assert result.exit_code == 2 and "--threads must be between 1 and" in result.output
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("name", ['C:\\new site', 'a\\x', 'say "hi"', "two\nlines", "Ünïcödé 小区"])
def test_init_keeps_any_project_name_intact(tmp_path, name):
    target = tmp_path / "p.yaml"
    assert invoke("init", target, "--name", name).exit_code == 0
    assert yaml.safe_load(target.read_text())["name"] == name
    assert invoke("validate", target).exit_code == 0
    assert [p.name for p in tmp_path.iterdir()] == ["p.yaml"]      # no temporary file left


def test_warnings_as_errors(write_project, tmp_path):
    path = write_project(MINIMAL.replace("n_max: 60", "n_max: 5000"))
    for args in (["validate", path], ["generate", path, "-o", tmp_path / "o"]):
        result = invoke(*args, "--warnings-as-errors")
        assert result.exit_code == 2
        assert result.output.strip() == (f"{path}:8:10: terrain.n_max: 5000 is outside the recommended range "
                                         "50–500 (paper II.B (200–300 at 1920×1080) and III.B.1 (50–500 across "
                                         "scales))")
    assert not (tmp_path / "o").exists()


def test_the_console_entry_keeps_exit_codes_and_output_when_it_skips_teardown(tmp_path, write_project):
    """`python -m fractscape` (like the console script) leaves by os._exit after flushing: exit codes
    and every line of stdout and stderr must survive it."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("site: {width_m: -5}\n")
    run = lambda *a: subprocess.run([sys.executable, "-m", "fractscape", *map(str, a)],  # noqa: E731
                                    capture_output=True, text=True, timeout=300)
    version = run("--version")
    assert version.returncode == 0 and "fractscape, version" in version.stdout
    refused = run("validate", bad)
    assert refused.returncode == 2 and "site.width_m" in refused.stderr
    ok = run("validate", write_project())
    assert ok.returncode == 0, ok.stderr
