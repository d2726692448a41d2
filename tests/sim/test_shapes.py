"""Tests of fahp.sim.shapes: geometry, validation, JSON round trip, clearance and the path guard."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.ndimage import distance_transform_edt

from fahp.sim.clearance import clearance, obstacle_index, segment_clearance, segments_clearance
from fahp.sim.io import load_world, save_world, world_from_dict, world_to_dict
from fahp.sim.judge import CollisionError, PathGuard, check_path
from fahp.sim.raster import occupancy_grid
from fahp.sim.robot import LRF, Robot
from fahp.sim.shapes import Circle, Polygon, Rect, World

FACTORY = {
    "name": "factory",
    "bounds": [0, 0, 60, 40],
    "obstacles": [{"rect": [10, 5, 4, 8]}, {"circle": [30, 20, 0.4]}, {"polygon": [[40, 5], [45, 5], [42, 9]]}],
    "start": [5, 35, -1.5708],
    "goal": [55, 3],
    "robot": {"radius": 0.3, "sensor_range": 2.0},
}


def factory(**changes) -> dict:
    """A deep copy of the example world with top-level keys replaced."""
    d = json.loads(json.dumps(FACTORY))
    d.update(changes)
    return d


def box_world(obstacles=(), bounds=(0, 0, 10, 10), start=(1, 1, 0), goal=(9, 9), radius=0.3) -> World:
    return World("box", bounds, tuple(obstacles), start, goal, Robot(radius, LRF(range=2.0)))


# ---------------------------------------------------------------------------
# Robot and obstacles
# ---------------------------------------------------------------------------


def test_robot_defaults_and_validation():
    assert Robot() == Robot(0.3, LRF(range=2.0))
    with pytest.raises(ValueError, match="robot radius must be > 0, got 0"):
        Robot(radius=0)
    with pytest.raises(ValueError, match="sensor range must be > 0, got -1"):
        Robot(sensor=LRF(range=-1))
    with pytest.raises(ValueError, match="sensor_range must be > radius"):
        Robot(radius=1.0, sensor=LRF(range=1.0))
    with pytest.raises(ValueError, match="robot radius must be a finite number"):
        Robot(radius=float("nan"))


def _ring_area(edges: np.ndarray) -> float:
    a, b = edges[:, 0], edges[:, 1]
    return 0.5 * float(np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]))


def test_rect_edges_and_contains():
    r = Rect(1, 2, 3, 4)
    e = r.edges()
    assert e.shape == (4, 2, 2)
    assert _ring_area(e) == pytest.approx(12.0)  # counter-clockwise
    np.testing.assert_array_equal(e[1:, 0], e[:-1, 1])  # closed, chained ring
    np.testing.assert_array_equal(e[0, 0], e[-1, 1])
    inside = r.contains([[2, 3], [1, 2], [4, 6], [0.9, 3], [2, 6.1]])
    np.testing.assert_array_equal(inside, [True, True, True, False, False])


def test_circle_edges_and_contains():
    c = Circle(0, 0, 1)
    assert c.edges().shape == (0, 2, 2)
    np.testing.assert_array_equal(c.contains([[0, 0], [1, 0], [0.8, 0.7], [2, 0]]), [True, True, False, False])


def test_polygon_edges_are_ccw_in_either_orientation():
    cw = Polygon(((0, 0), (0, 2), (2, 2), (2, 0)))
    ccw = Polygon(((0, 0), (2, 0), (2, 2), (0, 2)))
    assert _ring_area(cw.edges()) == pytest.approx(4.0)
    assert _ring_area(ccw.edges()) == pytest.approx(4.0)
    assert cw.vertices == ((0.0, 0.0), (0.0, 2.0), (2.0, 2.0), (2.0, 0.0))  # stored as given


def test_polygon_contains_nonconvex():
    # An L shape: the notch (1.5, 1.5) is outside.
    L = Polygon(((0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)))
    np.testing.assert_array_equal(
        L.contains([[0.5, 0.5], [1.5, 0.5], [0.5, 1.5], [1.5, 1.5], [3, 0.5], [-0.1, 1]]),
        [True, True, True, False, False, False],
    )


@pytest.mark.parametrize(
    "vertices, message",
    [
        (((0, 0), (1, 0)), "polygon needs >= 3 vertices, got 2"),
        (((0, 0), (1, 1), (2, 2)), "polygon has zero area"),
        (((0, 0), (1, 0), (1, 0), (0, 1)), "polygon vertices 1 and 2 coincide"),
        (((0, 0), (2, 2), (2, 0), (0, 2)), r"polygon edges 0 and 2 intersect \(polygon must be simple\)"),
        (((0, 0), (1, float("inf")), (0, 1)), r"polygon vertex 1\[1\] must be a finite number"),
        (((0, 0), (1, 0, 3), (0, 1)), r"polygon vertex 1 must be \[x, y\] \(2 numbers\), got 3 numbers"),
    ],
)
def test_polygon_validation(vertices, message):
    with pytest.raises(ValueError, match=message):
        Polygon(vertices)


def test_obstacle_size_validation():
    with pytest.raises(ValueError, match="rect width must be > 0, got -1"):
        Rect(0, 0, -1, 1)
    with pytest.raises(ValueError, match="rect height must be > 0, got 0"):
        Rect(0, 0, 1, 0)
    with pytest.raises(ValueError, match="circle radius must be > 0, got -0.5"):
        Circle(0, 0, -0.5)
    with pytest.raises(ValueError, match="kind must be a string"):
        Rect(0, 0, 1, 1, kind=3)


# ---------------------------------------------------------------------------
# World structure
# ---------------------------------------------------------------------------


def test_world_derived_geometry():
    w = world_from_dict(FACTORY)
    assert w.edge_count == 4 + 3 + 4  # rect + triangle + walls
    assert w.segments.shape == (11, 2, 2)
    np.testing.assert_array_equal(w.segment_owner, [0, 0, 0, 0, 2, 2, 2, -1, -1, -1, -1])
    np.testing.assert_array_equal(w.circles, [[30, 20, 0.4]])
    np.testing.assert_array_equal(w.circle_owner, [1])
    walls = w.segments[-4:]
    assert sorted(map(tuple, walls[:, 0])) == [(0, 0), (0, 40), (60, 0), (60, 40)]
    # Walls run clockwise: the free space (the box interior) is on their right.
    assert _ring_area(walls) == pytest.approx(-60 * 40)
    with pytest.raises(ValueError):
        w.segments[0, 0, 0] = 1.0  # cached arrays are read-only
    assert w.describe(0) == "obstacle 0 (rect)" and w.describe(-1) == "the boundary wall"


def test_world_is_hashable_and_equal_by_value():
    a, b = world_from_dict(FACTORY), world_from_dict(FACTORY)
    assert a == b and hash(a) == hash(b)
    assert a != world_from_dict(factory(goal=[55, 4]))


def test_obstacle_index():
    w = world_from_dict(FACTORY)
    np.testing.assert_array_equal(
        obstacle_index(w, [[12, 9], [30, 20.1], [42, 6], [1, 1], [30, 21]]), [0, 1, 2, -1, -1]
    )


# ---------------------------------------------------------------------------
# Validation on load
# ---------------------------------------------------------------------------


def obstacles(*obs):
    return {"obstacles": list(obs)}


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"bounds": [0, 0, 60]}, r"bounds must be \[xmin, ymin, xmax, ymax\] \(4 numbers\), got 3 numbers"),
        ({"bounds": [0, 0, 0, 40]}, "bounds are degenerate: xmax 0 <= xmin 0"),
        ({"bounds": [0, 50, 60, 40]}, "bounds are degenerate: ymax 40 <= ymin 50"),
        ({"bounds": [0, 0, float("nan"), 40]}, r"bounds\[2\] must be a finite number, got nan"),
        ({"bounds": [0, 0, "60", 40]}, r"bounds\[2\] must be a finite number, got '60'"),
        ({"bounds": [0, 0, True, 40]}, r"bounds\[2\] must be a finite number, got True"),
        ({"start": [5, 35]}, r"start must be \[x, y, heading\] \(3 numbers\), got 2 numbers"),
        ({"start": [5, 35, float("inf")]}, r"start\[2\] must be a finite number, got inf"),
        ({"goal": [55, 3, 0]}, r"goal must be \[x, y\] \(2 numbers\), got 3 numbers"),
        ({"goal": 5}, r"goal must be \[x, y\] \(2 numbers\), got 5"),
        (obstacles({"square": [1, 1, 1]}), "obstacle 0: unknown obstacle type 'square'"),
        (
            obstacles({"rect": [1, 1, 1, 1], "circle": [1, 1, 1]}),
            r"obstacle 0: exactly one of .* got \['circle', 'rect'\]",
        ),
        (obstacles({"kind": "box"}), r"obstacle 0: exactly one of .* got \[\]"),
        (obstacles(5), "obstacle 0: must be an object"),
        (
            obstacles({"rect": [1, 1, 1, 1]}, {"rect": [1, 1, 1]}),
            r"obstacle 1: rect must be \[x, y, width, height\] \(4 numbers\), got 3 numbers",
        ),
        (obstacles({"circle": [1, 1]}), r"obstacle 0: circle must be \[cx, cy, r\] \(3 numbers\), got 2 numbers"),
        (
            obstacles({"rect": [1, 1, 1, 1]}, {"rect": [1, 1, 1, 1]}, {"rect": [1, 1, 1, 1]}, {"rect": [1, 1, -1, 1]}),
            "obstacle 3: rect width must be > 0, got -1",
        ),
        (obstacles({"rect": [1, 1, 1, 0]}), "obstacle 0: rect height must be > 0, got 0"),
        (obstacles({"circle": [1, 1, 0]}), "obstacle 0: circle radius must be > 0, got 0"),
        (obstacles({"circle": [1, float("nan"), 1]}), r"obstacle 0: circle\[1\] must be a finite number, got nan"),
        (obstacles({"polygon": [[1, 1], [2, 2]]}), "obstacle 0: polygon needs >= 3 vertices, got 2"),
        (obstacles({"polygon": [[1, 1], [2, 2], [3, 3]]}), "obstacle 0: polygon has zero area"),
        (obstacles({"polygon": "abc"}), "obstacle 0: polygon must be a list of"),
        (obstacles({"rect": [1, 1, 1, 1], "kind": 7}), "obstacle 0: kind must be a string"),
        ({"obstacles": {"rect": [1, 1, 1, 1]}}, "obstacles must be a list"),
        ({"robot": {"radius": 0}}, "robot radius must be > 0, got 0"),
        ({"robot": {"radius": 0.3, "sensor_range": 0.2}}, "robot sensor_range must be > radius"),
        ({"robot": {"radius": 0.3, "range": 2}}, r"robot: unknown key\(s\) \['range'\]"),
        ({"robot": 3}, "robot must be an object"),
        ({"route": [[1, 2], [3]]}, r"route point 1 must be \[x, y\] \(2 numbers\), got 1 numbers"),
        ({"name": 3}, "name must be a string"),
        ({"description": ["x"]}, "description must be a string"),
        ({"obstacle": []}, r"unknown key\(s\): 'obstacle'"),
    ],
)
def test_world_from_dict_rejects(changes, message):
    with pytest.raises(ValueError, match=message):
        world_from_dict(factory(**changes))


@pytest.mark.parametrize("key", ["name", "bounds", "obstacles", "start", "goal"])
def test_missing_required_key(key):
    d = factory()
    del d[key]
    with pytest.raises(ValueError, match=rf"missing required key\(s\): '{key}'"):
        world_from_dict(d)


def test_world_from_dict_rejects_non_object():
    with pytest.raises(ValueError, match="world must be a JSON object, got list"):
        world_from_dict([1, 2])


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"start": [-1, 35, 0]}, r"start \(-1, 35\) is outside the bounds \[0, 0, 60, 40\]"),
        ({"goal": [55, 41]}, r"goal \(55, 41\) is outside the bounds \[0, 0, 60, 40\]"),
        # Obstacle 2 is the rect: the spec's own example message.
        (
            {"obstacles": [{"circle": [50, 30, 1]}, {"circle": [50, 20, 1]}, {"rect": [3, 33, 4, 4]}]},
            r"start \(5, 35\) is inside obstacle 2 \(rect\)",
        ),
        ({"goal": [30, 20.2]}, r"goal \(30, 20.2\) is inside obstacle 1 \(circle\)"),
        ({"goal": [42, 6]}, r"goal \(42, 6\) is inside obstacle 2 \(polygon\)"),
        (
            {"start": [9.8, 9, 0]},
            r"start \(9.8, 9\) is 0.2 m from obstacle 0 \(rect\), closer than the robot radius 0.3 m",
        ),
        ({"goal": [30, 20.6]}, r"goal \(30, 20.6\) is 0.2 m from obstacle 1 \(circle\), closer than the robot radius"),
        ({"goal": [59.9, 3]}, r"goal \(59.9, 3\) is 0.1 m from the boundary wall, closer than the robot radius"),
        ({"start": [0, 35, 0]}, r"start \(0, 35\) is 0 m from the boundary wall"),
    ],
)
def test_start_and_goal_placement(changes, message):
    with pytest.raises(ValueError, match=message):
        world_from_dict(factory(**changes))


def test_placement_uses_robot_radius():
    # 0.2 m from the rect: fine for a 0.1 m robot, not for the default 0.3 m.
    world_from_dict(factory(start=[9.8, 9, 0], robot={"radius": 0.1}))
    with pytest.raises(ValueError, match="closer than the robot radius 0.3 m"):
        world_from_dict(factory(start=[9.8, 9, 0], robot={}))


def test_world_constructor_validates_too():
    with pytest.raises(ValueError, match="obstacle 0: expected Rect, Circle or Polygon, got dict"):
        World("w", (0, 0, 10, 10), ({"rect": [1, 1, 1, 1]},), (1, 1, 0), (9, 9))
    with pytest.raises(ValueError, match="robot must be a Robot"):
        World("w", (0, 0, 10, 10), (), (1, 1, 0), (9, 9), robot=(0.3, 2))
    with pytest.raises(ValueError, match=r"start \(5, 5\) is inside obstacle 0 \(circle\)"):
        World("w", (0, 0, 10, 10), (Circle(5, 5, 1),), (5, 5, 0), (9, 9))


# ---------------------------------------------------------------------------
# JSON files
# ---------------------------------------------------------------------------


def test_example_schema_loads(tmp_path):
    path = tmp_path / "factory.json"
    path.write_text(json.dumps(FACTORY))
    w = load_world(path)
    assert w.name == "factory"
    assert w.bounds == (0.0, 0.0, 60.0, 40.0)
    assert w.obstacles == (Rect(10, 5, 4, 8), Circle(30, 20, 0.4), Polygon(((40, 5), (45, 5), (42, 9))))
    assert w.start == (5.0, 35.0, -1.5708) and w.goal == (55.0, 3.0)
    assert w.robot == Robot(0.3, LRF(range=2.0))
    assert w.route == () and w.description == ""


def test_robot_is_optional():
    d = factory()
    del d["robot"]
    assert world_from_dict(d).robot == Robot()


def test_round_trip(tmp_path):
    d = factory(
        description="Figure 8 layout",
        route=[[5, 35], [12.5, 20], [55, 3]],
        obstacles=[
            {"rect": [10, 5, 4, 8], "kind": "station"},
            {"circle": [30, 20, 0.4], "kind": "person"},
            {"polygon": [[40, 5], [42, 9], [45, 5]], "kind": "box"},  # clockwise, kept as given
        ],
    )
    w = world_from_dict(d)
    p1, p2 = tmp_path / "a.json", tmp_path / "b.json"
    save_world(w, p1)
    w2 = load_world(str(p1))
    assert w2 == w
    assert w2.obstacles[0].kind == "station" and w2.route == ((5.0, 35.0), (12.5, 20.0), (55.0, 3.0))
    save_world(w2, p2)
    assert p1.read_text() == p2.read_text()  # stable output
    assert list(json.loads(p1.read_text())) == [
        "name", "description", "bounds", "obstacles", "start", "goal", "robot", "route",
    ]
    assert world_from_dict(world_to_dict(w)) == w


def test_round_trip_preserves_awkward_floats(tmp_path):
    w = box_world([Circle(5.1, 4.7, 0.1 + 0.2)], start=(1 / 3, 2 / 3, -math.pi / 7), radius=0.1)
    save_world(w, tmp_path / "w.json")
    assert load_world(tmp_path / "w.json") == w


def test_load_world_syntax_error_names_file_and_line(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{\n  "name": "x",\n  "bounds": [0, 0, 10 10]\n}\n')
    with pytest.raises(ValueError, match=r"broken\.json: invalid JSON at line 3, column"):
        load_world(path)


def test_load_world_validation_error_names_file(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(factory(obstacles=[{"rect": [10, 5, -1, 8]}])))
    with pytest.raises(ValueError, match=r"bad\.json: obstacle 0: rect width must be > 0, got -1"):
        load_world(path)


def test_load_world_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_world(tmp_path / "nope.json")


# ---------------------------------------------------------------------------
# clearance
# ---------------------------------------------------------------------------


def test_clearance_hand_cases():
    w = box_world([Rect(4, 4, 2, 2), Circle(8, 2, 1)])
    pts = [
        [1, 5],  # 1 m from the left wall (rect is 3 m away)
        [1, 1],  # 1 m from two walls
        [7, 7],  # sqrt 2 from the rect corner (6, 6); walls are 3 m away
        [5, 3],  # 1 m below the rect bottom edge
        [5, 4.5],  # inside the rect, 0.5 m deep
        [5, 5],  # rect centre, 1 m deep
        [8, 2.5],  # inside the circle, 0.5 m deep
        [8, 4],  # 1 m above the circle
        [4, 5],  # on the rect edge
        [-1, 5],  # 1 m outside the bounds
        [11, 12],  # outside, nearest the corner (10, 10)
    ]
    expected = [1, 1, math.sqrt(2), 1, -0.5, -1, -0.5, 1, 0, -1, -math.sqrt(5)]
    np.testing.assert_allclose(clearance(w, pts), expected, atol=1e-12)


def test_clearance_accepts_single_point_and_rejects_bad_shapes():
    w = box_world()
    np.testing.assert_allclose(clearance(w, [2, 5]), [2.0])
    with pytest.raises(ValueError, match=r"points must have shape \(N, 2\), got \(2, 3\)"):
        clearance(w, np.zeros((2, 3)))
    with pytest.raises(ValueError, match="points must be finite"):
        clearance(w, [[1, float("nan")]])


def test_clearance_many_points_blockwise_matches_direct(monkeypatch):
    w = world_from_dict(FACTORY)
    rng = np.random.default_rng(0)
    pts = rng.uniform([-1, -1], [61, 41], size=(500, 2))
    direct = clearance(w, pts)
    import fahp.sim.clearance as fc

    monkeypatch.setattr(fc, "_BLOCK_ELEMENTS", 64)  # force many small blocks
    np.testing.assert_array_equal(clearance(w, pts), direct)


# -- brute-force reference ---------------------------------------------------


def _ref_point_segment(px, py, ax, ay, bx, by):
    ex, ey = bx - ax, by - ay
    t = max(0.0, min(1.0, ((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey)))
    return math.hypot(px - ax - t * ex, py - ay - t * ey)


def _ref_signed(ob, px, py):
    """Signed distance to one obstacle's surface (negative inside), scalar Python."""
    if isinstance(ob, Rect):
        x0, y0, x1, y1 = ob.x, ob.y, ob.x + ob.width, ob.y + ob.height
        if x0 <= px <= x1 and y0 <= py <= y1:
            return -min(px - x0, x1 - px, py - y0, y1 - py)
        return math.hypot(max(x0 - px, 0, px - x1), max(y0 - py, 0, py - y1))
    if isinstance(ob, Circle):
        return math.hypot(px - ob.x, py - ob.y) - ob.radius
    v = ob.vertices
    d = min(_ref_point_segment(px, py, *v[i], *v[(i + 1) % len(v)]) for i in range(len(v)))
    # Triangles only in the random worlds: inside iff all edge cross products share a sign.
    s = []
    for i in range(3):
        (ax, ay), (bx, by) = v[i], v[(i + 1) % 3]
        s.append((bx - ax) * (py - ay) - (by - ay) * (px - ax))
    inside = all(c > 0 for c in s) or all(c < 0 for c in s)
    return -d if inside else d


