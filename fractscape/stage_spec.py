"""What a stage declares: the config sections, grids, objects and metrics it reads and writes.

Each stage class has a ``spec`` (:class:`StageSpec`). The pipeline runs a stage on a view of the
run's context that holds only what the spec declares (:func:`declared_view`): reading or writing
anything else raises :class:`UndeclaredAccess`, so a stage that grows a new input without
declaring it fails in the tests, not in a later stage cache or tiling that trusted the spec.
The declaration is the ground for what comes next: :meth:`StageSpec.cache_inputs` names what a
stage-cache key must hash, and ``kind`` says how a stage could be tiled.
"""

from __future__ import annotations

from collections.abc import MutableMapping
from dataclasses import dataclass
from typing import NamedTuple

from .errors import FractscapeError

__all__ = ["KINDS", "ProjectFile", "StageSpec", "UndeclaredAccess", "declared_view"]

#: how a stage's output at a cell depends on its inputs: at that cell only (pointwise), on a
#: bounded neighbourhood (stencil, tiles with a halo), on the whole grid through a reduction
#: (global: a statistic, a mean, a fit), or on cells arbitrarily far away (non-local: routing,
#: relaxation to convergence, distance transforms)
KINDS = ("pointwise", "stencil", "global", "non-local")


class ProjectFile(NamedTuple):
    """What a stage may know of the project file itself: its name and sha256 (for messages)."""

    file: str
    sha256: str


class UndeclaredAccess(FractscapeError, LookupError):
    """A stage read or wrote something its spec does not declare (a bug in fractscape).

    Not a KeyError, so that ``grids.get(name)`` of an undeclared name raises instead of
    answering None as a missing grid would.
    """


@dataclass(frozen=True)
class StageSpec:
    """A stage's declared inputs and outputs.

    Parameters
    ----------
    config : tuple of str
        Top-level config sections (and keys such as ``seed``) the stage reads.
    reads, writes : tuple of str
        Grids read, and grids written (a stage may also read what it writes).
    reads_objects, writes_objects : tuple of str
        Non-grid results (the layout, the plants, the water bodies) read and written.
    reads_metrics, writes_metrics : tuple of str
        Metric sections read, and written (or amended).
    kind : {"pointwise", "stencil", "global", "non-local"}
        How the stage could be tiled (:data:`KINDS`).
    """

    config: tuple[str, ...] = ()
    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()
    reads_objects: tuple[str, ...] = ()
    writes_objects: tuple[str, ...] = ()
    reads_metrics: tuple[str, ...] = ()
    writes_metrics: tuple[str, ...] = ()
    kind: str = "global"

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {self.kind!r}")

    def cache_inputs(self) -> dict[str, tuple[str, ...]]:
        """What a stage-cache key must cover: the config sections (``site`` always: every stage
        reads the grid it defines), and the grids, objects and metric sections read."""
        config = self.config if "site" in self.config else ("site",) + self.config
        return {"config": config, "grids": self.reads, "objects": self.reads_objects, "metrics": self.reads_metrics}


class _Declared(MutableMapping):
    """A dict of the run's context seen through a stage's declaration."""

    def __init__(self, data: dict, readable, writable, *, what: str, stage: str):
        self._data, self._what, self._stage = data, what, stage
        self._writable = frozenset(writable)
        self._readable = frozenset(readable) | self._writable

    def _refuse(self, key, verb: str):
        raise UndeclaredAccess(f"stage {self._stage!r} {verb} the {self._what} {key!r}, which its spec does not "
                               f"declare (declared: {', '.join(sorted(self._readable)) or 'none'})")

    def __getitem__(self, key):
        if key not in self._readable:
            self._refuse(key, "reads")
        return self._data[key]

    def get(self, key, default=None):
        if key not in self._readable:
            self._refuse(key, "reads")
        return self._data.get(key, default)

    def __contains__(self, key) -> bool:
        if key not in self._readable:
            self._refuse(key, "asks for")
        return key in self._data

    def __setitem__(self, key, value) -> None:
        if key not in self._writable:
            self._refuse(key, "writes")
        self._data[key] = value

    def __delitem__(self, key) -> None:
        if key not in self._writable:
            self._refuse(key, "deletes")
        del self._data[key]

    def __iter__(self):
        return (k for k in self._data if k in self._readable)

    def __len__(self) -> int:
        return sum(1 for _ in self)


class _DeclaredConfig:
    """The project config with only the declared sections readable."""

    _ALWAYS = frozenset({"name"})

    def __init__(self, config, sections, stage: str):
        object.__setattr__(self, "_config", config)
        object.__setattr__(self, "_sections", frozenset(sections) | self._ALWAYS)
        object.__setattr__(self, "_stage", stage)

    def __getattr__(self, name):
        if name not in self._sections:
            raise UndeclaredAccess(f"stage {self._stage!r} reads config section {name!r}, which its spec does not "
                                   f"declare (declared: {', '.join(sorted(self._sections))})")
        return getattr(self._config, name)

    def __setattr__(self, name, value):
        raise AttributeError("the config is read-only")


class _StageView:
    """The run's context as one stage may see it (:func:`declared_view`)."""

    def __init__(self, ctx, spec: StageSpec, stage: str):
        self._ctx = ctx
        self.grid = ctx.grid
        self.threads = ctx.threads
        # the file name and checksum, for messages; not the project itself, whose config would
        # reach every section past the declaration
        self.project = ProjectFile(ctx.project.file, ctx.project.sha256)
        self.warnings = ctx.warnings
        self.units = ctx.units
        self.config = _DeclaredConfig(ctx.config, spec.config, stage)
        self.grids = _Declared(ctx.grids, spec.reads, spec.writes, what="grid", stage=stage)
        self.objects = _Declared(ctx.objects, spec.reads_objects, spec.writes_objects, what="object", stage=stage)
        self.metrics = _Declared(ctx.metrics, spec.reads_metrics, spec.writes_metrics, what="metrics section",
                                 stage=stage)
        check_stop = getattr(ctx, "check_stop", None)
        if check_stop is not None:
            self.check_stop = check_stop

    def derived(self, key, make):
        return self._ctx.derived(key, make)


def declared_view(ctx, stage) -> _StageView:
    """``ctx`` seen through ``stage.spec``: undeclared reads and writes raise :class:`UndeclaredAccess`.

    Parameters
    ----------
    ctx : Context
        The run's context (:class:`fractscape.pipeline.Context`).
    stage : stage object
        A stage with a ``spec`` (:class:`StageSpec`) and a ``name`` (used in the messages).

    Returns
    -------
    _StageView
        A view sharing ``ctx``'s ``grid``, ``threads``, ``project``, ``warnings`` and ``units``, its
        derived-value cache and, where ``ctx`` has one, ``check_stop``; its ``config`` holds only the
        declared sections (and ``name``), read-only; its ``grids``, ``objects`` and ``metrics`` only
        the declared names, writable only where declared as written.

    Notes
    -----
    Creating the view checks nothing; an access to an undeclared config section, grid, object or
    metrics section through it raises :class:`UndeclaredAccess`.
    """
    return _StageView(ctx, stage.spec, stage.name)
