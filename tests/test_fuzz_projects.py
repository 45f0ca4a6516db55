"""Property: any mutation of a valid project file either runs or fails cleanly with exit 2.

Mutations: drop a key, duplicate a line, retype a value, perturb a number, insert random
bytes. Never another exception, never a traceback.
"""

import copy
import os

import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fractscape.cli import main

BASE = {
    "name": "fuzz",
    "seed": 3,
    "site": {"width_m": 8.0, "depth_m": 6.0, "cell_size_m": 0.5},
    "terrain": {
        "method": "layered", "n_max": 60, "h_min_m": 0.2, "h_max_m": 2.5, "dimension": 1.5,
        "window": {"centre": [-0.75, 0.0], "width": 3.0},
        "layers": [
            {"method": "mandelbrot", "scale": "macro"},
            {"method": "perlin", "wavelength_m": 4.0, "octaves": 3},
            {"method": "diamond_square", "wavelength_m": 6.0, "mask": {"polygon": [[0, 0], [4, 0], [4, 6]], "feather_m": 1}},
        ],
        "post": [{"op": "thermal", "talus_deg": 30, "iterations": 200}, {"op": "terrace", "step_m": 0.5}],
    },
    "materials": {"stone_slope_deg": 30.0},
    "output": {"preview": False, "mesh_max_triangles": 100, "unity_size": 33, "unreal_size": 127},
}

LEAF_VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-10 ** 6, 10 ** 6), st.integers(-10 ** 30, 10 ** 30),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8), st.lists(st.integers(-5, 5), max_size=3),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2))


def paths(node, prefix=()):
    if isinstance(node, dict):
        for key, value in node.items():
            yield prefix + (key,)
            yield from paths(value, prefix + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield prefix + (i,)
            yield from paths(value, prefix + (i,))


ALL_PATHS = list(paths(BASE))


def parent_of(doc, path):
    node = doc
    for part in path[:-1]:
        node = node[part]
    return node


@st.composite
def mutated_documents(draw):
    doc = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(ALL_PATHS))
        try:
            parent = parent_of(doc, path)
            current = parent[path[-1]]
        except (KeyError, IndexError, TypeError):
            continue
        if not isinstance(parent, (dict, list)):      # an earlier mutation replaced this branch
            continue
        kind = draw(st.sampled_from(["drop", "retype", "perturb"]))
        if kind == "drop":
            del parent[path[-1]]
        elif kind == "retype":
            parent[path[-1]] = draw(LEAF_VALUES)
        elif isinstance(current, (int, float)) and not isinstance(current, bool):
            parent[path[-1]] = current * draw(st.sampled_from([-1, 0, 0.5, 2, 10, 1e6]))
    text = yaml.safe_dump(doc, sort_keys=False).encode()
    if draw(st.booleans()):                                   # duplicate one line
        lines = text.splitlines(keepends=True)
        i = draw(st.integers(0, len(lines) - 1))
        text = b"".join(lines[:i + 1] + [lines[i]] + lines[i + 1:])
    if draw(st.integers(0, 4)) == 0:                          # random bytes somewhere
        at = draw(st.integers(0, len(text)))
        text = text[:at] + draw(st.binary(min_size=1, max_size=6)) + text[at:]
    return text


def small_enough(text):
    """Generate only what stays small: the property is about errors, not long runs."""
    try:
        doc = yaml.safe_load(text)
        site, terrain = doc["site"], doc["terrain"]
        cells = (site["width_m"] / site.get("cell_size_m", 0.5)) * (site["depth_m"] / site.get("cell_size_m", 0.5))
        layers = terrain.get("layers") or []
        post = terrain.get("post") or []
        return (0 < cells <= 5000 and terrain.get("n_max", 300) <= 2000
                and all((p.get("iterations") or 0) <= 2000 for p in post)
                and all((layer.get("n_max") or 0) <= 2000 for layer in layers))
    except Exception:
        return False


# CI replays the same examples every run (derandomize); FUZZ_EXAMPLES=5000 explores afresh
@settings(max_examples=int(os.environ.get("FUZZ_EXAMPLES", "120")), derandomize="FUZZ_EXAMPLES" not in os.environ,
          deadline=None, suppress_health_check=list(HealthCheck))
@given(mutated_documents())
def test_mutated_projects_run_or_fail_cleanly(tmp_path_factory, text):
    folder = tmp_path_factory.mktemp("fuzz")
    path = folder / "p.yaml"
    path.write_bytes(text)
    runner = CliRunner()
    checked = runner.invoke(main, ["validate", str(path)])
    assert checked.exit_code in (0, 2), checked.output
    assert "Traceback" not in checked.output and "internal error" not in checked.output, checked.output
    if checked.exit_code == 0 and small_enough(text):
        run = runner.invoke(main, ["generate", str(path), "-o", str(folder / "out"), "-q"])
        assert run.exit_code in (0, 2), run.output
        assert "internal error" not in run.output, run.output
