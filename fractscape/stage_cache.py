"""A content-addressed cache of stage results: `generate --cache DIR` recomputes only what an edit touches.

A stage's **key** is the sha256 of (docs/performance.md, "The stage cache"):

- the cache format and fractscape's code version: every file of the installed package (sources,
  species library, templates), so any change of the code is a new key;
- the versions of the libraries that shape outputs (:func:`fractscape._versions.versions`);
- the stage's name and the config sections it declares it reads (``site`` always: the grid), as
  resolved values;
- for every grid, object and metrics section it declares it reads or writes (a prior value it
  amends is an input too), the key of the stage that wrote it last (its **provenance**), or the
  sha256 of the content for the project's input grids (the existing ground, the boundary
  distance).

So the key covers everything the stage can see (:mod:`fractscape.stage_spec` enforces the
declaration: a stage that reads more fails its tests), and the random numbers are keyed by seed
and position, so equal keys give equal results. An **entry** is what the stage wrote: its grids,
objects and metrics sections, the warnings it added, and the grids it deleted.

Entries are pickles in files named by their key, written whole to a temporary file and renamed
into place (two runs at once never see half an entry), each behind a sha256 of its bytes: an entry
that does not match its checksum, or does not load, is deleted and recomputed, never trusted.
After each store the oldest entries (by last use) go until the folder is within its size bound.
Pickle runs code when it loads: point ``--cache`` at your own folder only.

:class:`MemoryStageCache` keeps entries in the process instead (``fractscape watch``).
"""

from __future__ import annotations

import hashlib
import json
import os
import pickle
import tempfile
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

__all__ = ["CACHE_FORMAT", "DEFAULT_MAX_BYTES", "StageCache", "MemoryStageCache", "DiskStageCache",
           "code_version", "stage_key", "input_provenance", "default_cache_dir", "run_cached"]

CACHE_FORMAT = 1
#: the default size bound of a cache folder (a run of community C stores about 40 MiB)
DEFAULT_MAX_BYTES = 2 * 2 ** 30
_MAGIC = b"fractscape-stage-cache\n"
_SUFFIX = ".stage"


@lru_cache(maxsize=1)
def code_version() -> str:
    """sha256 (first 16 hex digits) of every file of the installed package but bytecode."""
    package = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts and path.suffix not in (".pyc", ".pyo"):
            digest.update(path.relative_to(package).as_posix().encode())
            digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()[:16]


@lru_cache(maxsize=1)
def _libraries() -> tuple:
    """:func:`fractscape._versions.versions`, read once a process (20 ms a call: a key per stage)."""
    from ._versions import versions

    return tuple(sorted(versions().items()))


def _array_digest(array: np.ndarray) -> str:
    array = np.ascontiguousarray(array)
    digest = hashlib.sha256(f"{array.dtype.str}{array.shape}".encode())
    digest.update(array.view(np.uint8).reshape(-1).data if array.size else b"")
    return digest.hexdigest()


def input_provenance(ctx) -> dict:
    """The provenance of what the run's context holds before any stage: its input grids' contents
    and metrics sections (the existing ground and its summary, from the project's site inputs)."""
    out = {("grid", name): "input:" + _array_digest(array) for name, array in ctx.grids.items()}
    for name, section in ctx.metrics.items():
        text = json.dumps(section, sort_keys=True, default=repr)
        out[("metrics", name)] = "input:" + hashlib.sha256(text.encode()).hexdigest()
    return out


def stage_key(stage, config, provenance: dict) -> str:
    """The key of ``stage`` on ``config`` with its inputs written as ``provenance`` says (module docstring)."""
    from .config.export import config_to_dict

    spec = stage.spec
    inputs = spec.cache_inputs()
    # what it writes may already be there (the height it reshapes, the metrics section it amends):
    # the prior values are inputs too
    grids = sorted(set(inputs["grids"]) | set(spec.writes))
    objects = sorted(set(inputs["objects"]) | set(spec.writes_objects))
    metrics = sorted(set(inputs["metrics"]) | set(spec.writes_metrics))
    payload = {
        "format": CACHE_FORMAT, "code": code_version(), "libraries": _libraries(), "stage": stage.name,
        "config": {name: config_to_dict(getattr(config, name)) for name in inputs["config"]},
        "grids": {name: provenance.get(("grid", name)) for name in grids},
        "objects": {name: provenance.get(("object", name)) for name in objects},
        "metrics": {name: provenance.get(("metrics", name)) for name in metrics},
    }
    text = json.dumps(payload, sort_keys=True, default=repr, ensure_ascii=True)
    return hashlib.sha256(text.encode()).hexdigest()


class StageCache:
    """Where entries live: ``load(key)`` gives an entry or None, ``store(key, entry)`` keeps one."""

    description = "stage cache"

    def load(self, key: str):  # pragma: no cover - interface
        raise NotImplementedError

    def store(self, key: str, entry: dict) -> None:  # pragma: no cover - interface
        raise NotImplementedError


class MemoryStageCache(StageCache):
    """Entries kept in this process as pickled bytes (so a restored entry is a fresh copy), the
    ``max_entries`` most recently used."""

    description = "in memory"

    def __init__(self, max_entries: int = 64):
        self.max_entries = max_entries
        self._entries: dict[str, bytes] = {}

    def load(self, key: str):
        data = self._entries.pop(key, None)
        if data is None:
            return None
        self._entries[key] = data                      # most recently used last
        return pickle.loads(data)

    def store(self, key: str, entry: dict) -> None:
        self._entries[key] = pickle.dumps(entry, protocol=5)
        while len(self._entries) > self.max_entries:
            del self._entries[next(iter(self._entries))]


