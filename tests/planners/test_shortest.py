"""Tests of fahp.planners.shortest: the shortest collision-free path (the limit)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra

from fahp.planners.shortest import ARC_EXCESS, ARC_STEP, ShortestPath, shortest_path
from fahp.sim.clearance import clearance, segments_clearance
from fahp.sim.judge import CollisionError, check_path
from fahp.sim.robot import LRF, Robot
from fahp.sim.shapes import Circle, Polygon, Rect, World

R = 0.3


def hall(obstacles, start=(2.0, 5.0), goal=(18.0, 5.0), bounds=(0.0, 0.0, 20.0, 10.0)):
    return World("t", bounds, tuple(obstacles), (*start, 0.0), goal, Robot(R, LRF(range=2.0)))


def tangent_arc(s, c, rho, top):
    """Tangent length from point s to circle (c, rho) and the arc from the tangent point to angle ``top``.

    For the upper tangent (the path passes above the circle's centre when
    going from s on the left to the right).
    """
    wx, wy = s[0] - c[0], s[1] - c[1]
    D = math.hypot(wx, wy)
    n = math.atan2(wy, wx) % (2 * math.pi) - math.acos(rho / D)
    return math.sqrt(D * D - rho * rho), rho * (n - top)


def polyline_length(path):
    return float(np.sum(np.hypot(*np.diff(path, axis=0).T)))


def assert_valid(world, res, radius=R):
    assert res.status == "ok"
    np.testing.assert_allclose(res.path[0], world.start[:2], atol=1e-12)
    np.testing.assert_allclose(res.path[-1], world.goal, atol=1e-12)
    assert check_path(world, res.path, radius) >= radius - 1e-9
    assert res.length == pytest.approx(polyline_length(res.path), rel=1e-12, abs=1e-12)


# ---------------------------------------------------------------------------
# Hand cases
# ---------------------------------------------------------------------------


def test_open_world_is_the_straight_line():
    w = hall([])
    res = shortest_path(w)
    assert isinstance(res, ShortestPath)
    assert res.status == "ok"
    assert res.length == pytest.approx(16.0, abs=1e-12)
    np.testing.assert_allclose(res.path, [[2, 5], [18, 5]])
    assert_valid(w, res)


def test_obstacle_off_the_line_does_not_matter():
    w = hall([Rect(9, 7, 2, 2), Circle(5, 2, 1.0)])
    res = shortest_path(w)
    assert res.length == pytest.approx(16.0, abs=1e-12)
    assert len(res.path) == 2


def test_square_in_the_middle_hand_computed_detour():
    # Square 9..11 x 4..6 across the line y = 5: over the top, round the arcs at
    # (9, 6) and (11, 6), along the top edge pushed up to y = 6.3.
    w = hall([Rect(9, 4, 2, 2)])
    tangent, arc = tangent_arc((2, 5), (9, 6), R, math.pi / 2)
    exact = 2 * (tangent + arc) + 2.0
    arcs = 2 * arc
    res = shortest_path(w)
    assert_valid(w, res)
    assert res.length >= exact - 1e-9  # the returned path is a real path: never below the limit
    assert res.length <= exact + ARC_EXCESS * arcs + 1e-9  # only the arc parts are lengthened
    assert res.lower_bound <= exact + 1e-9
    # The path touches the inflated square but never enters it.
    assert np.min(clearance(w, res.path)) == pytest.approx(R, abs=1e-9)


def test_circle_in_the_middle_hand_computed_detour():
    w = hall([Circle(10, 5, 1.0)])
    D, rho = 8.0, 1.0 + R
    arc = rho * (math.pi - 2 * math.acos(rho / D))
    exact = 2 * math.sqrt(D * D - rho * rho) + arc
    res = shortest_path(w)
    assert_valid(w, res)
    assert exact - 1e-9 <= res.length <= exact + ARC_EXCESS * arc + 1e-9


def test_diamond_polygon_hand_computed_detour():
    # Diamond with its top vertex at (10, 6): the path bends only round that corner.
    w = hall([Polygon(((10, 4), (11, 5), (10, 6), (9, 5)))])
    tangent, arc = tangent_arc((2, 5), (10, 6), R, math.pi / 2)
    exact = 2 * (tangent + arc)
    res = shortest_path(w)
    assert_valid(w, res)
    assert exact - 1e-9 <= res.length <= exact + ARC_EXCESS * 2 * arc + 1e-9


def test_arc_excess_is_the_stated_bound():
    assert ARC_STEP == pytest.approx(math.radians(5))
    assert ARC_EXCESS == pytest.approx(math.tan(ARC_STEP / 2) / (ARC_STEP / 2) - 1)
    assert 6.3e-4 < ARC_EXCESS < 6.4e-4


def test_walled_off_goal_is_unreachable():
    w = hall([Rect(9, 0, 2, 10)])
    res = shortest_path(w)
    assert res.status == "unreachable"
    assert res.length == math.inf
    assert res.path.shape == (0, 2)


def test_goal_boxed_in_is_unreachable():
    box = [Rect(15, 3, 5, 0.3), Rect(15, 6.7, 5, 0.3), Rect(15, 3, 0.3, 4)]
    res = shortest_path(hall(box, goal=(18, 5)))
    assert res.status == "unreachable"


@pytest.mark.parametrize("gap, reachable", [(0.59, False), (0.61, True), (0.8, True), (1.2, True)])
def test_passage_must_be_wider_than_the_robot(gap, reachable):
    xg = 4.0
    wall = [Rect(9, 0, 0.4, xg), Rect(9, xg + gap, 0.4, 10 - xg - gap)]
    w = hall(wall)
    res = shortest_path(w)
    assert (res.status == "ok") is reachable
    if reachable:
        assert_valid(w, res)
        assert res.length >= 16.0  # never shorter than the straight line


def test_radius_argument():
    w = hall([Rect(9, 0, 0.4, 4), Rect(9, 4.8, 0.4, 5.2)])  # passage 0.8 m
    assert shortest_path(w).status == "ok"
    assert shortest_path(w, radius=0.39).status == "ok"
    assert shortest_path(w, radius=0.41).status == "unreachable"
    big = shortest_path(hall([Circle(10, 5, 1.0)]), radius=0.6)
    small = shortest_path(hall([Circle(10, 5, 1.0)]), radius=0.3)
    assert big.length > small.length
    assert check_path(hall([Circle(10, 5, 1.0)]), big.path, 0.6) >= 0.6 - 1e-9


def test_start_closer_than_radius_is_unreachable():
    w = hall([Circle(2, 6, 0.5)])  # start clearance 0.5 >= robot radius
    assert shortest_path(w).status == "ok"
    assert shortest_path(w, radius=0.6).status == "unreachable"


@pytest.mark.parametrize("radius", [0, -0.3, math.nan, math.inf, "0.3", True])
def test_bad_radius_raises(radius):
    with pytest.raises(ValueError, match="radius"):
        shortest_path(hall([]), radius=radius)


def test_start_equals_goal():
    res = shortest_path(hall([], start=(5, 5), goal=(5, 5)))
    assert res.status == "ok" and res.length == 0.0


def test_obstacles_overlapping_each_other_and_the_walls():
    # Two overlapping stations flush with the bottom wall and a box leaning on them.
    obs = [Rect(8, 0, 3, 6), Rect(10, 0, 3, 4), Circle(11, 6, 0.8), Rect(5, 8, 2, 2)]
    w = hall(obs, start=(2, 2), goal=(18, 2))
    res = shortest_path(w)
    assert_valid(w, res)
    assert res.path[:, 1].max() > 6.8 + R - 1e-9  # over the top of the circle


def test_non_convex_polygon():
    ell = Polygon(((8, 2), (12, 2), (12, 3), (9, 3), (9, 8), (8, 8)))
    w = hall([ell], start=(2, 5), goal=(11, 5))  # goal inside the L's crook
    res = shortest_path(w)
    assert_valid(w, res)
    assert res.length <= mitred_reference(w, R) * (1 + ARC_EXCESS) + 1e-9


def test_deterministic():
    w = hall([Rect(9, 4, 2, 2), Circle(14, 6, 0.7), Polygon(((5, 3), (6, 4), (5, 5)))])
    a, b = shortest_path(w), shortest_path(w)
    assert a.length == b.length
    np.testing.assert_array_equal(a.path, b.path)


def test_path_is_read_only():
    res = shortest_path(hall([Rect(9, 4, 2, 2)]))
    with pytest.raises(ValueError):
        res.path[0, 0] = 1.0


def test_factory_world_valid():
    # Its run time (target < 2 s) is measured in benchmarks/timing_checks.py.
    from fahp.sim.io import load_world

    w = load_world("data/worlds/factory.json")
    assert_valid(w, shortest_path(w))


def test_hundred_obstacles_valid():
    # Its run time (target < 2 s) is measured in benchmarks/timing_checks.py.
    rng = np.random.default_rng(5)
    obs = []
    while len(obs) < 100:
        x, y = rng.uniform(2, 38), rng.uniform(0, 30)
        if math.hypot(x - 1, y - 1) < 4 or math.hypot(x - 39, y - 29) < 4:
            continue
        if rng.random() < 0.5:
            obs.append(Rect(x, y, rng.uniform(0.5, 2), rng.uniform(0.5, 2)))
        else:
            obs.append(Circle(x, y, rng.uniform(0.2, 1)))
    w = World("many", (0, 0, 40, 30), tuple(obs), (1, 1, 0), (39, 29))
    assert_valid(w, shortest_path(w))


# ---------------------------------------------------------------------------
# Against an independent reference: the mitred visibility graph
# ---------------------------------------------------------------------------


def mitred_reference(world, r, k=32):
    """Shortest path over a conservative visibility graph (an upper bound on the limit).

    Nodes: the start, the goal, every convex corner pushed out along its
    bisector by ``r / cos(half the exterior angle)`` (mitred inflation) and
    the vertices of a regular k-gon circumscribing each inflated circle, all
    pushed out by a further 1e-7 m. Every node and edge is checked with
    segments_clearance >= r, so the result is the length of a real path.
    """
    nodes = [world.start[:2], world.goal]
    for ob in world.obstacles:
        if isinstance(ob, Circle):
            a = np.arange(k) * 2 * np.pi / k
            rad = (ob.radius + r + 1e-7) / math.cos(math.pi / k)
            nodes += list(np.column_stack([ob.x + rad * np.cos(a), ob.y + rad * np.sin(a)]))
            continue
        v = ob.edges()[:, 0]
        for i in range(len(v)):
            e_in = v[i] - v[i - 1]
            e_out = v[(i + 1) % len(v)] - v[i]
            if e_in[0] * e_out[1] - e_in[1] * e_out[0] <= 0:
                continue
            n_in = np.array([e_in[1], -e_in[0]]) / np.hypot(*e_in)
            n_out = np.array([e_out[1], -e_out[0]]) / np.hypot(*e_out)
            bis = n_in + n_out
            bis /= np.hypot(*bis)
            nodes.append(v[i] + bis * (r + 1e-7) / float(bis @ n_in))
    p = np.array(nodes, dtype=float)
    keep = clearance(world, p) >= r
    keep[:2] = True
    p = p[keep]
    i, j = np.triu_indices(len(p), 1)
    ok = segments_clearance(world, p[i], p[j]) >= r
    W = np.zeros((len(p), len(p)))
    W[i[ok], j[ok]] = np.hypot(*(p[j[ok]] - p[i[ok]]).T)
    return float(dijkstra(W, directed=False, indices=0)[1])


@st.composite
def small_worlds(draw):
    n = draw(st.integers(1, 7))
    obs = []
    for _ in range(n):
        x = draw(st.floats(3.0, 15.0))
        y = draw(st.floats(0.5, 8.5))
        t = draw(st.sampled_from(["rect", "circle", "polygon"]))
        if t == "rect":
            obs.append(Rect(x, y, draw(st.floats(0.3, 4.0)), draw(st.floats(0.3, 4.0))))
        elif t == "circle":
            obs.append(Circle(x, y, draw(st.floats(0.2, 1.5))))
        else:
            m = draw(st.integers(3, 6))
            rot = draw(st.floats(0, 2 * math.pi))
            size = draw(st.floats(0.4, 1.8))
            a = rot + np.arange(m) * 2 * np.pi / m
            obs.append(Polygon(tuple(map(tuple, np.column_stack([x + size * np.cos(a), y + size * np.sin(a)])))))
    # Drop obstacles too close to the start or goal rather than rejecting the example.
    ends = np.array([[1.0, 5.0], [19.0, 5.0]])
    ok = []
    for ob in obs:
        single = World("q", (-1, -1, 21, 11), (ob,), (-0.5, -0.5, 0), (-0.5, -0.5), Robot(0.01, LRF(range=0.02)))
        if np.all(clearance(single, ends) >= R + 0.01):
            ok.append(ob)
    return World("s", (0, 0, 20, 10), tuple(ok), (1.0, 5.0, 0.0), (19.0, 5.0), Robot(R, LRF(range=2.0)))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_worlds())
def test_matches_the_mitred_reference(world):
    res = shortest_path(world)
    ref = mitred_reference(world, R)
    if res.status == "unreachable":
        # The reference is more conservative, so it cannot find a way either.
        assert ref == math.inf
        return
    assert_valid(world, res)
    assert res.length >= math.dist(world.start[:2], world.goal) - 1e-9
    # The reference is a real path, so it is never shorter than the limit ...
    assert res.lower_bound <= ref + 1e-9
    # ... and ours is never longer than it beyond the arc discretisation: no route is missed.
    assert res.length <= ref * (1 + ARC_EXCESS) + 1e-9


def test_shortest_path_is_remembered_per_world_and_radius():
    w = World("remembered", (0, 0, 10, 10), (Rect(4, 2, 2, 6),), (1, 5, 0), (9, 5))
    a = shortest_path(w)
    assert shortest_path(w) is a  # the generator, the benchmark and the figures ask for the same path
    assert shortest_path(w, radius=0.2) is not a and shortest_path(w, radius=0.2).length < a.length
    with pytest.raises(ValueError, match="read-only"):
        a.path[0, 0] = 5.0  # a remembered path cannot be changed by a caller


def _numpy_blocked(ch, P, Q):
    """The numpy formulation of ``_Checker.blocked`` the compiled loop replaced (the oracle below)."""
    from fahp.planners.shortest import _TOL
    from fahp.sim.geometry import point_segment_distance, segment_distance

    bad = ~(ch.in_inner(P) & ch.in_inner(Q))
    lo, hi = np.minimum(P, Q), np.maximum(P, Q)
    olo, ohi = ch.centre - ch.half, ch.centre + ch.half
    overlap = ((lo[:, 0:1] <= ohi[:, 0]) & (hi[:, 0:1] >= olo[:, 0]) & (lo[:, 1:2] <= ohi[:, 1])
               & (hi[:, 1:2] >= olo[:, 1]))
    i, j = np.nonzero(overlap)
    d = Q - P
    length = np.hypot(d[:, 0], d[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        nx = np.where(length > 0, -d[:, 1] / length, 0.0)
        ny = np.where(length > 0, d[:, 0] / length, 0.0)
    c, h = ch.centre[j], ch.half[j]
    off = np.abs(nx[i] * (c[:, 0] - P[i, 0]) + ny[i] * (c[:, 1] - P[i, 1]))
    near = off <= np.abs(nx[i]) * h[:, 0] + np.abs(ny[i]) * h[:, 1]
    i, j = i[near], j[near]
    crow = ch.circ_row[j]
    is_c = crow >= 0
    if is_c.any():
        ic, cc = i[is_c], ch.circles[crow[is_c]]
        bad[ic[point_segment_distance(cc[:, :2], P[ic], d[ic]) - cc[:, 2] < ch.radius - _TOL]] = True
    reps = ch.edge_count[j]
    if reps.sum():
        ii = np.repeat(i, reps)
        k = np.repeat(ch.edge_start[j], reps) + np.arange(len(ii)) - np.repeat(np.cumsum(reps) - reps, reps)
        a = ch.edges[k, 0]
        dist = segment_distance(P[ii], d[ii], a, ch.edges[k, 1] - a)
        bad[ii[dist < ch.radius - _TOL]] = True
    return bad


def test_segment_checker_is_the_numpy_formulation():
    from fahp.experiments.factory import load_cluttered_factory
    from fahp.experiments.generate import generate_world
    from fahp.planners.shortest import _Checker

    rng = np.random.default_rng(4)
    for w in (load_cluttered_factory(), generate_world(3), generate_world(7, kind="dense")):
        x0, y0, x1, y1 = w.bounds
        corners = w.segments[:-4, 0]
        for radius in (0.3, 0.0, 0.55):
            ch = _Checker(w, radius)
            P = np.column_stack([rng.uniform(x0, x1, 3000), rng.uniform(y0, y1, 3000)])
            Q = P + rng.normal(0, 2.0, P.shape)
            # segments from and to corners, offset by exactly the radius (touching cases), and points
            P[:500] = corners[rng.integers(len(corners), size=500)] + [radius, 0.0]
            Q[500:800] = corners[rng.integers(len(corners), size=300)] - [0.0, radius]
            Q[800:900] = P[800:900]
            Q[900:1000, 1] = P[900:1000, 1]  # horizontal and vertical ones, across the grid's cells
            Q[1000:1100, 0] = P[1000:1100, 0]
            Q[1100:1200] = np.column_stack([rng.uniform(x0, x1, 100), rng.uniform(y0, y1, 100)])  # long ones
            got, want = ch.blocked(P, Q), _numpy_blocked(ch, P, Q)
            assert np.array_equal(got, want)
            assert np.array_equal(ch.blocked_reference(P, Q), want)  # every obstacle asked: the same verdicts
            assert 0.05 < got.mean() < 0.95


@pytest.mark.parametrize("room", [128, 0])  # 0: the first arrays hold 1024, so the dense hall needs more
def test_compiled_bitangents_are_the_numpy_formulation_bit_for_bit(room, monkeypatch):
    from fahp.planners import shortest

    monkeypatch.setattr(shortest, "_BITANGENT_ROOM", room)
    from fahp.experiments.factory import load_cluttered_factory
    from fahp.experiments.generate import generate_world
    from fahp.planners import _kernels as K
    from fahp.planners.shortest import _arc_circles, _bitangents, _bitangents_reference

    for w in (load_cluttered_factory(), generate_world(3), generate_world(7, kind="dense")):
        for radius in (0.3, 0.4):
            centres, rho, lo, span = _arc_circles(w, radius)
            got, want = _bitangents(centres, rho, lo, span), _bitangents_reference(centres, rho, lo, span)
            assert len(want[0]) > 100
            for a, b in zip(got, want):
                assert a.dtype == b.dtype and np.array_equal(a, b)
    # arrays too small for every bitangent: the kernel says so rather than dropping any
    centres, rho, lo, span = _arc_circles(generate_world(3), 0.3)
    small = 10
    args = (centres, rho, span >= 2 * np.pi, np.cos(lo), np.sin(lo), np.sin(lo + span), np.cos(lo + span))
    out = (np.empty(small, dtype=np.int64), np.empty(small, dtype=np.int64), np.empty((small, 4)), np.empty((small, 4)))
    assert K.bitangents(*args, *out) == -1


def test_a_remembered_path_is_returned_and_a_wrong_one_refused():
    from fahp.planners import shortest

    w = World("primed", (0, 0, 10, 10), (Rect(4, 2, 2, 6),), (1, 5, 0), (9, 5))
    found = shortest_path(w)
    shortest._MEMO.pop((w, w.robot.radius))
    mine = np.array(found.path)  # writable: the memo must not share it
    computed = shortest.remember(w, shortest.ShortestPath(found.length, mine, "ok"))
    assert shortest_path(w) is computed and not computed.path.flags.writeable
    mine[0, 0] = 99.0
    assert np.array_equal(computed.path, found.path)
    with pytest.raises(TypeError, match="must be a ShortestPath"):
        shortest.remember(w, computed.path)
    backwards = shortest.ShortestPath(computed.length, computed.path[::-1].copy(), "ok")
    with pytest.raises(ValueError, match="'primed' must run from its start to its goal"):
        shortest.remember(w, backwards)
    with pytest.raises(ValueError, match="radius"):
        shortest.remember(w, computed, radius=-1.0)
    # Only what shortest_path itself could have found (review finds): no other status, a length
    # that is the polyline's, a path clear of the obstacles, a path of two points at least.
    straight = np.array([w.start[:2], w.goal])
    for bad, error, match in (
            (shortest.ShortestPath(math.inf, np.empty((0, 2)), "unreachable"), ValueError, "status 'ok'"),
            (shortest.ShortestPath(1.0, computed.path.copy(), "banana"), ValueError, "status 'ok'"),
            (shortest.ShortestPath(1.0, computed.path.copy(), "ok"), ValueError, "long, not its length"),
            (shortest.ShortestPath(8.0, straight, "ok"), CollisionError, "segment 0"),
            (shortest.ShortestPath(0.0, np.empty((0, 2)), "ok"), ValueError, r"\(N >= 2, 2\)")):
        with pytest.raises(error, match=match):
            shortest.remember(w, bad)
    # A path remembered already stays the one handed out; the memo keeps its own copy.
    again = shortest.ShortestPath(computed.length, np.array(computed.path), "ok")
    assert shortest.remember(w, again) is computed and shortest_path(w) is computed


def test_the_memo_drops_the_least_recently_asked_path(monkeypatch):
    from fahp.planners import shortest

    monkeypatch.setattr(shortest, "_MEMO_SIZE", 2)
    monkeypatch.setattr(shortest, "_MEMO", type(shortest._MEMO)())
    worlds = [World(f"m{i}", (0, 0, 10, 10), (), (1, 1, 0), (2 + i, 5)) for i in range(3)]
    a, b = shortest_path(worlds[0]), shortest_path(worlds[1])
    assert shortest_path(worlds[0]) is a  # asked again: now the most recent
    shortest_path(worlds[2])  # drops worlds[1]
    assert shortest_path(worlds[0]) is a and shortest_path(worlds[1]) is not b
