"""Results kept for the life of a long-lived process (``fractscape watch``), by their inputs.

A :class:`ProcessMemo` holds the last few results of a deterministic, costly computation (the
vegetation's derived and measured variants, a fitted shoreline) under a key of everything it
depends on. Memos are off unless :func:`enable` turns them on: a one-shot `generate` would only
keep memory past the stage that needed it. ``fractscape watch`` turns them on, so an edit that
leaves a computation's inputs as they were (a coverage edit and the species' variants, a depth
edit and the shoreline) skips it. Whatever a memo returns is what computing again gives: the
same inputs, the same code, no random state (random numbers are keyed by seed and position).
"""

from __future__ import annotations

import copy

__all__ = ["ProcessMemo", "enable", "MEMOS"]

#: every memo made, by name
MEMOS: dict[str, "ProcessMemo"] = {}
#: results each memo keeps (0: off); :func:`enable` sets it for all, made already or later
_size = 0


class ProcessMemo:
    """The ``size`` most recently used results by key (none while ``size`` is 0); a hit is a deep
    copy when ``copy_on_hit``, so a caller that changes what it got changes nothing kept."""

    def __init__(self, name: str, *, copy_on_hit: bool = True):
        self.name = name
        self.copy_on_hit = copy_on_hit
        self.hits = 0
        self._entries: dict = {}
        MEMOS[name] = self

    def get(self, key):
        if _size <= 0 or key not in self._entries:
            return None
        value = self._entries.pop(key)
        self._entries[key] = value                  # most recently used last
        self.hits += 1
        return copy.deepcopy(value) if self.copy_on_hit else value

    def put(self, key, value) -> None:
        if _size <= 0:
            return
        self._entries[key] = copy.deepcopy(value) if self.copy_on_hit else value
        while len(self._entries) > _size:
            del self._entries[next(iter(self._entries))]


def enable(size: int = 2) -> None:
    """Keep ``size`` results in every memo, made already or later (0: none, and forget all)."""
    global _size
    _size = int(size)
    for memo in MEMOS.values():
        while len(memo._entries) > _size:
            del memo._entries[next(iter(memo._entries))]