def ref_clearance(world, px, py):
    xmin, ymin, xmax, ymax = world.bounds
    if xmin <= px <= xmax and ymin <= py <= ymax:
        wall, outside = min(px - xmin, xmax - px, py - ymin, ymax - py), False
    else:
        wall, outside = math.hypot(max(xmin - px, 0, px - xmax), max(ymin - py, 0, py - ymax)), True
    signed = [_ref_signed(ob, px, py) for ob in world.obstacles]
    dist = min([wall] + [abs(s) for s in signed])
    return -dist if outside or any(s < 0 for s in signed) else dist


coord = st.floats(0, 10, allow_nan=False)


@st.composite
def random_world(draw):
    """Obstacles confined to x >= 1.5 so that the start (1, 1) and goal (1, 9) stay valid."""
    obs = []
    for _ in range(draw(st.integers(0, 3))):
        x, y = draw(st.floats(2, 9)), draw(st.floats(0, 9))
        obs.append(Rect(x, y, draw(st.floats(0.1, 2)), draw(st.floats(0.1, 2))))
    for _ in range(draw(st.integers(0, 3))):
        r = draw(st.floats(0.1, 1))
        obs.append(Circle(draw(st.floats(1.5 + r, 10)), draw(coord), r))
    for _ in range(draw(st.integers(0, 2))):
        tri = [(draw(st.floats(2.5, 9.5)), draw(st.floats(0.5, 9.5))) for _ in range(3)]
        (ax, ay), (bx, by), (cx, cy) = tri
        assume(abs((bx - ax) * (cy - ay) - (cx - ax) * (by - ay)) > 0.2)
        obs.append(Polygon(tuple(tri)))
    return World("random", (0, 0, 10, 10), tuple(draw(st.permutations(obs))), (1, 1, 0), (1, 9))


