"""`fractscape bench --quick`: the smoke run CI keeps (it runs and its checks hold; no timing thresholds)."""

import json

import pytest

from click.testing import CliRunner

from fractscape.benchmark import baselines
from fractscape.cli import main
from fractscape.kernels.escape_time import escape_time


def test_bench_quick_runs_and_its_checks_hold(tmp_path):
    out = tmp_path / "bench.json"
    result = CliRunner().invoke(main, ["bench", "--quick", "--size", "320x180", "--json", str(out)],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output
    figures = json.loads(out.read_text())
    assert figures["checks"] and all(figures["checks"].values())
    assert figures["machine"]["threading_layer"] and figures["machine"]["cores"] >= 1
    names = {t["name"] for t in figures["timings"]}
    assert {"escape time (integer N)", "Perlin fBm, 6 octaves", "box counting (occupied)"} <= names
    assert all(t["min_s"] <= t["median_s"] <= t["max_s"] for t in figures["timings"])


def test_bench_scaling_and_pipeline_figures(tmp_path):
    from tests.conftest import EVERY_STAGE, ROOT
    out = tmp_path / "bench.json"
    (tmp_path / "every_stage.yaml").write_text(EVERY_STAGE)
    result = CliRunner().invoke(main, ["bench", "--quick", "--size", "160x90", "--scaling", "--pipeline",
                                       str(tmp_path / "every_stage.yaml"), "--json", str(out)],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output
    figures = json.loads(out.read_text())
    points = figures["scaling"]["points"]
    assert [p["pixels"] for p in points] == sorted(p["pixels"] for p in points) and len(points) == 4
    assert figures["pipeline"][0]["name"] == "generate every_stage.yaml" and figures["pipeline"][0]["cells"] == 48 * 60
    assert figures["startup"]["kernels_second_run"]["compiled"] == 0 and figures["startup"]["generate_startup_s"] > 0
    site = figures["site_scaling"]["points"]
    assert [p["area_m2"] for p in site] == [300, 1200, 4800] and all("zones" in p["stages_s"] for p in site)
    import subprocess
    import sys
    plot = subprocess.run([sys.executable, str(ROOT / "bench" / "plot_scaling.py"), str(out), "--out",
                           str(tmp_path / "scaling.png")], capture_output=True, text=True, timeout=120)
    assert plot.returncode == 0, plot.stderr
    assert (tmp_path / "scaling.png").stat().st_size > 10_000
    assert (tmp_path / "scaling_site.png").stat().st_size > 10_000


def test_numpy_baseline_counts_equal_the_kernel_with_and_without_shortcut():
    args = dict(centre=(-0.75, 0.45), width=3.5, n_max=120)
    kernel = escape_time((45, 80), smooth=False, **args)
    assert (baselines.numpy_escape_counts((45, 80), **args) == kernel).all()
    assert (baselines.numpy_escape_counts((45, 80), cardioid=True, **args) == kernel).all()


def test_bad_size_is_a_usage_error():
    result = CliRunner().invoke(main, ["bench", "--quick", "--size", "big"])
    assert result.exit_code == 2 and "--size expects COLSxROWS" in result.output


def test_cold_start_and_peak_memory_are_measured_in_fresh_processes(write_project, cold_generate, tmp_path):
    from fractscape.benchmark import cold_start, peak_memory

    cold = cold_generate["cold"]            # the suite's one cold-compile run (conftest.cold_generate)
    # an empty cache: this process compiles, and loads what its compile-ahead helper cached first
    assert cold["kernels"]["compiled"] > 0
    assert cold["wall_s"] > cold["pipeline_s"] > 0
    with pytest.raises(ValueError, match="not empty"):
        cold_start(write_project(), cache_dir=cold_generate["cache"])
    project = write_project()
    memory = peak_memory(project)
    assert memory["cells"] == 40 * 30 and memory["output_grid_bytes"] % (8 * 1200) == 0
    assert memory["output_grid_bytes"] >= 8 * 1200 * 4            # height, slope, dimension, material at least
    assert memory["peak_bytes"] > 0 and memory["max_rss_bytes"] > memory["peak_bytes"]
    assert memory["ratio"] == memory["peak_bytes"] / memory["output_grid_bytes"]
    written = memory["written_array_bytes"]
    assert written["exr"] >= 4 * 1200 * 4 and written["png"] > 0           # float32 channels, images
    assert memory["ratio_to_written_arrays"] == memory["peak_bytes"] / sum(written.values())


def test_written_array_bytes_counts_each_format_at_its_stored_type(tmp_path):
    import struct

    import numpy as np
    from PIL import Image

    from fractscape.benchmark import written_array_bytes
    from fractscape.io.exr import write_exr

    write_exr(tmp_path / "a.exr", {"height": np.zeros((3, 5)), "slope": np.zeros((3, 5))}, attributes={})
    Image.fromarray(np.zeros((4, 6, 3), np.uint8)).save(tmp_path / "b.png")
    Image.fromarray(np.zeros((4, 6), np.uint16)).save(tmp_path / "c.png")
    (tmp_path / "d.r16").write_bytes(bytes(10))
    (tmp_path / "e.csv").write_text("x\n1\n")
    chunks = struct.pack("<I4s", 4, b"JSON") + b"{}  " + struct.pack("<I4s", 12, b"BIN\0") + bytes(12)
    (tmp_path / "f.glb").write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks)
    assert written_array_bytes(tmp_path) == {"exr": 2 * 15 * 4, "png": 4 * 6 * 3 + 4 * 6 * 2, "r16": 10, "glb": 12}


def test_a_threading_layer_that_cannot_load_is_one_line_and_exit_2():
    import subprocess
    import sys

    loads = subprocess.run([sys.executable, "-c", "import numba.np.ufunc.tbbpool"], capture_output=True, timeout=60)
    if loads.returncode == 0:
        pytest.skip("libtbb is installed here: the tbb layer loads")
    # a fresh process: a layer, once loaded, stays for the life of the process
    result = subprocess.run([sys.executable, "-m", "fractscape", "bench", "--quick", "--threading-layer", "tbb"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and "--threading-layer tbb: No threading layer could be loaded" in result.stderr
