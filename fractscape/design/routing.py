"""Least-cost walkable paths over a terrain grid (entrances → zones).

Grids are in the site frame (:mod:`fractscape.site.frame`): 2-D float arrays indexed
(row, col), row 0 the north edge, col 0 the west edge, square cells of
``cell_size_m`` metres, values at cell centres. A grid is a graph with one node
per cell (node = ``row * cols + col``) and an edge from each cell to its
neighbours; Dijkstra's search (:mod:`fractscape.kernels.grid_paths`) finds the
least-cost paths, computing each edge when it reaches it, so no graph is stored.

* :func:`route_network` — a network of paths from entrance cells to target zones,
  16-connected, weighted by plan length × :func:`grade_cost`.
* :func:`reach_distance` — walking distance (plan metres, 8-connected) from a mask.
* :func:`rasterise_paths` — a path centreline widened to a paved width.

The grade limits are those of the 2010 ADA Standards for Accessible Design: a
walking surface runs at most 1:20 (§403.3), a ramp at most 1:12 (§405.2) with a
landing at least every 0.76 m of rise (§405.6). Cross slope (§403.3, ≤ 1:48) is
not modelled: an edge's grade is its running slope only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "WALK_GRADE", "RAMP_GRADE", "RAMP_COST", "grade_cost",
    "Route", "RouteNetwork", "route_network", "reach_distance", "rasterise_paths",
]

#: ADA 2010 Standards §403.3: running slope of a walking surface ≤ 1:20
WALK_GRADE = 0.05
#: ADA 2010 Standards §405.2: ramp running slope ≤ 1:12 (8.33 %);
#: §405.6: rise ≤ 0.76 m per run between landings
RAMP_GRADE = 1.0 / 12.0
#: cost per metre of a ramp at its steepest (``ramp_grade``), relative to flat ground (1)
RAMP_COST = 20.0

# Neighbour offsets (d_row, d_col). 8-connected: the king's moves; 16-connected adds the
# eight knight's moves, which cut the lattice's worst elongation of a straight line from
# 8.2 % (at 22.5° off an axis) to 2.7 % (at 13.3°) (Goodchild 1977), and give switchbacks
# four more headings to follow a contour with.
_KING = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))
_KNIGHT = ((-2, -1), (-2, 1), (-1, -2), (-1, 2), (1, -2), (1, 2), (2, -1), (2, 1))
_OFFSETS_8 = _KING
_OFFSETS_16 = _KING + _KNIGHT


def grade_cost(grade, walk_grade=WALK_GRADE, ramp_grade=RAMP_GRADE) -> np.ndarray:
    """Cost per plan metre of walking an edge of the given grade.

    Parameters
    ----------
    grade : array_like of float
        Running grade, rise / run (its absolute value is used: up and down cost alike).
    walk_grade : float, optional
        Steepest grade of a walk, 1:20 by default (ADA 2010 §403.3).
    ramp_grade : float, optional
        Steepest grade of a ramp, 1:12 by default (ADA 2010 §405.2); ≥ ``walk_grade``.

    Returns
    -------
    cost : ndarray of float64, the shape of ``grade``
        1 on flat ground, 2 at ``walk_grade``, ``RAMP_COST`` (20) at ``ramp_grade`` for the
        default grades, ``np.inf`` above ``ramp_grade`` (not walkable).

    Notes
    -----
    With :math:`w` = ``walk_grade``, :math:`r` = ``ramp_grade`` and :math:`g = |grade|`:

    .. math::

        c(g) = \\begin{cases}
            1 + (g / w)^2 & g \\le w \\quad\\text{(walk: 1 … 2)} \\\\
            2 + a t + b t^2, \\; t = \\frac{g - w}{r - w} & w < g \\le r \\quad\\text{(ramp)} \\\\
            \\infty & g > r
        \\end{cases}

    with :math:`a = 2 (r - w) / w` and :math:`b = \\max(18 - a, 0)`; for the ADA grades
    :math:`a = 4/3`, :math:`b = 16.67`, so :math:`c(r) = 20`. The ramp branch matches the
    walk branch in value *and* slope at :math:`w` (:math:`c'(w) = 2/w`). That makes the
    cost per metre of *rise*, :math:`c(g)/g`, least exactly at :math:`g = w` (its
    derivative :math:`(g c' - c)/g^2` is zero there and positive above): a route that
    must climb does so at the walk limit, and takes ramp grades only where there is no
    plan room for a walk — climbing at 1:12 costs 240 per metre of rise against 40 at
    1:20. A ramp branch that met the walk branch in value only (slope 0 at :math:`w`)
    would make grades just above :math:`w` the cheapest way up, the opposite of what
    the ADA ranking asks. The choice of 20 at the ramp limit (handrails, landings every
    0.76 m of rise, §405.6, and the effort of a wheelchair user at 1:12) is this
    module's; it is ``RAMP_COST``.

    References
    ----------
    .. [1] U.S. Department of Justice, *2010 ADA Standards for Accessible Design*,
           §403.3 (walking surfaces), §405.2 (ramp slope), §405.6 (ramp rise).

    Examples
    --------
    >>> grade_cost([0.0, 0.05, 1 / 12, 0.1]).tolist()
    [1.0, 2.0, 20.0, inf]
    """
    w, r = float(walk_grade), float(ramp_grade)
    if not (w > 0 and r >= w):
        raise ValueError(f"need 0 < walk_grade ≤ ramp_grade, got {w!r} and {r!r}")
    g = np.abs(np.asarray(grade, dtype=np.float64))
    walk = 1.0 + (np.minimum(g, w) / w) ** 2
    if r > w:
        a = 2.0 * (r - w) / w
        b = max(RAMP_COST - 2.0 - a, 0.0)
        t = np.clip((g - w) / (r - w), 0.0, 1.0)
        ramp = 2.0 + a * t + b * t * t
    else:
        ramp = walk
    return np.where(g > r, np.inf, np.where(g <= w, walk, ramp))


@dataclass
class Route:
    """One routed path, a polyline through cell centres.

    ``cells`` are the graph nodes from the source entrance cell to the target cell;
    consecutive cells are one king's or knight's move apart (a knight's move also
    crosses the two cells beside it, which :attr:`RouteNetwork.centreline` includes).
    """

    target: str
    cells: np.ndarray        # (n, 2) int64 (row, col), source entrance cell first
    source: int              # index into route_network's ``sources``
    length_m: float          # plan length
    cost: float              # least cost found (with the preferred-cell discount in force)
    max_grade: float         # steepest edge grade along it (rise / run)
    ramp_length_m: float     # plan length of edges steeper than walk_grade


@dataclass
class RouteNetwork:
    """The routes of :func:`route_network`, in the order of its ``targets``."""

    routes: list[Route]
    unreachable: list[str]   # targets no walkable route reaches, in ``targets`` order
    centreline: np.ndarray   # bool (rows, cols): cells the routes pass through


def route_network(height, cell_size_m, sources, targets, *, blocked=None,
                  walk_grade=WALK_GRADE, ramp_grade=RAMP_GRADE, preferred=None,
                  preferred_factor: float = 0.5) -> RouteNetwork:
    """Least-cost walkable routes from entrance cells to target zones, as a network.

    Parameters
    ----------
    height : (rows, cols) array of float
        Terrain height in metres at cell centres, indexed (row, col), row 0 north.
        Must be finite except on ``blocked`` cells.
    cell_size_m : float
        Cell edge in metres.
    sources : list of (int, int)
        Entrance cells (row, col); every route starts at the one it reaches most cheaply.
        A source may not be blocked.
    targets : dict of str → (rows, cols) bool array
        Target masks (e.g. a zone); each gets one route to its cheapest cell.
    blocked : (rows, cols) bool array, optional
        Cells no route may enter or cut across (buildings, water).
    walk_grade, ramp_grade : float, optional
        Grade limits of :func:`grade_cost`; edges steeper than ``ramp_grade`` are dropped.
    preferred : (rows, cols) bool array, optional
        Cells of paths already built; walking them costs ``preferred_factor`` × as much.
    preferred_factor : float, optional
        Cost factor on preferred cells, > 0 (0.5: a route takes a detour of up to twice
        the length to follow an existing path).

    Returns
    -------
    RouteNetwork
        ``routes`` in the order of ``targets`` (unreachable ones left out and listed in
        ``unreachable``), and the ``centreline`` mask of every cell they cross.

    Notes
    -----
    The graph is 16-connected: each cell links to its 8 neighbours and its 8 knight's
    moves (Goodchild 1977). An edge between cells :math:`i` and :math:`j` of heights
    :math:`h_i, h_j` at plan distance :math:`L_{ij} = \\Delta \\sqrt{d_r^2 + d_c^2}`
    (:math:`\\Delta` = ``cell_size_m``) has grade :math:`g_{ij} = |h_j - h_i| / L_{ij}`
    and weight

    .. math:: w_{ij} = L_{ij} \\; c(g_{ij}) \\; \\tfrac{1}{2}(f_i + f_j)

    with :math:`c` from :func:`grade_cost` and :math:`f` = ``preferred_factor`` on
    preferred cells, 1 elsewhere; edges with :math:`c = \\infty` are absent. Blocked
    cells have no edges, and no edge cuts across one: a diagonal move needs both cells
    beside it open, a knight's move both cells its segment crosses (so a wall one cell
    thick is a wall). One multi-source Dijkstra run (Dijkstra 1959;
    :func:`fractscape.kernels.grid_paths.grid_dijkstra`, edges computed as it reaches
    them) from all sources gives each cell its least cost and predecessor; a target's
    route ends at its cheapest cell (ties: the first in row-major order) and follows
    the predecessors back. Among equally cheap routes the search keeps the first
    predecessor it finds, settling equal costs in node order.

    Targets are routed one after another in the dict's order, and after each route its
    centreline cells become preferred, so later routes branch off earlier ones: the
    result is a network, not a bundle of parallel paths. It depends on the order: put
    the most important target (the front door) first. The result is deterministic.
    Each target costs one Dijkstra run, O(m log m) in the m cells cheaper to reach than
    the target's cheapest cell, where it ends (m is the whole grid for an unreachable
    target). Memory: 21 bytes a cell, no stored edges.

    References
    ----------
    .. [1] E. W. Dijkstra, "A note on two problems in connexion with graphs",
           Numerische Mathematik 1 (1959) 269–271.
    .. [2] M. F. Goodchild, "An evaluation of lattice solutions to the problem of
           corridor location", Environment and Planning A 9 (1977) 727–738.
    .. [3] U.S. Department of Justice, *2010 ADA Standards for Accessible Design*,
           §403.3, §405.2, §405.6.

    Examples
    --------
    >>> height = np.zeros((5, 9))
    >>> door = np.zeros((5, 9), bool); door[2, 8] = True
    >>> net = route_network(height, 1.0, [(2, 0)], {"door": door})
    >>> net.routes[0].length_m, int(net.centreline.sum())
    (8.0, 9)
    """
    height, cell, blocked = _check_grid(height, cell_size_m, blocked)
    rows, cols = height.shape
    if not (float(preferred_factor) > 0):
        raise ValueError(f"preferred_factor must be > 0, got {preferred_factor!r}")
    grade_cost(0.0, walk_grade, ramp_grade)             # validates the grades
    nodes = _source_nodes(sources, blocked)
    masks = {}
    for name, mask in targets.items():
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != height.shape:
            raise ValueError(f"target {name!r} has shape {mask.shape}, the grid {height.shape}")
        masks[name] = mask & ~blocked
    pref = (np.zeros(height.shape, bool) if preferred is None
            else np.asarray(preferred, dtype=bool).copy())
    if pref.shape != height.shape:
        raise ValueError(f"preferred has shape {pref.shape}, the grid {height.shape}")

    flat_h = height.ravel()
    routes, unreachable = [], []
    centreline = np.zeros(height.shape, bool)
    for name, target in masks.items():
        dist, pred, src, end = _search(height, cell, blocked, _OFFSETS_16, ramp_grade, walk_grade, nodes,
                                       preferred=pref, factor=preferred_factor, stop=target)
        if end < 0:
            unreachable.append(name)
            continue
        chain = [end]
        while pred[chain[-1]] >= 0:
            chain.append(int(pred[chain[-1]]))
        chain = np.array(chain[::-1], dtype=np.int64)
        rc = np.stack(np.divmod(chain, cols), axis=1).astype(np.int64)
        step = np.diff(rc, axis=0)
        seg = np.hypot(step[:, 0], step[:, 1]) * cell
        seg_grade = np.abs(np.diff(flat_h[chain])) / seg if len(seg) else np.zeros(0)
        routes.append(Route(
            target=name, cells=rc, source=int(np.flatnonzero(nodes == src[end])[0]),
            length_m=float(seg.sum()), cost=float(dist[end]),
            max_grade=float(seg_grade.max(initial=0.0)),
            ramp_length_m=float(seg[seg_grade > walk_grade].sum())))
        crossed = _crossed_cells(rc, height.shape)
        centreline |= crossed
        pref |= crossed
    return RouteNetwork(routes=routes, unreachable=unreachable, centreline=centreline)


def reach_distance(height, cell_size_m, from_mask, *, blocked=None, max_grade=RAMP_GRADE,
                   limit_m: float = np.inf) -> np.ndarray:
    """Walking distance in plan metres from the nearest cell of a mask to every cell.

    Parameters
    ----------
    height : (rows, cols) array of float
        Terrain height in metres, indexed (row, col); finite except on ``blocked`` cells.
    cell_size_m : float
        Cell edge in metres.
    from_mask : (rows, cols) bool array
        Start cells (distance 0). A blocked start cell keeps distance 0 but leads nowhere:
        to measure from a building, pass its door cells or the ring of cells around it.
    blocked : (rows, cols) bool array, optional
        Cells with no edges (and no diagonal cut across them), as in :func:`route_network`.
    max_grade : float, optional
        Edges steeper than this (rise / run) are not walkable; 1:12 by default.
    limit_m : float, optional
        Distances beyond this are not searched and come back as ``np.inf``.

    Returns
    -------
    distance : (rows, cols) float64
        Plan metres along the shortest walkable 8-connected path; ``np.inf`` where no
        such path exists or it is longer than ``limit_m``.

    Notes
    -----
    Edges join each cell to its 8 neighbours, weight :math:`L = \\Delta` or
    :math:`\\Delta\\sqrt2`, kept where :math:`|h_j - h_i| / L \\le` ``max_grade``.
    On open flat ground the result is the octile distance
    :math:`\\Delta(\\max(|d_r|, |d_c|) + (\\sqrt2 - 1)\\min(|d_r|, |d_c|))`, at most
    8.24 % above the straight line (at 22.5° off an axis), never below it. Dijkstra
    (1959) with ``limit`` stops at ``limit_m``, so a small radius is fast.

    Examples
    --------
    >>> start = np.zeros((3, 4), bool); start[0, 0] = True
    >>> reach_distance(np.zeros((3, 4)), 1.0, start, limit_m=2.5)[0].tolist()
    [0.0, 1.0, 2.0, inf]
    """
    height, cell, blocked = _check_grid(height, cell_size_m, blocked)
    if not max_grade > 0:          # NaN too: it would keep every edge
        raise ValueError(f"max_grade must be > 0, got {max_grade!r}")
    from_mask = np.asarray(from_mask, dtype=bool)
    if from_mask.shape != height.shape:
        raise ValueError(f"from_mask has shape {from_mask.shape}, the grid {height.shape}")
    start = np.flatnonzero(from_mask)
    if start.size == 0:
        return np.full(height.shape, np.inf)
    dist = _search(height, cell, blocked, _OFFSETS_8, max_grade, None, start, limit=float(limit_m))[0]
    return dist.reshape(height.shape)


def rasterise_paths(centreline, cell_size_m: float, width_m: float) -> np.ndarray:
    """Cells of a path of ``width_m`` laid along a centreline.

    Parameters
    ----------
    centreline : (rows, cols) bool array
        Path centre cells (e.g. :attr:`RouteNetwork.centreline`).
    cell_size_m : float
        Cell edge in metres.
    width_m : float
        Paved width in metres, ≥ 0.

    Returns
    -------
    path : (rows, cols) bool
        Cells whose centre lies within ``width_m / 2`` (inclusive) of a centreline cell's
        centre, by the exact Euclidean distance transform
        (``scipy.ndimage.distance_transform_edt``); the centreline itself always.

    Notes
    -----
    A band across a straight centreline is an odd number of cells, :math:`2\\lfloor
    w / 2\\Delta\\rfloor + 1`; being inclusive, it is never narrower than ``width_m``
    (2 m on 0.5 m cells gives 5 cells, 2.5 m).

    Examples
    --------
    >>> line = np.zeros((7, 3), bool); line[3] = True
    >>> rasterise_paths(line, 0.5, 2.0)[:, 1].astype(int).tolist()
    [0, 1, 1, 1, 1, 1, 0]
    """
    from scipy import ndimage

    centreline = np.asarray(centreline, dtype=bool)
    if centreline.ndim != 2:
        raise ValueError(f"centreline must be a 2-D array, got shape {centreline.shape}")
    cell = float(cell_size_m)
    if not (cell > 0 and float(width_m) >= 0):
        raise ValueError(f"need cell_size_m > 0 and width_m ≥ 0, "
                         f"got {cell_size_m!r}, {width_m!r}")
    if not centreline.any():
        return centreline.copy()
    dist = ndimage.distance_transform_edt(~centreline, sampling=cell)
    # a relative tolerance so that a half-width landing on a cell centre counts (2 m / 0.5 m)
    return (dist <= 0.5 * float(width_m) * (1 + 1e-9)) | centreline


# --- private -----------------------------------------------------------------------------

def _check_grid(height, cell_size_m, blocked):
    """Validated (height with blocked cells zeroed, cell size, blocked mask)."""
    height = np.array(height, dtype=np.float64)          # a copy: blocked cells are zeroed
    if height.ndim != 2 or height.size == 0:
        raise ValueError(f"height must be a non-empty 2-D array, got shape {height.shape}")
    cell = float(cell_size_m)
    if not (cell > 0 and math.isfinite(cell)):
        raise ValueError(f"cell_size_m must be a positive number, got {cell_size_m!r}")
    blocked = (np.zeros(height.shape, bool) if blocked is None
               else np.asarray(blocked, dtype=bool))
    if blocked.shape != height.shape:
        raise ValueError(f"blocked has shape {blocked.shape}, the grid {height.shape}")
    if not np.isfinite(height[~blocked]).all():
        raise ValueError("height must be finite on every cell that is not blocked")
    height[blocked] = 0.0
    return height, cell, blocked


def _source_nodes(sources, blocked) -> np.ndarray:
    """Flat node indices (int64) of the source cells (duplicates kept, so indices match)."""
    rows, cols = blocked.shape
    rc = np.asarray(sources, dtype=np.int64).reshape(-1, 2)
    if rc.shape[0] == 0:
        raise ValueError("need at least one source cell")
    outside = np.flatnonzero((rc[:, 0] < 0) | (rc[:, 0] >= rows) | (rc[:, 1] < 0) | (rc[:, 1] >= cols))
    if outside.size:
        i = int(outside[0])
        raise ValueError(f"source {i} ({rc[i, 0]}, {rc[i, 1]}) lies outside the {rows} × {cols} grid")
    on_blocked = np.flatnonzero(blocked[rc[:, 0], rc[:, 1]])
    if on_blocked.size:
        i = int(on_blocked[0])
        raise ValueError(f"source {i} ({rc[i, 0]}, {rc[i, 1]}) lies on a blocked cell")
    return rc[:, 0] * cols + rc[:, 1]


def _beside(dr, dc):
    """Offsets of the cells a move's straight segment crosses between its two ends.

    A diagonal move passes the corner of both orthogonal neighbours; a knight's move
    (2, 1) passes through (1, 0) and (1, 1) (it crosses row 1 at the column boundary).
    """
    sr, sc = int(np.sign(dr)), int(np.sign(dc))
    if abs(dr) == 1 and abs(dc) == 1:
        return ((dr, 0), (0, dc))
    if abs(dr) == 2:
        return ((sr, 0), (sr, dc))
    if abs(dc) == 2:
        return ((0, sc), (dr, sc))
    return ()


def _search(height, cell, blocked, offsets, max_grade, walk_grade, sources, *, preferred=None,
            factor: float = 1.0, limit: float = np.inf, stop=None):
    """(dist, pred, origin, end), flat over the grid's nodes, of the least-cost paths from ``sources``
    over the moves ``offsets`` no steeper than ``max_grade``, weighted by the plan length times
    :func:`grade_cost` (``walk_grade`` given) or by the plan length alone, and times
    :math:`\\tfrac12(f_u + f_v)` with :math:`f` = ``factor`` on ``preferred`` cells: the kernel
    :func:`fractscape.kernels.grid_paths.grid_dijkstra`, which computes each edge when it needs it
    and stores none. With ``stop`` (a bool grid) the search ends at the cheapest ``stop`` cell, the
    node ``end`` (-1: none reachable), and only the paths to it and to cells as cheap are final."""
    from ..kernels.grid_paths import grid_dijkstra

    rows, cols = height.shape
    n = rows * cols
    if n >= 2 ** 31:                               # predecessors are int32, as scipy's
        raise ValueError(f"a {rows} × {cols} grid has too many cells for int32 node indices")
    moves = np.array(offsets, dtype=np.int64)
    beside = np.zeros((len(offsets), 2, 2), dtype=np.int64)
    for k, (dr, dc) in enumerate(offsets):
        for m, b in enumerate(_beside(dr, dc)):
            beside[k, m] = b
    lengths = np.array([math.hypot(dr, dc) * cell for dr, dc in offsets])
    if walk_grade is None:
        walk, ramp_a, ramp_b = -1.0, 0.0, 0.0
    else:
        walk, ramp = float(walk_grade), float(max_grade)
        ramp_a = 2.0 * (ramp - walk) / walk if ramp > walk else 0.0     # grade_cost's a and b
        ramp_b = max(RAMP_COST - 2.0 - ramp_a, 0.0)
    preferred = np.zeros((rows, cols), bool) if preferred is None else preferred
    stop = np.zeros((rows, cols), bool) if stop is None else stop
    dist = np.empty(n)
    pred = np.empty(n, np.int32)
    origin = np.empty(n, np.int32)
    end, _ = grid_dijkstra(height, blocked, moves, beside, lengths, float(max_grade), walk, ramp_a, ramp_b,
                           np.ascontiguousarray(preferred, dtype=bool), float(factor),
                           np.asarray(sources, dtype=np.int64), float(limit),
                           np.ascontiguousarray(stop, dtype=bool), dist, pred, origin)
    return dist, pred, origin, int(end)


def _crossed_cells(rc, shape):
    """Bool mask of the cells a route's polyline passes through: its cells, and for each
    knight's move the two cells beside it (so the centreline is 8-connected)."""
    mask = np.zeros(shape, bool)
    mask[rc[:, 0], rc[:, 1]] = True
    if len(rc) > 1:
        step = np.diff(rc, axis=0)
        knight = np.abs(step).sum(axis=1) == 3
        for i in np.flatnonzero(knight):
            for br, bc in _beside(int(step[i, 0]), int(step[i, 1])):
                mask[rc[i, 0] + br, rc[i, 1] + bc] = True
    return mask
