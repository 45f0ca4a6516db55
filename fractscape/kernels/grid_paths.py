"""Least-cost paths over a grid whose edges are never stored: Dijkstra (1959) on the implicit graph.

Each cell of a (rows, cols) grid is a node (``node = row * cols + col``). Its edges are the moves of
a fixed list of offsets (the king's and knight's moves of :mod:`fractscape.design.routing`), and a move
exists where both ends are open, the cells its straight segment crosses are open, it stays on the
grid and its grade :math:`|h_v - h_u| / L` is at most ``max_grade``. Its weight is

.. math:: w_{uv} = L \\, c(g_{uv}) \\; \\tfrac12 (f_u + f_v)

with :math:`c` the walking cost of :func:`fractscape.design.routing.grade_cost` (or 1: plan length
alone) and :math:`f` = ``factor`` on preferred cells, 1 elsewhere. The edges and weights are
computed when a node is settled, in the same float64 operations as
:func:`~fractscape.design.routing.grade_cost`, so nothing of size E (the edge count, up to 16 a cell) is
ever held: the search needs 21 bytes a cell (distance, predecessor, origin, heap slot and position,
the preferred flag), where a stored CSR graph needs 12 bytes an edge (192 a cell at 16 edges).

Ties are broken by node index: the heap orders (distance, node), and a node's predecessor changes
only on a strictly smaller distance, so the result depends on nothing but the inputs.
"""

from __future__ import annotations

import numpy as np

from .._jit import helper, kernel
from .heap import sift_down as _sift_down, sift_up as _sift_up

__all__ = ["grid_dijkstra"]


@helper()
def _walk_cost(g, walk_grade, ramp_grade, ramp_a, ramp_b):
    """:func:`fractscape.design.routing.grade_cost` of one grade ``g`` ≥ 0 no steeper than ``ramp_grade``,
    in the same operations: :math:`1 + (g/w)^2` on walks, :math:`2 + a t + b t^2` on ramps."""
    if g <= walk_grade or not ramp_grade > walk_grade:
        q = min(g, walk_grade) / walk_grade
        return 1.0 + q * q
    t = (g - walk_grade) / (ramp_grade - walk_grade)
    t = min(max(t, 0.0), 1.0)
    return 2.0 + ramp_a * t + ramp_b * t * t


@kernel()
def grid_dijkstra(height, blocked, offsets, beside, lengths, max_grade, walk_grade, ramp_a, ramp_b,
                  preferred, factor, sources, limit, stop, dist, pred, origin):
    """Multi-source Dijkstra over the implicit grid graph (module docstring).

    Parameters
    ----------
    height : (rows, cols) float64, finite (blocked cells' heights are not read)
    blocked : (rows, cols) bool: no edges in or out, and no move crosses one
    offsets : (K, 2) int64 moves (d_row, d_col)
    beside : (K, 2, 2) int64, the cells each move's segment crosses (``beside[k, m]``, m < 2);
        a (0, 0) entry stands for none (the move's own start, open by then)
    lengths : (K,) float64 plan lengths :math:`L` of the moves, metres
    max_grade : float, moves steeper than this do not exist
    walk_grade : float; > 0 weighs moves by :math:`L\\,c(g)` (``max_grade`` then is the ramp
        grade and ``ramp_a``, ``ramp_b`` the ramp branch's coefficients), ≤ 0 by :math:`L`
    preferred : (rows, cols) bool, cells whose factor is ``factor`` (1 elsewhere)
    sources : (S,) int64 start nodes, distance 0 (duplicates allowed)
    limit : float, nodes farther than this are left unreached
    stop : (rows, cols) bool: the search ends when it settles the first of these cells. That cell is
        the cheapest of them (ties: the first in row-major order: with positive weights every cell of
        its cost is queued, at its final cost, before the first of them is settled, and the heap
        settles equal costs in node order); the paths to it and to every cell settled before are
        final, the distances of the others are upper bounds or ``inf``
    dist : (n,) float64 out: least cost (``inf`` where unreached)
    pred : (n,) int32 out: predecessor on a least-cost path (-9999 at sources and unreached nodes,
        as ``scipy.sparse.csgraph``)
    origin : (n,) int32 out: the source node a least-cost path starts from (-9999 unreached)

    Returns (the ``stop`` cell's node or -1 if none was reached, the number of nodes settled).
    """
    rows, cols = height.shape
    n = rows * cols
    k_moves = offsets.shape[0]
    heap = np.empty(n, np.int32)
    where = np.full(n, -1, np.int32)        # -1: never queued, -2: settled, ≥ 0: its heap slot
    for i in range(n):
        dist[i] = np.inf
        pred[i] = -9999
        origin[i] = -9999
    size = 0
    for s in sources:
        if dist[s] == 0.0:
            continue
        dist[s] = 0.0
        origin[s] = s
        heap[size] = s
        where[s] = size
        size += 1
        _sift_up(heap, where, dist, size - 1)
    settled = 0
    while size > 0:
        u = heap[0]
        size -= 1
        where[u] = -2
        settled += 1
        if size > 0:
            heap[0] = heap[size]
            where[heap[0]] = 0
            _sift_down(heap, where, dist, 0, size)
        r, c = divmod(u, cols)
        if stop[r, c]:
            return u, settled
        if blocked[r, c]:                                # a blocked source leads nowhere
            continue
        hu = height[r, c]
        fu = factor if preferred[r, c] else 1.0
        du = dist[u]
        for k in range(k_moves):
            rv = r + offsets[k, 0]
            cv = c + offsets[k, 1]
            if rv < 0 or rv >= rows or cv < 0 or cv >= cols or blocked[rv, cv]:
                continue
            crossed = False
            for m in range(2):
                rb = r + beside[k, m, 0]
                cb = c + beside[k, m, 1]
                if blocked[rb, cb]:                      # inside the grid: between u and v
                    crossed = True
            if crossed:
                continue
            v = rv * cols + cv
            if where[v] == -2:
                continue
            length = lengths[k]
            grade = abs(height[rv, cv] - hu) / length
            if grade > max_grade:
                continue
            if walk_grade > 0.0:
                w = length * _walk_cost(grade, walk_grade, max_grade, ramp_a, ramp_b)
            else:
                w = length
            if fu != 1.0 or preferred[rv, cv]:
                fv = factor if preferred[rv, cv] else 1.0
                w = w * (0.5 * (fu + fv))
            nd = du + w
            if nd > limit or not nd < dist[v]:
                continue
            dist[v] = nd
            pred[v] = u
            origin[v] = origin[u]
            if where[v] == -1:
                heap[size] = v
                where[v] = size
                size += 1
                _sift_up(heap, where, dist, size - 1)
            else:
                _sift_up(heap, where, dist, where[v])
    return -1, settled