SLOW = settings(
    deadline=None, max_examples=60, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much]
)


@SLOW
@given(random_world(), st.lists(st.tuples(st.floats(-1, 11), st.floats(-1, 11)), min_size=1, max_size=30))
def test_clearance_matches_brute_force(world, pts):
    got = clearance(world, np.array(pts))
    want = [ref_clearance(world, x, y) for x, y in pts]
    np.testing.assert_allclose(got, want, atol=1e-9)


# ---------------------------------------------------------------------------
# segment clearance
# ---------------------------------------------------------------------------


def test_segment_clearance_hand_cases():
    w = box_world([Rect(4, 4, 2, 2), Circle(8, 2, 1)])
    # Horizontal segment 1 m below the rect's bottom edge.
    assert segment_clearance(w, (4.5, 3), (5.5, 3)) == pytest.approx(1.0)
    # Same line, extended past the corner: still 1 m (attained under the edge).
    assert segment_clearance(w, (2, 3), (5, 3)) == pytest.approx(1.0)
    # 1 m right of the rect's edge x = 6 (the circle is 2.16 m away, the walls 3 m).
    assert segment_clearance(w, (7, 5), (7, 7)) == pytest.approx(1.0)
    # Diagonal segment whose closest approach to the corner (4, 4) is its midpoint (3, 3): sqrt 2.
    assert segment_clearance(w, (2, 4), (4, 2)) == pytest.approx(math.sqrt(2))
    # Crossing the rect, inside the rect, touching its corner: 0.
    assert segment_clearance(w, (3, 5), (7, 5)) == 0.0
    assert segment_clearance(w, (4.5, 4.5), (5.5, 5.5)) == 0.0
    assert segment_clearance(w, (3, 3), (4, 4)) == pytest.approx(0.0, abs=1e-15)
    # Circle (8, 2) r 1: the segment x = 6 passes 2 m from the centre -> 1 m
    # (the rect corner (6, 4) is 1.5 m away, the bottom wall 1.5 m).
    assert segment_clearance(w, (6.0, 1.5), (6.0, 2.5)) == pytest.approx(1.0)
    # Segment through the circle, and one inside it.
    assert segment_clearance(w, (6.5, 2), (9.5, 2)) == 0.0
    assert segment_clearance(w, (7.8, 2), (8.2, 2)) == 0.0
    # Degenerate segment = point clearance.
    assert segment_clearance(w, (1, 5), (1, 5)) == pytest.approx(1.0)
    # Leaving the bounds.
    assert segment_clearance(w, (1, 5), (-1, 5)) == 0.0


