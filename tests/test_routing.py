"""Walkable path routing (fractscape.design.routing): costs, routes, reach, rasterising."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest

from fractscape.design.routing import (RAMP_GRADE, WALK_GRADE, grade_cost, rasterise_paths,
                                reach_distance, route_network)

OCTILE_MAX_ERROR = 1 / math.cos(math.pi / 8) - 1      # 8.24 %, at 22.5° off an axis
KNIGHT_MAX_ERROR = 1 / math.cos(math.atan(0.5) / 2) - 1   # 2.75 %, at 13.3° off an axis


def _crossed_beside(r, c, dr, dc):
    """The cells a move from (r, c) by (dr, dc) crosses besides its ends: a diagonal's two corners,
    a knight's move's two cells; none for a straight step."""
    if abs(dr) == 1 and abs(dc) == 1:
        return [(r + dr, c), (r, c + dc)]
    if abs(dr) == 2:
        return [(r + dr // 2, c), (r + dr // 2, c + dc)]
    if abs(dc) == 2:
        return [(r, c + dc // 2), (r + dr, c + dc // 2)]
    return []


def _mask(shape, *cells):
    m = np.zeros(shape, bool)
    for r, c in cells:
        m[r, c] = True
    return m


def _hill(rows=41, cols=61, peak_m=10.0, sigma_m=5.0, cell=1.0):
    r, c = np.mgrid[0:rows, 0:cols] * cell
    return peak_m * np.exp(-((r - 20 * cell) ** 2 + (c - 30 * cell) ** 2) / (2 * sigma_m ** 2))


# --- a slow, obviously right twin: Dijkstra with a heap, one cell at a time ------------------

def _naive_cost(height, cell, source, target, blocked, offsets, max_grade, weight):
    rows, cols = height.shape

    def open_(r, c):
        return 0 <= r < rows and 0 <= c < cols and not blocked[r, c]

    dist = {source: 0.0}
    heap = [(0.0, source)]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if (r, c) == target:
            return d
        if d > dist[(r, c)]:
            continue
        for dr, dc in offsets:
            r2, c2 = r + dr, c + dc
            if not open_(r2, c2):
                continue
            if not all(open_(*b) for b in _crossed_beside(r, c, dr, dc)):
                continue
            length = cell * math.hypot(dr, dc)
            grade = abs(height[r2, c2] - height[r, c]) / length
            if grade > max_grade:
                continue
            nd = d + weight(length, grade, (r, c), (r2, c2))
            if nd < dist.get((r2, c2), math.inf):
                dist[(r2, c2)] = nd
                heapq.heappush(heap, (nd, (r2, c2)))
    return math.inf


KING = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]
KNIGHT = [(dr, dc) for dr in (-2, -1, 1, 2) for dc in (-2, -1, 1, 2) if abs(dr) != abs(dc)]


# --- grade_cost ------------------------------------------------------------------------------

def test_grade_cost_anchors_and_continuity():
    w, r = WALK_GRADE, RAMP_GRADE
    assert grade_cost(0.0) == 1.0
    assert grade_cost(w) == pytest.approx(2.0)
    assert grade_cost(r) == pytest.approx(20.0)
    eps = 1e-9
    assert grade_cost(w + eps) == pytest.approx(grade_cost(w - eps), abs=1e-6)
    # same slope on both sides of walk_grade (C¹): c'(w) = 2 / w
    h = 1e-6
    left = (grade_cost(w) - grade_cost(w - h)) / h
    right = (grade_cost(w + h) - grade_cost(w)) / h
    assert left == pytest.approx(2 / w, rel=1e-3) and right == pytest.approx(2 / w, rel=1e-3)
    assert grade_cost(-0.03) == grade_cost(0.03)      # down costs as up


def test_grade_cost_monotone_and_unwalkable_above_ramp():
    g = np.linspace(0, RAMP_GRADE, 2001)
    c = grade_cost(g)
    assert np.all(np.diff(c) > 0)
    assert np.isfinite(c).all()
    above = grade_cost(np.array([RAMP_GRADE * 1.0001, 0.2, 1.0, np.inf]))
    assert np.isinf(above).all()


def test_grade_cost_per_metre_of_rise_is_least_at_walk_grade():
    # a route that must climb does it at the walk limit, not on a ramp
    g = np.linspace(0.005, RAMP_GRADE, 4000)
    per_rise = grade_cost(g) / g
    assert g[np.argmin(per_rise)] == pytest.approx(WALK_GRADE, abs=1e-4)


def test_grade_cost_custom_grades_and_bad_grades():
    assert grade_cost(0.1, walk_grade=0.1, ramp_grade=0.2) == pytest.approx(2.0)
    assert grade_cost(0.2, walk_grade=0.1, ramp_grade=0.2) == pytest.approx(20.0)
    assert np.isinf(grade_cost(0.06, walk_grade=0.05, ramp_grade=0.05))
    with pytest.raises(ValueError, match="walk_grade ≤ ramp_grade"):
        grade_cost(0.0, walk_grade=0.1, ramp_grade=0.05)


# --- route_network ---------------------------------------------------------------------------

@pytest.mark.parametrize("end", [(10, 50), (2, 40), (40, 31), (25, 43)])
def test_straight_route_on_flat_ground(end):
    shape, cell = (41, 61), 0.5
    start = (10, 2)
    net = route_network(np.zeros(shape), cell, [start], {"t": _mask(shape, end)})
    (route,) = net.routes
    straight = cell * math.dist(start, end)
    assert straight <= route.length_m <= straight * (1 + KNIGHT_MAX_ERROR) + 1e-9
    assert route.cost == pytest.approx(route.length_m)    # flat: cost 1 per metre
    assert route.max_grade == 0.0 and route.ramp_length_m == 0.0
    assert tuple(route.cells[0]) == start and tuple(route.cells[-1]) == end
    assert route.cells.dtype == np.int64 and route.cells.shape[1] == 2
    assert route.source == 0 and net.unreachable == []
    assert net.centreline[tuple(np.array(route.cells).T)].all()


def test_route_goes_around_a_steep_hill():
    h = _hill()
    gy, gx = np.gradient(h, 1.0)
    steep = np.hypot(gx, gy) > RAMP_GRADE
    start, end = (20, 5), (20, 55)
    assert steep[20, 5:56].any()                     # the straight line crosses it
    net = route_network(h, 1.0, [start], {"t": _mask(h.shape, end)})
    (route,) = net.routes
    assert not steep[route.cells[:, 0], route.cells[:, 1]].any()
    assert not (net.centreline & steep).any()
    assert route.max_grade <= RAMP_GRADE
    assert route.length_m > 1.1 * math.dist(start, end)


def test_climb_uses_walk_grades_where_there_is_room_and_ramps_where_not():
    # a plane rising 7 % to the south: too steep to walk straight up, but a diagonal
    # traverse runs at 7 % · cos 45° = 4.95 %
    rows, cols = 30, 40
    h = np.repeat(0.07 * np.arange(rows, dtype=float)[:, None], cols, axis=1)
    top = _mask(h.shape, (rows - 1, 20))
    wide = route_network(h, 1.0, [(0, 20)], {"t": top}).routes[0]
    assert wide.max_grade <= WALK_GRADE and wide.ramp_length_m == 0.0
    # in a corridor one cell wide the only way up is a ramp
    corridor = np.ones(h.shape, bool)
    corridor[:, 20] = False
    narrow = route_network(h, 1.0, [(0, 20)], {"t": top}, blocked=corridor).routes[0]
    assert narrow.max_grade == pytest.approx(0.07)
    assert narrow.ramp_length_m == pytest.approx(rows - 1)
    # and a corridor steeper than 1:12 is no way at all
    net = route_network(h * 1.25, 1.0, [(0, 20)], {"t": top}, blocked=corridor)
    assert net.routes == [] and net.unreachable == ["t"]


def test_blocked_cells_are_never_on_a_route():
    shape = (30, 30)
    blocked = np.zeros(shape, bool)
    blocked[5:25, 14:16] = True                      # a building between source and target
    blocked[8:12, 3:6] = True
    net = route_network(np.zeros(shape), 1.0, [(15, 2)], {"t": _mask(shape, (15, 28))},
                        blocked=blocked)
    (route,) = net.routes
    assert not blocked[route.cells[:, 0], route.cells[:, 1]].any()
    assert not (net.centreline & blocked).any()
    assert route.length_m > 26.0                     # went round the building


def test_walled_target_is_unreachable_and_thin_walls_hold():
    shape = (30, 30)
    blocked = np.zeros(shape, bool)
    blocked[10, 10:21] = blocked[20, 10:21] = True   # a ring one cell thick: no knight's
    blocked[10:21, 10] = blocked[10:21, 20] = True   # move jumps it, no diagonal cuts it
    # a diagonal wall with only corner contacts, around the corner (0, 0)
    for i in range(6):
        blocked[5 - i, i] = True
    targets = {"inside": _mask(shape, (15, 15)), "open": _mask(shape, (25, 25)),
               "corner": _mask(shape, (0, 0)), "on_wall": _mask(shape, (10, 15))}
    net = route_network(np.zeros(shape), 1.0, [(28, 2)], targets, blocked=blocked)
    assert net.unreachable == ["inside", "corner", "on_wall"]
    assert [r.target for r in net.routes] == ["open"]


def test_second_target_reuses_the_first_route():
    shape = (40, 60)
    h = np.zeros(shape)
    first = _mask(shape, (20, 55))
    second = _mask(shape, (26, 50))                  # beside the far end of the first route
    net = route_network(h, 1.0, [(20, 2)], {"first": first, "second": second})
    a, b = net.routes
    on_a = {tuple(x) for x in a.cells}
    shared = sum(tuple(x) in on_a for x in b.cells)
    assert shared > 30                               # the second follows the first most of the way
    assert net.centreline.sum() < len(a.cells) + len(b.cells) - 30
    # the discount is what does it: at factor 1 the routes part at once
    alone = route_network(h, 1.0, [(20, 2)], {"first": first, "second": second},
                          preferred_factor=1.0)
    assert alone.centreline.sum() > net.centreline.sum()
    assert b.cost < alone.routes[1].cost


def test_preferred_cells_attract_and_nearest_source_wins():
    shape = (30, 40)
    h = np.zeros(shape)
    path = np.zeros(shape, bool)
    path[25, 2:38] = True                            # an existing path along the south
    target = _mask(shape, (25, 37))
    net = route_network(h, 1.0, [(5, 2), (25, 2)], {"t": target}, preferred=path)
    (route,) = net.routes
    assert route.source == 1
    assert route.cost == pytest.approx(0.5 * 35)
    far = route_network(h, 1.0, [(5, 2)], {"t": target}, preferred=path).routes[0]
    straight = math.dist((5, 2), (25, 37))
    assert far.cost < straight                      # the discounted path beats the bee line


def test_costs_match_a_naive_dijkstra():
    rng = np.random.default_rng(7)
    shape = (14, 16)
    h = np.cumsum(rng.normal(0, 0.04, shape), axis=1)
    blocked = rng.random(shape) < 0.15
    preferred = rng.random(shape) < 0.2
    start = (1, 1)
    blocked[start] = False
    f = np.where(preferred, 0.5, 1.0)

    def weight(length, grade, a, b):
        return length * float(grade_cost(grade)) * 0.5 * (f[a] + f[b])

    checked = 0
    for end in [(12, 14), (7, 9), (13, 2), (0, 15), (9, 12)]:
        blocked[end] = False
        net = route_network(h, 0.7, [start], {"t": _mask(shape, end)}, blocked=blocked,
                            preferred=preferred)
        want = _naive_cost(h, 0.7, start, end, blocked, KING + KNIGHT, RAMP_GRADE, weight)
        if math.isinf(want):
            assert net.unreachable == ["t"]
        else:
            assert net.routes[0].cost == pytest.approx(want, rel=1e-12)
            checked += 1
    assert checked >= 3


def test_route_network_rejects_bad_input():
    shape = (5, 5)
    blocked = _mask(shape, (0, 0))
    t = {"t": _mask(shape, (4, 4))}
    with pytest.raises(ValueError, match="blocked cell"):
        route_network(np.zeros(shape), 1.0, [(0, 0)], t, blocked=blocked)
    with pytest.raises(ValueError, match="outside"):
        route_network(np.zeros(shape), 1.0, [(5, 0)], t)
    with pytest.raises(ValueError, match="target 'x' has shape"):
        route_network(np.zeros(shape), 1.0, [(1, 1)], {"x": np.zeros((4, 5), bool)})
    with pytest.raises(ValueError, match="finite"):
        route_network(np.full(shape, np.nan), 1.0, [(1, 1)], t)
    with pytest.raises(ValueError, match="preferred_factor"):
        route_network(np.zeros(shape), 1.0, [(1, 1)], t, preferred_factor=0.0)


def test_route_network_is_deterministic():
    rng = np.random.default_rng(3)
    h = np.cumsum(np.cumsum(rng.normal(0, 0.02, (60, 60)), axis=0), axis=1)
    blocked = np.zeros(h.shape, bool)
    blocked[20:30, 20:35] = True
    targets = {f"z{i}": _mask(h.shape, rc) for i, rc in enumerate([(55, 55), (5, 50), (50, 5)])}
    a = route_network(h, 0.5, [(2, 2), (30, 1)], targets, blocked=blocked)
    b = route_network(h, 0.5, [(2, 2), (30, 1)], targets, blocked=blocked)
    assert np.array_equal(a.centreline, b.centreline)
    assert a.unreachable == b.unreachable
    assert len(a.routes) == len(b.routes) > 0
    for ra, rb in zip(a.routes, b.routes):
        assert np.array_equal(ra.cells, rb.cells)
        assert (ra.cost, ra.length_m, ra.source) == (rb.cost, rb.length_m, rb.source)


# --- reach_distance --------------------------------------------------------------------------

def test_reach_distance_on_flat_ground_is_the_octile_metric():
    shape, cell = (31, 41), 0.5
    d = reach_distance(np.zeros(shape), cell, _mask(shape, (15, 20)))
    r, c = np.mgrid[0:shape[0], 0:shape[1]]
    dr, dc = np.abs(r - 15), np.abs(c - 20)
    euclid = cell * np.hypot(dr, dc)
    octile = cell * (np.maximum(dr, dc) + (math.sqrt(2) - 1) * np.minimum(dr, dc))
    np.testing.assert_allclose(d, octile, rtol=1e-12)
    far = euclid > 0
    ratio = d[far] / euclid[far]
    assert ratio.min() >= 1 - 1e-12 and ratio.max() <= 1 + OCTILE_MAX_ERROR + 1e-9


def test_reach_distance_limit_wall_and_steep_edges():
    shape = (20, 20)
    blocked = np.zeros(shape, bool)
    blocked[:, 10] = True                            # a wall from north to south
    d = reach_distance(np.zeros(shape), 1.0, _mask(shape, (10, 2)), blocked=blocked,
                       limit_m=5.0)
    assert np.isinf(d[:, 11:]).all() and np.isinf(d[blocked]).all()
    assert d[10, 7] == 5.0 and np.isinf(d[10, 8])   # beyond the limit
    assert np.isfinite(d).sum() > 20
    # a 1 m step across the grid: not walkable at 1:12, walkable at grade 1
    h = np.zeros(shape)
    h[:, 10:] = 1.0
    start = _mask(shape, (10, 2))
    assert np.isinf(reach_distance(h, 1.0, start)[:, 10:]).all()
    assert reach_distance(h, 1.0, start, max_grade=1.0)[10, 12] == pytest.approx(10.0)
    assert np.isinf(reach_distance(h, 1.0, np.zeros(shape, bool))).all()


def test_reach_distance_agrees_with_naive_dijkstra():
    rng = np.random.default_rng(11)
    shape = (12, 13)
    h = rng.normal(0, 0.05, shape)
    blocked = rng.random(shape) < 0.2
    blocked[0, 0] = False
    d = reach_distance(h, 1.0, _mask(shape, (0, 0)), blocked=blocked, max_grade=0.1)
    for end in [(11, 12), (5, 6), (0, 12), (11, 0), (3, 9)]:
        want = _naive_cost(h, 1.0, (0, 0), end, blocked, KING, 0.1, lambda L, g, a, b: L)
        assert d[end] == pytest.approx(want, rel=1e-12) or (np.isinf(want) and np.isinf(d[end]))


# --- the grid graph ----------------------------------------------------------------------------

def _naive_graph(height, cell, blocked, offsets, max_grade, walk_grade):
    """Edges (u, v, weight) cell by cell, each cell's moves in the order of their node step."""
    rows, cols = height.shape

    def open_(r, c):
        return 0 <= r < rows and 0 <= c < cols and not blocked[r, c]

    edges = []
    for r in range(rows):
        for c in range(cols):
            for dr, dc in sorted(offsets, key=lambda o: o[0] * cols + o[1]):
                if not (open_(r, c) and open_(r + dr, c + dc)):
                    continue
                if not all(open_(*b) for b in _crossed_beside(r, c, dr, dc)):
                    continue
                length = math.hypot(dr, dc) * cell
                grade = abs(float(height[r + dr, c + dc]) - float(height[r, c])) / length
                if grade > max_grade:
                    continue
                w = length if walk_grade is None else length * float(grade_cost(grade, walk_grade, max_grade))
                edges.append((r * cols + c, (r + dr) * cols + c + dc, w))
    return edges


