"""Stages declare what they read and write; the pipeline holds them to it."""

import numpy as np
import pytest

from fractscape.pipeline import STAGES, Context, run_stages
from fractscape.project import parse_project
from fractscape.site.frame import SiteGrid
from fractscape.stage_spec import KINDS, StageSpec, UndeclaredAccess, declared_view
from tests.conftest import MINIMAL


def context(text=MINIMAL):
    project = parse_project(text)
    return Context(project=project, grid=SiteGrid.from_site(project.config.site))


class Reader:
    """A stage that reads what its spec may not declare."""

    name = "reader"
    channels: dict = {}

    def __init__(self, spec, read):
        self.spec, self.read = spec, read

    def run(self, ctx):
        return self.read(ctx)


def test_every_stage_declares_its_inputs_outputs_kind_and_peak():
    names = [s.name for s in STAGES]
    assert names[0] == "site" and len(set(names)) == len(names)
    config = parse_project(MINIMAL).config
    for stage in STAGES:
        assert isinstance(stage.spec, StageSpec) and stage.spec.kind in KINDS
        assert set(stage.channels) <= set(stage.spec.writes), stage.name     # an EXR channel is a grid it writes
        assert stage.peak_bytes(config) >= 0
        inputs = stage.spec.cache_inputs()
        assert set(inputs) == {"config", "grids", "objects", "metrics"} and "site" in inputs["config"]


def test_reading_an_undeclared_grid_object_metric_or_config_section_fails():
    ctx = context()
    ctx.grids["height"] = np.zeros(ctx.grid.shape)
    ctx.grids["slope"] = np.zeros(ctx.grid.shape)
    spec = StageSpec(config=("terrain",), reads=("height",))
    assert Reader(spec, lambda c: c.grids["height"]).run(declared_view(ctx, Reader(spec, None))).shape == ctx.grid.shape
    for read, what in [(lambda c: c.grids["slope"], "grid 'slope'"),
                       (lambda c: "slope" in c.grids, "grid 'slope'"),
                       (lambda c: c.objects.get("layout"), "object 'layout'"),
                       (lambda c: c.metrics["terrain"], "metrics section 'terrain'"),
                       (lambda c: c.config.water, "config section 'water'")]:
        stage = Reader(spec, read)
        with pytest.raises(UndeclaredAccess, match=f"stage 'reader' .*{what}"):
            stage.run(declared_view(ctx, stage))


def test_writing_an_undeclared_grid_fails_and_a_declared_one_lands():
    ctx = context()
    spec = StageSpec(writes=("height",))
    view = declared_view(ctx, Reader(spec, None))
    view.grids["height"] = np.ones(ctx.grid.shape)
    assert ctx.grids["height"].sum() == ctx.grid.shape[0] * ctx.grid.shape[1]
    with pytest.raises(UndeclaredAccess, match="writes the grid 'slope'"):
        view.grids["slope"] = np.ones(ctx.grid.shape)
    assert "slope" not in ctx.grids


def test_the_pipeline_runs_stages_on_their_declared_view(monkeypatch):
    import fractscape.pipeline as pipeline

    terrain = next(s for s in STAGES if s.name == "terrain")

    class Narrow(type(terrain)):
        spec = StageSpec(config=("terrain",), writes=("height", "slope", "dimension"), writes_metrics=("terrain",))

    monkeypatch.setattr(pipeline, "STAGES", (Narrow(),))
    with pytest.raises(UndeclaredAccess, match="stage 'terrain' reads config section 'zones'"):
        run_stages(context())
    monkeypatch.setattr(pipeline, "STAGES", (terrain,))
    assert run_stages(context()).grids["height"].shape == (30, 40)


def test_an_unknown_kind_is_refused():
    with pytest.raises(ValueError, match="kind must be one of"):
        StageSpec(kind="magic")