def test_segments_clearance_vectorised_matches_scalar():
    w = world_from_dict(FACTORY)
    rng = np.random.default_rng(3)
    P = rng.uniform([0, 0], [60, 40], size=(40, 2))
    Q = P + rng.normal(scale=3, size=(40, 2))
    got = segments_clearance(w, P, Q)
    assert got.shape == (40,)
    np.testing.assert_array_equal(got, [segment_clearance(w, p, q) for p, q in zip(P, Q)])
    with pytest.raises(ValueError, match="P and Q must have the same shape"):
        segments_clearance(w, P, Q[:3])


@SLOW
@given(random_world(), st.tuples(coord, coord), st.tuples(coord, coord))
def test_segment_clearance_is_min_of_point_clearance(world, p, q):
    """Clearance is 1-Lipschitz: samples h apart bound the exact minimum within h / 2."""
    n = 2001
    s = np.linspace(0, 1, n)[:, None]
    samples = clearance(world, np.array(p) + s * (np.array(q) - np.array(p)))
    exact = segment_clearance(world, p, q)
    h = math.dist(p, q) / (n - 1)
    if samples.min() < -1e-12:
        assert exact == 0.0  # the segment enters an obstacle (or leaves the bounds)
    else:
        assert exact <= samples.min() + 1e-12
        assert samples.min() <= exact + h / 2 + 1e-12


