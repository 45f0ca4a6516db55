"""Kernel cache: keyed by version and kernel sources, never a reason to crash."""

import os
import subprocess
import sys
import textwrap

from fractscape import _jit

RUN_KERNEL = textwrap.dedent("""
    import sys
    from fractscape import _jit
    from fractscape.kernels.escape_time import _escape_time_kernel, escape_time
    counts = escape_time((8, 8), centre=(-0.75, 0.0), width=3.0, n_max=50)
    print(_jit.CACHE_DIR)
    print(len(_escape_time_kernel.stats.cache_hits))
    print(float(counts.sum()))
""")


def _run(code, env_updates):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(env_updates)
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          timeout=300)


def test_cache_key_follows_version_and_sources():
    key = _jit.cache_key()
    assert key.startswith(f"numba-{_jit.__version__}-") and len(key.split("-")[-1]) == 16


def test_unwritable_bases_are_skipped(tmp_path):
    assert _jit.choose_cache_dir(["/dev/null/cannot"]) is None
    assert _jit.choose_cache_dir(["/dev/null/cannot", tmp_path]) == tmp_path / _jit.cache_key()


def test_default_cache_is_used_and_hit_on_the_second_run(tmp_path):
    env = {"XDG_CACHE_HOME": str(tmp_path)}
    first = _run(RUN_KERNEL, env)
    assert first.returncode == 0, first.stderr
    cache_dir, hits, total = first.stdout.split()
    assert cache_dir.startswith(str(tmp_path)) and _jit.cache_key() in cache_dir
    second = _run(RUN_KERNEL, env)
    assert second.returncode == 0, second.stderr
    assert second.stdout.split()[1] != "0"          # loaded from the cache, not compiled
    assert second.stdout.split()[2] == total


def test_no_writable_cache_falls_back_with_a_notice():
    code = textwrap.dedent("""
        import platformdirs, tempfile
        platformdirs.user_cache_dir = lambda *a, **k: "/dev/null/user-cache"
        tempfile.gettempdir = lambda: "/dev/null/tmp"
    """) + RUN_KERNEL
    result = _run(code, {})
    assert result.returncode == 0, result.stderr
    assert "no writable cache directory" in result.stderr
    assert result.stdout.split()[0] == "None"


def test_cache_key_changes_when_any_kernel_source_changes(tmp_path, monkeypatch):
    import shutil
    copy = tmp_path / "fractscape"
    shutil.copytree(_jit._PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(_jit, "_PACKAGE", copy)
    before = _jit.kernel_source_hash()
    assert before == _jit.kernel_source_hash()
    (copy / "cli" / "generate.py").write_text("# not a kernel source\n")
    assert _jit.kernel_source_hash() == before
    slope = copy / "kernels" / "slope.py"
    slope.write_text(slope.read_text() + "\n# edited\n")
    assert _jit.kernel_source_hash() != before


def test_a_second_generate_compiles_nothing(cold_generate):
    """A first run on an empty cache compiles every kernel it needs; a second run of the same project
    (every stage) loads them all."""
    first, warm = cold_generate["first"]["run"]["kernels"], cold_generate["warm"]["run"]["kernels"]
    assert first["compiled"] > 0
    assert warm["compiled"] == 0 and warm["loaded_from_cache"] > 0
    # the first run started a helper to compile the later stages' kernels beside it; the second did not
    assert cold_generate["first"]["run"]["compile_ahead"] is True
    assert cold_generate["warm"]["run"]["compile_ahead"] is False
    assert cold_generate["first"]["outputs"] == cold_generate["warm"]["outputs"]       # same bytes, warm or cold


def test_the_compile_ahead_helper_starts_only_on_a_cold_cache_for_a_project_on_disk(tmp_path, monkeypatch):
    from fractscape import _jit, compile_ahead
    from fractscape.project import load_project, parse_project
    from tests.conftest import EVERY_STAGE

    (tmp_path / "p.yaml").write_text(EVERY_STAGE)
    project = load_project(tmp_path / "p.yaml")
    monkeypatch.setattr(_jit, "CACHE_DIR", str(tmp_path / "empty"))
    assert compile_ahead.should_start(project)
    assert not compile_ahead.should_start(parse_project(EVERY_STAGE, "nowhere.yaml"))      # no file to hand over
    monkeypatch.setenv(compile_ahead.ENV_SWITCH, "0")
    assert not compile_ahead.should_start(project)
    monkeypatch.delenv(compile_ahead.ENV_SWITCH)
    marker = tmp_path / "empty" / "kernels_x" / "turtle.interpret-104.py311.nbi"
    marker.parent.mkdir(parents=True)
    marker.write_bytes(b"")
    assert not compile_ahead.should_start(project)                                        # warm: no process