def _scipy_search(height, cell, blocked, offsets, max_grade, walk_grade, sources, preferred, factor, limit):
    """scipy's multi-source Dijkstra on the graph listed by :func:`_naive_graph`, the weights times
    ½(f_u + f_v): the reference the implicit search must agree with."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    f = np.where(preferred.ravel(), factor, 1.0)
    u, v, w = (np.array(x) for x in zip(*_naive_graph(height, cell, blocked, offsets, max_grade, walk_grade)))
    graph = csr_matrix((w * 0.5 * (f[u] + f[v]), (u, v)), shape=(height.size, height.size))
    return dijkstra(graph, indices=sources, min_only=True, limit=limit)


@pytest.mark.parametrize("offsets, max_grade, walk_grade", [
    (KING, 0.1, None), (KING + KNIGHT, RAMP_GRADE, WALK_GRADE), (KING + KNIGHT, WALK_GRADE, WALK_GRADE)])
@pytest.mark.parametrize("limit", [np.inf, 4.0])
def test_implicit_search_agrees_with_scipy_dijkstra_on_the_listed_graph(offsets, max_grade, walk_grade, limit):
    """The edges are never stored: each settled cell's moves are computed on the spot. Distances
    equal scipy's on the explicit graph, every predecessor is a least-cost one, and every cell
    names the source its path starts from."""
    from fractscape.design import routing

    rng = np.random.default_rng(5)
    shape, cell = (13, 17), 0.5
    height, _, blocked = routing._check_grid(rng.normal(0, 0.03, shape), cell, rng.random(shape) < 0.15)
    preferred = rng.random(shape) < 0.25
    sources = np.flatnonzero(~blocked.ravel())[[0, 40, 40, 150]]       # a duplicate too
    dist, pred, origin, _ = routing._search(height, cell, blocked, offsets, max_grade, walk_grade, sources,
                                         preferred=preferred, factor=0.5, limit=limit)
    want = _scipy_search(height, cell, blocked, offsets, max_grade, walk_grade, sources, preferred, 0.5, limit)
    assert np.array_equal(np.isinf(dist), np.isinf(want)) and 0 < np.isfinite(dist).sum() < dist.size
    assert np.allclose(dist[np.isfinite(dist)], want[np.isfinite(want)], rtol=1e-12, atol=0)
    f = np.where(preferred.ravel(), 0.5, 1.0)
    edges = {(a, b): w for a, b, w in _naive_graph(height, cell, blocked, offsets, max_grade, walk_grade)}
    for v in np.flatnonzero(np.isfinite(dist)):
        if v in sources:
            assert dist[v] == 0 and pred[v] == -9999 and origin[v] == v
            continue
        u = int(pred[v])
        assert dist[v] == pytest.approx(dist[u] + edges[u, v] * 0.5 * (f[u] + f[v]), rel=1e-12)
        assert origin[v] == origin[u]
    assert (pred[np.isinf(dist)] == -9999).all() and (origin[np.isinf(dist)] == -9999).all()


def test_ties_go_to_the_smaller_node():
    """Equal distances are settled in node order and a predecessor changes only on a strictly
    smaller distance, so among equally cheap routes the one through smaller nodes wins."""
    from fractscape.design import routing

    rook = [(-1, 0), (0, -1), (0, 1), (1, 0)]
    height, _, blocked = routing._check_grid(np.zeros((4, 4)), 1.0, None)
    dist, pred, _, _ = routing._search(height, 1.0, blocked, rook, 1.0, None, [0])
    # (1, 1) costs 2 from (0, 1) [node 1] and from (1, 0) [node 4]: node 1 is settled first
    assert dist[5] == 2 and pred[5] == 1
    assert pred[15] == 11 and pred[11] == 7 and pred[7] == 3      # along the east edge, then south
    again = routing._search(height, 1.0, blocked, rook, 1.0, None, [0])
    assert np.array_equal(pred, again[1]) and np.array_equal(dist, again[0])


@pytest.mark.parametrize("seed, relief", [(1, 0.0), (2, 0.0), (3, 0.02), (4, 0.05)])
def test_a_search_stopped_at_the_first_target_cell_finds_the_cheapest_one(seed, relief):
    """A route's search ends when it settles a target cell: that cell is the target's cheapest (the
    first in row-major order among equal costs: flat ground makes many), and its path is the one the
    whole search gives."""
    from fractscape.design import routing

    rng = np.random.default_rng(seed)
    shape = (15, 18)
    height, _, blocked = routing._check_grid(rng.normal(0, relief, shape), 1.0, rng.random(shape) < 0.1)
    target = (rng.random(shape) < 0.04) & ~blocked
    sources = np.flatnonzero(~blocked.ravel())[[3, 100]]
    args = (height, 1.0, blocked, routing._OFFSETS_16, RAMP_GRADE, WALK_GRADE, sources)
    dist, pred, _, _ = routing._search(*args)
    _, pred_stopped, _, end = routing._search(*args, stop=target)
    cand = np.where(target.ravel(), dist, np.inf)
    assert np.isfinite(cand).any() and end == int(np.argmin(cand))

    def chain(p, v):
        out = [v]
        while p[out[-1]] >= 0:
            out.append(int(p[out[-1]]))
        return out
    assert chain(pred_stopped, end) == chain(pred, end)


def test_a_blocked_start_keeps_distance_zero_but_leads_nowhere():
    blocked = _mask((3, 3), (1, 1))
    d = reach_distance(np.zeros((3, 3)), 1.0, _mask((3, 3), (1, 1)), blocked=blocked)
    assert d[1, 1] == 0 and np.isinf(np.delete(d.ravel(), 4)).all()


# --- rasterise_paths -------------------------------------------------------------------------

def test_rasterise_paths_width():
    shape = (21, 30)
    line = np.zeros(shape, bool)
    line[10, 3:27] = True
    band = rasterise_paths(line, 0.5, 2.0)
    across = band[:, 15].sum()
    assert 4 <= across <= 5
    assert band[8:13, 15].all() and not band[7, 15] and not band[13, 15]
    assert band[line].all()
    assert np.array_equal(rasterise_paths(line, 0.5, 0.0), line)
    assert rasterise_paths(line, 0.5, 4.0)[:, 15].sum() == 9
    assert not rasterise_paths(np.zeros(shape, bool), 0.5, 2.0).any()


def test_rasterised_network_is_connected():
    # knight's moves leave gaps between route cells; the centreline fills them
    from scipy import ndimage
    shape = (30, 40)
    net = route_network(np.zeros(shape), 1.0, [(2, 1)], {"t": _mask(shape, (27, 14))})
    (route,) = net.routes
    steps = np.abs(np.diff(route.cells, axis=0)).sum(axis=1)
    assert (steps == 3).any()                        # some knight's moves were taken
    _, n = ndimage.label(net.centreline, structure=np.ones((3, 3)))
    assert n == 1


def test_a_grade_limit_that_is_not_a_positive_number_is_refused():
    start = np.zeros((4, 4), bool)
    start[0, 0] = True
    for bad in (float("nan"), 0.0, -0.1):
        with pytest.raises(ValueError, match="max_grade"):
            reach_distance(np.zeros((4, 4)), 1.0, start, max_grade=bad)