# ---------------------------------------------------------------------------
# check_path
# ---------------------------------------------------------------------------


def test_check_path_through_rect_raises():
    w = box_world([Rect(4, 4, 2, 2)])
    with pytest.raises(CollisionError, match=r"segment 1 \(2, 5\) -> \(8, 5\) touches or crosses obstacle 0 \(rect\)"):
        check_path(w, [[1, 1], [2, 5], [8, 5], [9, 9]], 0.3)


def test_check_path_grazing_raises():
    w = box_world([Rect(4, 4, 2, 2)])
    # Passes 0.2 m under the rect: clear of it, but closer than the 0.3 m radius.
    message = r"segment 0 \(2, 3.8\) -> \(8, 3.8\) comes within 0.2 m of obstacle 0 \(rect\)"
    with pytest.raises(CollisionError, match=message):
        check_path(w, [[2, 3.8], [8, 3.8]], 0.3)
    with pytest.raises(CollisionError, match="comes within 0.1 m of the boundary wall"):
        check_path(w, [[2, 1], [2, 0.1]], 0.3)


def test_check_path_clear_returns_min_clearance():
    w = box_world([Rect(4, 4, 2, 2)])
    assert check_path(w, [[2, 3.5], [8, 3.5], [8, 8]], 0.3) == pytest.approx(0.5)
    assert check_path(w, [[2, 3.8], [8, 3.8]], 0.2) == pytest.approx(0.2)  # exactly the radius: allowed
    assert check_path(w, [[2, 2]], 0.3) == pytest.approx(2.0)  # a single point


def test_check_path_point_robot_cannot_pass_through():
    w = box_world([Rect(4, 4, 2, 2)])
    # Corner to corner through the interior: no edge is properly crossed.
    with pytest.raises(CollisionError, match="touches or crosses"):
        check_path(w, [[3, 3], [7, 7]], 0.0)
    # Wholly inside the obstacle.
    with pytest.raises(CollisionError, match="touches or crosses obstacle 0"):
        check_path(w, [[4.5, 4.5], [5.5, 5.5]], 0.0)
    assert check_path(w, [[3, 3], [3, 7]], 0.0) == pytest.approx(1.0)


@SLOW
@given(random_world(), st.tuples(st.floats(0.5, 9.5), st.floats(0.5, 9.5)),
       st.lists(st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3)), min_size=1, max_size=60),
       st.sampled_from([0.0, 0.05, 0.3, 0.6]))