class DiskStageCache(StageCache):
    """Entries as files in ``directory`` (made when first stored), within ``max_bytes`` in all."""

    def __init__(self, directory: str | Path, max_bytes: int = DEFAULT_MAX_BYTES):
        self.directory = Path(directory)
        self.max_bytes = int(max_bytes)
        self.description = str(self.directory)

    def _path(self, key: str) -> Path:
        return self.directory / f"{key}{_SUFFIX}"

    def load(self, key: str):
        path = self._path(key)
        try:
            data = path.read_bytes()
        except OSError:
            return None
        head = len(_MAGIC) + 64
        digest = data[len(_MAGIC):head]
        try:
            if not data.startswith(_MAGIC) or hashlib.sha256(data[head:]).hexdigest().encode() != digest:
                raise ValueError("checksum")
            entry = pickle.loads(data[head:])
            if not isinstance(entry, dict) or entry.get("key") != key:
                raise ValueError("key")
        except Exception:                   # corrupt, truncated or foreign: recompute, never trust
            try:
                path.unlink(missing_ok=True)
            except OSError:                 # a read-only cache: leave it, recompute all the same
                pass
            return None
        try:
            os.utime(path)                  # last used: what eviction goes by
        except OSError:
            pass
        return entry

    def store(self, key: str, entry: dict) -> None:
        payload = pickle.dumps({**entry, "key": key}, protocol=5)
        data = _MAGIC + hashlib.sha256(payload).hexdigest().encode() + payload
        if len(data) > self.max_bytes:      # it would be evicted at once: not worth the write
            return
        self.directory.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=self.directory, prefix=".tmp-", suffix=_SUFFIX)
        try:
            with os.fdopen(fd, "wb") as handle:
                handle.write(data)
            os.replace(tmp, self._path(key))
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        self.evict()

    def entries(self) -> list[tuple[Path, int, float]]:
        """(path, bytes, last used) of every entry, oldest first."""
        out = []
        for path in self.directory.glob(f"*{_SUFFIX}"):
            if path.name.startswith(".tmp-"):
                continue
            try:
                st = path.stat()
            except OSError:
                continue
            out.append((path, st.st_size, st.st_mtime))
        return sorted(out, key=lambda e: (e[2], e[0].name))

    def evict(self) -> int:
        """Remove the oldest entries until the folder is within ``max_bytes``; returns how many went."""
        entries = self.entries()
        total = sum(size for _, size, _ in entries)
        removed = 0
        for path, size, _ in entries:
            if total <= self.max_bytes:
                break
            path.unlink(missing_ok=True)
            total -= size
            removed += 1
        # temporary files of runs that died mid-write, older than an hour
        for path in self.directory.glob(f".tmp-*{_SUFFIX}"):
            try:
                if path.stat().st_mtime < time.time() - 3600:
                    path.unlink()
            except OSError:
                pass
        return removed

    def clear(self) -> tuple[int, int]:
        """Remove every entry; returns (entries, bytes) removed."""
        if not self.directory.is_dir():
            return 0, 0
        entries = self.entries()
        for path, _, _ in entries:
            path.unlink(missing_ok=True)
        for path in self.directory.glob(f".tmp-*{_SUFFIX}"):
            path.unlink(missing_ok=True)
        return len(entries), sum(size for _, size, _ in entries)


def default_cache_dir() -> Path:
    """The stage cache's default folder: ``stages`` in the user cache directory."""
    from platformdirs import user_cache_dir

    return Path(user_cache_dir("fractscape")) / "stages"


def run_cached(stage, view_of, ctx, cache: StageCache, provenance: dict) -> str:
    """Run ``stage`` on ``ctx`` or restore it from ``cache``; returns "reused" or "computed".

    ``view_of(ctx, stage)`` makes the stage's declared view; ``provenance`` is updated with the
    stage's key for everything it writes."""
    spec = stage.spec
    key = stage_key(stage, ctx.config, provenance)
    entry = cache.load(key)
    if entry is not None:
        for name in entry["deleted"]:
            ctx.grids.pop(name, None)
        for name, array in entry["grids"]:
            ctx.grids[name] = array
        for name, value in entry["objects"]:
            ctx.objects[name] = value
        for name, value in entry["metrics"]:
            ctx.metrics[name] = value
        ctx.warnings.extend(entry["warnings"])
        outcome = "reused"
    else:
        before_grids = set(ctx.grids)
        warned = len(ctx.warnings)
        stage.run(view_of(ctx, stage))
        entry = {
            "grids": [(n, a) for n, a in ctx.grids.items() if n in spec.writes],
            "deleted": [n for n in spec.writes if n in before_grids and n not in ctx.grids],
            "objects": [(n, v) for n, v in ctx.objects.items() if n in spec.writes_objects],
            "metrics": [(n, v) for n, v in ctx.metrics.items() if n in spec.writes_metrics],
            "warnings": list(ctx.warnings[warned:]),
        }
        try:
            cache.store(key, entry)
        except OSError as exc:           # a full or read-only cache folder costs the reuse, not the run
            ctx.warnings.append(f"stage cache: cannot store stage {stage.name!r} ({exc.strerror or exc})")
        outcome = "computed"
    for name in spec.writes:
        provenance[("grid", name)] = key
    for name in spec.writes_objects:
        provenance[("object", name)] = key
    for name in spec.writes_metrics:
        provenance[("metrics", name)] = key
    return outcome
