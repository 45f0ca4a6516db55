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


class ProcessMemo:
    """The ``size`` most recently used results by key (none while ``size`` is 0); a hit is a deep
    copy when ``copy_on_hit``, so a caller that changes what it got changes nothing kept."""

    def __init__(self, name: str, *, copy_on_hit: bool = True):
        self.name = name
        self.size = 0
        self.copy_on_hit = copy_on_hit
        self.hits = 0
        self._entries: dict = {}
        MEMOS[name] = self

    def get(self, key):
        if self.size <= 0 or key not in self._entries:
            return None
        value = self._entries.pop(key)
        self._entries[key] = value                  # most recently used last
        self.hits += 1
        return copy.deepcopy(value) if self.copy_on_hit else value

    def put(self, key, value) -> None:
        if self.size <= 0:
            return
        self._entries[key] = copy.deepcopy(value) if self.copy_on_hit else value
        while len(self._entries) > self.size:
            del self._entries[next(iter(self._entries))]

    def set_size(self, size: int) -> None:
        self.size = int(size)
        if self.size <= 0:
            self._entries.clear()


def enable(size: int = 2) -> None:
    """Keep ``size`` results in every memo (0: none, and forget all)."""
    for memo in MEMOS.values():
        memo.set_size(size)