def test_path_guard_accepts_exactly_what_check_path_accepts(world, start, steps, radius):
    # A walk of short moves, as a simulation makes them: each goes through the guard and through
    # check_path itself, and the guard must raise exactly when check_path does.
    guard = PathGuard(world, radius)
    a = np.array(start)
    for step in steps:
        b = a + np.array(step)
        move = np.array([a, 0.5 * (a + b), b])
        try:
            check_path(world, move, radius)
        except CollisionError:
            with pytest.raises(CollisionError):
                guard.check(move)
        else:
            guard.check(move)
            a = b  # the walk goes on from where an accepted move ended


def test_path_guard_certifies_most_short_moves_in_open_space(monkeypatch):
    import fahp.sim.judge as world_mod

    w = box_world([Rect(4, 4, 2, 2)])
    calls = []
    monkeypatch.setattr(world_mod, "check_path", lambda *a: calls.append(a) or check_path(*a))
    guard = PathGuard(w, 0.3)
    xs = np.linspace(1.0, 3.0, 41)  # 5 cm moves along y = 1.5, 1.2 m or more from everything
    for x0, x1 in zip(xs[:-1], xs[1:]):
        guard.check([[x0, 1.5], [x1, 1.5]])
    assert 1 <= len(calls) <= 4  # 40 moves, a handful of exact checks


def test_path_guard_points_and_errors():
    w = box_world([Rect(4, 4, 2, 2)])
    guard = PathGuard(w, 0.3)
    guard.check([2.0, 2.0])  # a single point, as check_path takes it
    guard.check([[2.0, 2.0]])
    guard.check([2.1, 2.0])  # inside the ball round it
    with pytest.raises(ValueError, match="at least one point"):
        guard.check(np.zeros((0, 2)))
    with pytest.raises(ValueError, match="xy"):
        guard.check([[2.0, np.nan]])
    with pytest.raises(CollisionError):
        guard.check([[2.1, 2.0], [4.5, 4.5]])
    guard.check([[2.1, 2.1], [2.2, 2.1]])  # a raised check leaves the guard usable


def test_path_guard_certifies_moves_inside_its_ball(monkeypatch):
    import fahp.sim.judge as world_mod

    w = box_world([Rect(4, 4, 2, 2)])
    calls = []
    monkeypatch.setattr(world_mod, "check_path", lambda *a: calls.append(a) or check_path(*a))
    guard = PathGuard(w, 0.3)
    guard.check([[2, 2], [2.1, 2.1]])  # checked exactly: clearance 2.0 (the walls x = 0, y = 0)
    guard.check([[2.1, 2.1], [2.5, 2.2], [3.0, 2.0]])  # within 1.7 m of (2.1, 2.1): certified, no query
    assert len(calls) == 1
    with pytest.raises(CollisionError, match="segment 0"):
        guard.check([[3.0, 2.0], [4.5, 4.5]])  # leaves the ball: checked exactly, and it enters the rect
    assert len(calls) == 2
    with pytest.raises(ValueError, match="radius"):
        PathGuard(w, -1.0)


def test_check_path_validates_input():
    w = box_world()
    with pytest.raises(ValueError, match="radius must be >= 0, got -1"):
        check_path(w, [[1, 1], [2, 2]], -1)
    with pytest.raises(ValueError, match="xy must contain at least one point"):
        check_path(w, np.zeros((0, 2)), 0.3)
    with pytest.raises(ValueError, match=r"xy must have shape \(N, 2\)"):
        check_path(w, [1, 2, 3], 0.3)


# ---------------------------------------------------------------------------
# occupancy grid
# ---------------------------------------------------------------------------


def test_occupancy_grid_cells():
    w = box_world([Rect(4, 4, 2, 2), Circle(8, 2, 1)])
    occ, xs, ys = occupancy_grid(w, 0.5)
    assert occ.shape == (20, 20) and occ.dtype == bool
    np.testing.assert_allclose(xs, 0.25 + 0.5 * np.arange(20))
    np.testing.assert_allclose(ys, xs)
    # The 2 x 2 m rect covers exactly 4 x 4 cells (centres 4.25 .. 5.75).
    rect_cells = occ[(ys > 4) & (ys < 6)][:, (xs > 4) & (xs < 6)]
    assert rect_cells.all() and rect_cells.shape == (4, 4)
    assert occ[np.searchsorted(ys, 2.25), np.searchsorted(xs, 8.25)]  # in the circle
    assert not occ[0, 0] and not occ[-1, -1]
    # Total: 16 rect cells plus the cells whose centre is within 1 m of (8, 2).
    gx, gy = np.meshgrid(xs, ys)
    circle_cells = np.hypot(gx - 8, gy - 2) <= 1
    assert occ.sum() == 16 + circle_cells.sum()


def test_occupancy_grid_partial_cells_and_edt():
    w = box_world(bounds=(0, 0, 10, 9.4))
    occ, xs, ys = occupancy_grid(w, 1.0)
    assert occ.shape == (10, 10)
    # The last row's centres (y = 9.5) lie beyond ymax = 9.4: occupied.
    assert occ[-1].all() and not occ[:-1].any()
    # distance_transform_edt gives cell distances to the nearest occupied cell.
    dist = distance_transform_edt(~occ)
    assert dist[0, 0] == 9.0


def test_occupancy_grid_padding_makes_edt_see_the_walls():
    w = box_world([Rect(4, 4, 2, 2)])
    occ, xs, ys = occupancy_grid(w, 0.1, pad=1)
    assert occ.shape == (102, 102)
    assert xs[0] == pytest.approx(-0.05) and xs[-1] == pytest.approx(10.05)
    assert occ[0].all() and occ[-1].all() and occ[:, 0].all() and occ[:, -1].all()
    np.testing.assert_array_equal(occ[1:-1, 1:-1], occupancy_grid(w, 0.1)[0])
    # Cell-centre EDT distances approximate the exact clearance within a cell.
    gx, gy = np.meshgrid(xs, ys)
    exact = clearance(w, np.column_stack([gx.ravel(), gy.ravel()])).reshape(occ.shape)
    edt = distance_transform_edt(~occ) * 0.1
    free = ~occ
    assert np.abs(edt[free] - exact[free]).max() <= 0.1


