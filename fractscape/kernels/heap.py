"""An indexed binary min-heap for the grid searches (Dijkstra's queue with decrease-key).

The heap holds node indices; ``dist[node]`` is the key, ties are broken by the smaller node, and
``where[node]`` is the node's slot in the heap (kept up to date by both sifts), so that a node whose
distance drops is moved up in O(log n) without a second entry. The order depends on nothing but
the keys and the node numbers, so every search built on it is deterministic.
"""

from __future__ import annotations

from .._jit import helper

__all__ = ["before", "sift_up", "sift_down"]


@helper()
def before(dist, a, b):
    """Heap order: smaller distance first, then smaller node."""
    da, db = dist[a], dist[b]
    return da < db or (da == db and a < b)


@helper()
def sift_up(heap, where, dist, i):
    """Move the node in slot ``i`` up to its place (after its key decreased or it was appended)."""
    node = heap[i]
    while i > 0:
        parent = (i - 1) >> 1
        other = heap[parent]
        if not before(dist, node, other):
            break
        heap[i] = other
        where[other] = i
        i = parent
    heap[i] = node
    where[node] = i


@helper()
def sift_down(heap, where, dist, i, size):
    """Move the node in slot ``i`` down to its place among the first ``size`` slots."""
    node = heap[i]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        right = child + 1
        if right < size and before(dist, heap[right], heap[child]):
            child = right
        other = heap[child]
        if not before(dist, other, node):
            break
        heap[i] = other
        where[other] = i
        i = child
    heap[i] = node
    where[node] = i
