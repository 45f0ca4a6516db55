"""The stage cache (fractscape/stage_cache.py): reused stages give the bytes a clean run gives, an
edit recomputes only the stages that read it, and a damaged entry is recomputed, never trusted."""

import json

import pytest
from click.testing import CliRunner

from fractscape.cli import main
from fractscape.pipeline import generate
from fractscape.project import load_project
from fractscape.stage_cache import DiskStageCache, MemoryStageCache
from tests.conftest import EVERY_STAGE

#: what differs between two runs of the same project whatever the cache: when and how fast
RUN_ONLY = ("generated_at", "timings_s", "run")


def same_outputs(a, b):
    """The files of two output folders, byte for byte (the report but its time-dependent keys)."""
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(p.name for p in b.iterdir())
    for name in names:
        if name == "report.json":
            ra, rb = (json.loads((d / name).read_text()) for d in (a, b))
            for key in RUN_ONLY:
                ra.pop(key), rb.pop(key)
            assert ra == rb
        else:
            assert (a / name).read_bytes() == (b / name).read_bytes(), name


@pytest.fixture(scope="module")
def project_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("cache") / "every.yaml"
    path.write_text(EVERY_STAGE, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def warm(project_file, tmp_path_factory):
    """A cache filled by one run, and a clean run (no cache) of the same project."""
    root = tmp_path_factory.mktemp("warm")
    cache = DiskStageCache(root / "cache")
    first = generate(load_project(project_file), root / "first", cache=cache)
    clean = generate(load_project(project_file), root / "clean")
    return cache, first, clean, root


def test_a_first_run_computes_every_stage_and_a_second_reuses_them_all_for_the_same_bytes(warm, project_file):
    cache, first, clean, root = warm
    assert set(first.report["run"]["stage_cache"]["stages"].values()) == {"computed"}
    again = generate(load_project(project_file), root / "again", cache=cache)
    assert set(again.report["run"]["stage_cache"]["stages"].values()) == {"reused"}
    import jsonschema

    from fractscape.io.report import schema_path

    jsonschema.validate(again.report, json.loads(schema_path().read_text()))
    same_outputs(root / "again", root / "clean")
    same_outputs(root / "first", root / "clean")


@pytest.mark.parametrize("override, recomputed", [
    ("vegetation.coverage=0.3", {"vegetation", "design checks"}),
    ("water.bodies[0].area_m2=20", {"water", "paths", "materials", "vegetation", "design checks"}),
])
def test_an_edit_recomputes_the_stages_that_read_it_and_writes_what_a_clean_run_writes(
        warm, project_file, tmp_path, override, recomputed):
    cache = warm[0]
    edited = generate(load_project(project_file, [override]), tmp_path / "cached", cache=cache)
    stages = edited.report["run"]["stage_cache"]["stages"]
    assert {s for s, how in stages.items() if how == "computed"} == recomputed
    generate(load_project(project_file, [override]), tmp_path / "clean")
    same_outputs(tmp_path / "cached", tmp_path / "clean")


def test_a_damaged_entry_is_recomputed_not_trusted(warm, project_file, tmp_path):
    cache, _, _, root = warm
    copy = DiskStageCache(tmp_path / "cache")
    copy.directory.mkdir()
    for path, _, _ in cache.entries():
        data = bytearray(path.read_bytes())
        data[-10] ^= 0xFF                                  # one flipped byte in every entry
        (copy.directory / path.name).write_bytes(bytes(data))
    result = generate(load_project(project_file), tmp_path / "out", cache=copy)
    assert set(result.report["run"]["stage_cache"]["stages"].values()) == {"computed"}
    same_outputs(tmp_path / "out", root / "clean")


def test_the_folder_keeps_within_its_bound_least_recently_used_first(tmp_path):
    cache = DiskStageCache(tmp_path, max_bytes=3000)
    for i in range(5):
        cache.store(f"k{i}", {"grids": [], "payload": b"x" * 900})
    assert sum(size for _, size, _ in cache.entries()) <= 3000
    assert cache.load("k0") is None and cache.load("k4") is not None
    memory = MemoryStageCache(max_entries=2)
    for i in range(3):
        memory.store(f"k{i}", {"i": i})
    assert memory.load("k0") is None and memory.load("k2") == {"i": 2}


def test_cache_clear_empties_the_folder(warm, tmp_path):
    cache = DiskStageCache(tmp_path / "c")
    cache.store("k", {"grids": []})
    result = CliRunner().invoke(main, ["cache", "clear", "--cache", str(tmp_path / "c")])
    assert result.exit_code == 0 and "removed 1 entries" in result.output
    assert cache.entries() == []


def test_a_bad_cache_size_is_one_line_and_exit_2(project_file, tmp_path):
    result = CliRunner().invoke(main, ["generate", str(project_file), "-o", str(tmp_path / "o"), "--cache",
                                       str(tmp_path / "c"), "--cache-size", "3Q"])
    assert result.exit_code == 2 and "--cache-size: expected a size such as 512M or 4G" in result.output
    assert not (tmp_path / "o").exists()