def test_occupancy_grid_rejects_bad_arguments():
    with pytest.raises(ValueError, match="resolution must be > 0, got 0"):
        occupancy_grid(box_world(), 0)
    with pytest.raises(ValueError, match="pad must be an integer >= 0, got -1"):
        occupancy_grid(box_world(), 0.5, pad=-1)
    with pytest.raises(ValueError, match="pad must be an integer, got 1.5"):
        occupancy_grid(box_world(), 0.5, pad=1.5)


def test_segments_clearance_cap_agrees_with_the_uncapped_distance():
    from fahp.experiments.factory import load_factory
    from fahp.sim.clearance import segments_clearance

    w = load_factory()
    rng = np.random.default_rng(3)
    P = rng.uniform([11, 5], [19, 75], (300, 2))
    Q = P + rng.uniform(-2, 2, (300, 2))
    full = segments_clearance(w, P, Q)
    for cap in (0.0, 0.3, 0.61, 5.0):
        np.testing.assert_allclose(segments_clearance(w, P, Q, cap=cap), np.minimum(full, cap))
    with pytest.raises(ValueError, match="cap"):
        segments_clearance(w, P, Q, cap=-1)


def test_fan_clearance_is_the_general_path_bit_for_bit():
    # The feasibility check's fan (one start, many ends) runs a compiled loop that skips far edges and
    # circles; it must give the general path's numbers exactly, wherever the start is (inside obstacles,
    # outside the bounds, in the open) and whatever the cap.
    from fahp.experiments.factory import load_cluttered_factory
    from fahp.sim.clearance import segments_clearance

    w = load_cluttered_factory()
    rng = np.random.default_rng(12)
    for trial in range(60):
        p = rng.uniform(np.array(w.bounds[:2]) - 1, np.array(w.bounds[2:]) + 1)
        ang = rng.uniform(-np.pi, np.pi, 200)
        Q = p + rng.choice([2.0, 0.7]) * np.column_stack([np.cos(ang), np.sin(ang)])
        cap = float(rng.choice([0.0, 0.3, 0.6000006, 2.5]))
        fan = segments_clearance(w, np.broadcast_to(p, Q.shape), Q, cap=cap)
        general = segments_clearance(w, np.broadcast_to(p, Q.shape), Q)  # uncapped: every edge, no fan loop
        np.testing.assert_array_equal(fan, np.minimum(general, cap))


@pytest.mark.parametrize("ob, name", [({"rect": [20, 20, 1, 1]}, "rect"), ({"circle": [20, 5, 1]}, "circle"),
                                      ({"circle": [10.8, 10.8, 1]}, "circle"),  # its box overlaps the corner, it does not
                                      ({"polygon": [[-5, 1], [-4, 1], [-4, 2]]}, "polygon")])
def test_obstacle_entirely_outside_the_bounds_is_refused(ob, name):
    d = {"name": "t", "bounds": [0, 0, 10, 10], "obstacles": [{"circle": [5, 5, 1]}, ob], "start": [1, 1, 0], "goal": [9, 2]}
    with pytest.raises(ValueError, match=rf"obstacle 1 \({name}\) lies entirely outside the bounds \[0, 0, 10, 10\]"):
        world_from_dict(d)


@pytest.mark.parametrize("ob", [{"rect": [9.5, 5, 2, 1]}, {"circle": [10.5, 5, 1]}, {"circle": [10.7, 10.7, 1]},
                                {"polygon": [[9, 4], [12, 4], [12, 6]]}])
def test_obstacle_partly_inside_the_bounds_is_kept(ob):
    d = {"name": "t", "bounds": [0, 0, 10, 10], "obstacles": [ob], "start": [1, 1, 0], "goal": [5, 2]}
    assert len(world_from_dict(d).obstacles) == 1


def test_point_obstacle_agrees_with_obstacle_index():
    """The single-point look-up (compiled rect and circle tests, then polygons) against the matrix one."""
    from fahp.experiments.factory import load_cluttered_factory
    from fahp.sim.clearance import obstacle_index, point_obstacle

    w = load_cluttered_factory()
    rng = np.random.default_rng(2)
    x0, y0, x1, y1 = w.bounds
    pts = np.column_stack([rng.uniform(x0 - 1, x1 + 1, 4000), rng.uniform(y0 - 1, y1 + 1, 4000)])
    corners = np.concatenate([w.segments[:, 0], w.circles[:, :2] + w.circles[:, 2:] * [1.0, 0.0]])
    pts = np.concatenate([pts, corners])  # on outlines: inside, as the matrix test counts them
    want = obstacle_index(w, pts)
    inside = 0
    for (x, y), k in zip(pts, want):
        got = point_obstacle(w, float(x), float(y))
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            assert got == -2
        else:
            assert (got == -1) == (k == -1)
            if got >= 0:  # an obstacle that holds the point (with overlaps not necessarily the lowest index)
                assert w.obstacles[got].contains(np.array([[x, y]]))[0]
                inside += 1
    assert inside > 100


# --- the compiled nearest-surface loops against the numpy formulation they replaced (the oracles) ---

def _oracle_worlds():
    from fahp.experiments.factory import load_cluttered_factory
    from fahp.experiments.generate import generate_world

    return (load_cluttered_factory(), generate_world(3), generate_world(7, kind="dense"),
            World("empty", (0, 0, 4, 3), (), (1, 1, 0), (3, 2)))


def test_nearest_surface_is_the_numpy_formulation_bit_for_bit():
    from fahp.sim._kernels import points_nearest_reference
    from fahp.sim.clearance import nearest_surface

    rng = np.random.default_rng(11)
    for w in _oracle_worlds():
        x0, y0, x1, y1 = w.bounds
        p = np.column_stack([rng.uniform(x0 - 1, x1 + 1, 4000), rng.uniform(y0 - 1, y1 + 1, 4000)])
        p[:300] = w.segments[rng.integers(w.edge_count, size=300), 0]  # on corners: ties between two edges
        if len(w.circles):
            c = w.circles[rng.integers(len(w.circles), size=200)]
            p[300:500] = c[:, :2] + np.column_stack([c[:, 2], np.zeros(200)])  # on outlines
        a, e, _, _, _ = w.segment_geometry
        got, (want_d, want_k) = nearest_surface(w, p), points_nearest_reference(p, a, e, w.circles)
        assert np.array_equal(got[0], want_d) and np.array_equal(got[1], w.surface_owner[want_k])


def test_obstacle_index_is_the_containment_matrix_bit_for_bit():
    from fahp.sim._kernels import obstacle_index_reference
    from fahp.sim.clearance import obstacle_index

    overlapping = World("overlap", (0, 0, 6, 6), (
        Polygon(((1, 1), (4, 1), (4, 4), (2.5, 2.0), (1, 4))), Rect(2, 2, 2, 2), Circle(3, 3, 1.0),
        Polygon(((0.5, 0.5), (1.5, 0.5), (1.5, 1.5))), Rect(3, 3, 1, 1)), (5.5, 0.5, 0), (5.5, 5.5))
    rng = np.random.default_rng(13)
    for w in (*_oracle_worlds(), overlapping):
        x0, y0, x1, y1 = w.bounds
        p = np.column_stack([rng.uniform(x0 - 1, x1 + 1, 4000), rng.uniform(y0 - 1, y1 + 1, 4000)])
        p[:300] = w.segments[rng.integers(w.edge_count, size=300), 0]  # on corners
        t = rng.uniform(0, 1, (300, 1))  # on edges
        seg = w.segments[rng.integers(w.edge_count, size=300)]
        p[300:600] = seg[:, 0] + t * (seg[:, 1] - seg[:, 0])
        edges, starts, owner = w.polygon_table
        want = obstacle_index_reference(p, w.rect_rows, w.rect_owner, w.circles, w.circle_owner, edges, starts, owner,
                                        len(w.obstacles)) if w.obstacles else np.full(len(p), -1)
        got = obstacle_index(w, p)
        assert np.array_equal(got, want)
    assert (obstacle_index(overlapping, [[3.0, 3.0], [3.5, 3.5], [1.2, 0.7], [2.5, 2.5], [5, 5]]) == [1, 1, 3, 1, -1]).all()


def test_segments_nearest_is_the_numpy_formulation_bit_for_bit():
    from fahp.sim._kernels import segments_nearest_reference
    from fahp.sim.geometry import segments_nearest

    rng = np.random.default_rng(12)
    for w in _oracle_worlds():
        x0, y0, x1, y1 = w.bounds
        P = np.column_stack([rng.uniform(x0, x1, 3000), rng.uniform(y0, y1, 3000)])
        Q = P + rng.normal(0, 1.5, P.shape)
        corners = w.segments[:, 0]
        P[:400] = corners[rng.integers(len(corners), size=400)] + [0.3, 0.0]  # touching, crossing, ties
        Q[400:700] = corners[rng.integers(len(corners), size=300)]
        Q[700:800] = P[700:800]  # points
        P[800:1000] = P[800]  # a fan
        keeps = [None, (rng.random(w.edge_count) < 0.5, rng.random(len(w.circles)) < 0.5),
                 (np.zeros(w.edge_count, bool), np.zeros(len(w.circles), bool))]  # everything culled
        for keep in keeps:
            a, e, _, _, _ = w.segment_geometry  # as world._segments_clearance passes them
            c = w.circles
            if keep is not None:
                a, e, c = a[keep[0]], e[keep[0]], c[keep[1]]
            dist, k = np.empty(len(P)), np.empty(len(P), dtype=np.int64)
            segments_nearest(P, Q - P, a, e, c, dist, k)
            want_d, want_k = segments_nearest_reference(P, Q - P, a, e, c)
            assert np.array_equal(dist, want_d) and np.array_equal(k, want_k)
            if keep is None:
                assert 0.05 < (dist == 0).mean() < 0.95  # crossing and clear segments both tested


def test_nearest_loops_with_nothing_to_measure():
    from fahp.sim.geometry import points_nearest, segments_nearest

    none = np.empty((0, 2))
    d, k = np.empty(2), np.empty(2, dtype=np.int64)
    points_nearest(np.ones((2, 2)), none, none, np.empty((0, 3)), d, k)
    assert np.all(d == np.inf) and np.all(k == -1)
    segments_nearest(np.ones((2, 2)), np.ones((2, 2)), none, none, np.empty((0, 3)), d, k)
    assert np.all(d == np.inf) and np.all(k == -1)
    # one edge, one disc, hand-computed: the unit segment (0,0)->(1,0), the disc at (3, 0) of radius 0.5
    A, E, C = np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]]), np.array([[3.0, 0.0, 0.5]])
    points_nearest(np.array([[1.5, 0.0], [2.8, 0.0]]), A, E, C, d, k)  # 0.5 from the edge, 1.0 from the outline
    assert d.tolist() == [0.5, pytest.approx(0.3)] and k.tolist() == [0, 1]
    segments_nearest(np.array([[0.5, -1.0], [2.0, 1.0]]), np.array([[0.0, 2.0], [0.0, 1.0]]), A, E, C, d, k)
    assert d.tolist() == [0.0, pytest.approx(np.hypot(1.0, 1.0) - 0.5)] and k.tolist() == [0, 1]
