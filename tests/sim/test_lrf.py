"""Tests of fahp.sim.lrf: beam geometry (Eq. 11), candidates (Eqs. 12-13) and exact ray casting."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from fahp.sim.clearance import clearance
from fahp.sim.lrf import beam_angles, candidates, scan
from fahp.sim.robot import LRF, Robot
from fahp.sim.shapes import Circle, Polygon, Rect, World

DEG = math.pi / 180
AHEAD = 250  # index of the beam along the heading (n = 251 of 501)


def box_world(obstacles=(), bounds=(0, 0, 10, 10), start=(1, 1, 0), goal=(9, 9)) -> World:
    return World("box", bounds, tuple(obstacles), start, goal, Robot(0.1, LRF(range=2.0)))


# ---------------------------------------------------------------------------
# LRF and beam angles (Eq. 11)
# ---------------------------------------------------------------------------


def test_lrf_defaults_match_paper():
    lrf = LRF()
    assert lrf.beams == 501 and lrf.fov == math.pi
    assert lrf.resolution == pytest.approx(0.36 * DEG, abs=1e-15)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"beams": 1}, "beams must be an integer >= 2, got 1"),
        ({"beams": 10.0}, "beams must be an integer, got 10.0"),
        ({"beams": True}, "beams must be an integer, got True"),
        ({"fov": 0}, r"fov must be in \(0, 2\*pi\], got 0"),
        ({"fov": 7}, r"fov must be in \(0, 2\*pi\], got 7"),
        ({"fov": float("nan")}, "fov must be a finite number"),
    ],
)
def test_lrf_validation(kwargs, message):
    with pytest.raises(ValueError, match=message):
        LRF(**kwargs)


def test_lrf_accepts_numpy_integer_and_full_circle():
    lrf = LRF(beams=np.int64(5), fov=2 * math.pi)
    assert type(lrf.beams) is int
    np.testing.assert_allclose(beam_angles(0.0, lrf), [-math.pi, -math.pi / 2, 0, math.pi / 2, math.pi])


def test_beam_angles_eq11():
    heading = 0.7
    ang = beam_angles(heading)
    assert ang.shape == (501,)
    assert ang[0] == pytest.approx(heading - math.pi / 2, abs=1e-15)
    assert ang[AHEAD] == pytest.approx(heading, abs=1e-15)
    assert ang[-1] == pytest.approx(heading + math.pi / 2, abs=1e-14)
    np.testing.assert_allclose(np.diff(ang), 0.36 * DEG, rtol=0, atol=1e-14)
    # Eq. 11 literally, n = 1..501.
    n = np.arange(1, 502)
    np.testing.assert_allclose(ang, heading - math.pi / 2 + 0.36 * math.pi / 180 * (n - 1), atol=1e-14)


def test_beam_angles_are_continuous_not_wrapped():
    ang = beam_angles(3.0)  # the FOV straddles +pi
    assert ang[-1] > math.pi
    assert np.all(np.diff(ang) > 0)


def test_beam_angles_reject_non_finite():
    with pytest.raises(ValueError, match="heading must be a finite number"):
        beam_angles(float("nan"))


def test_candidates_eqs_12_13():
    pose = (2.0, -1.0, 0.3)
    pts = candidates(pose, 2.5)
    assert pts.shape == (501, 2)
    np.testing.assert_allclose(np.hypot(pts[:, 0] - 2.0, pts[:, 1] + 1.0), 2.5, atol=1e-14)
    np.testing.assert_allclose(pts[AHEAD], [2 + 2.5 * math.cos(0.3), -1 + 2.5 * math.sin(0.3)], atol=1e-14)
    np.testing.assert_allclose(pts[0], [2 + 2.5 * math.cos(0.3 - math.pi / 2), -1 + 2.5 * math.sin(0.3 - math.pi / 2)])
    with pytest.raises(ValueError, match="sensor_range must be > 0, got 0"):
        candidates(pose, 0.0)
    with pytest.raises(ValueError, match=r"pose must be \[x, y, heading\] \(3 numbers\), got 2 numbers"):
        candidates((1, 2), 2.0)


# ---------------------------------------------------------------------------
# Analytic ray casts
# ---------------------------------------------------------------------------


def test_beams_hit_walls_at_known_distances():
    w = box_world()
    r = scan(w, (5, 5, 0), LRF(range=100))
    assert r[AHEAD] == pytest.approx(5.0)  # x = 10 wall, straight ahead
    assert r[0] == pytest.approx(5.0)  # -90 deg: y = 0 wall
    assert r[-1] == pytest.approx(5.0)  # +90 deg: y = 10 wall
    assert r[AHEAD + 125] == pytest.approx(5 * math.sqrt(2))  # +45 deg: the corner (10, 10)
    # Every beam: distance to the box boundary along its direction.
    ang = beam_angles(0.0)
    with np.errstate(divide="ignore"):
        tx = np.where(np.cos(ang) > 1e-12, 5 / np.cos(ang), np.inf)
        ty = np.abs(5 / np.sin(ang))
    np.testing.assert_allclose(r, np.minimum(tx, ty), rtol=1e-12)


def test_wall_at_oblique_angle():
    w = box_world()
    # Robot 2 m from the x = 0 wall, facing it; a 3-beam LRF at -30, 0, +30 deg.
    lrf = LRF(beams=3, fov=math.pi / 3)
    r = scan(w, (2, 3, math.pi), LRF(lrf.beams, lrf.fov, 100))
    # The oblique beams reach the wall after 2 / cos 30 deg (and the floor/ceiling are farther).
    np.testing.assert_allclose(r, [2 / math.cos(math.pi / 6), 2.0, 2 / math.cos(math.pi / 6)])


def test_beam_misses_everything_returns_sensor_range():
    w = box_world([Rect(7, 7, 1, 1), Circle(8, 2, 0.5)])
    r = scan(w, (4, 5, 0.3))  # robot sensor_range 2; nothing within 2 m
    np.testing.assert_array_equal(r, 2.0)
    np.testing.assert_array_equal(scan(w, (4, 5, 0.3), LRF(range=1.5)), 1.5)


def test_circle_centre_line():
    w = box_world([Circle(8, 5, 1)])
    assert scan(w, (5, 5, 0), LRF(range=10))[AHEAD] == pytest.approx(3 - 1)


def test_circle_off_centre_chord():
    # Centre 0.6 m off the beam, r = 1: the chord's near end is sqrt(1 - 0.36) = 0.8
    # before the foot of the perpendicular at 3 m, so the hit is at 2.2 m.
    w = box_world([Circle(5, 2.6, 1)])
    assert scan(w, (2, 2, 0), LRF(range=10))[AHEAD] == pytest.approx(2.2, abs=1e-12)


def test_circle_off_centre_chord_on_an_oblique_beam():
    # Beam 10 steps (3.6 deg) left of the heading, circle centre 3 m straight ahead:
    # perpendicular offset h = 3 sin 3.6 deg, hit at 3 cos 3.6 deg - sqrt(1 - h^2).
    w = box_world([Circle(5, 5, 1)])
    h = 3 * math.sin(3.6 * DEG)
    want = 3 * math.cos(3.6 * DEG) - math.sqrt(1 - h * h)  # 2.01199...
    assert want == pytest.approx(2.0120, abs=1e-4)
    assert scan(w, (2, 5, 0), LRF(range=10))[AHEAD + 10] == pytest.approx(want, abs=1e-12)


def test_circle_tangent_beam_hits():
    # Beam along y = 2 touches the circle centred (5, 3), r = 1, at (5, 2).
    w = box_world([Circle(5, 3, 1)])
    r = scan(w, (2, 2, 0), LRF(range=10))
    assert r[AHEAD] == pytest.approx(3.0, abs=1e-9)
    # The neighbouring beam turned away from the circle misses it and hits the far wall.
    assert r[AHEAD - 1] > 7.9


def test_rect_corner_exactly():
    w = box_world([Rect(5, 5, 2, 2)])
    r = scan(w, (2, 2, math.pi / 4), LRF(range=10))
    assert r[AHEAD] == pytest.approx(3 * math.sqrt(2), abs=1e-12)
    # A beam that only grazes the outside of a corner touches it too: the
    # 45 deg beam passes the top-left corner (5, 5) of this rect and then runs above it.
    w2 = box_world([Rect(5, 3, 2, 2)])
    assert scan(w2, (2, 2, math.pi / 4), LRF(range=10))[AHEAD] == pytest.approx(3 * math.sqrt(2), abs=1e-12)
    # One beam step further left misses the corner and reaches the top wall.
    assert scan(w2, (2, 2, math.pi / 4), LRF(range=20))[AHEAD + 1] > 10


def test_beam_along_an_edge_stops_where_the_outline_turns():
    # The beam runs exactly along the bottom edge (y = 3) of the rect; it is
    # parallel to that edge and hits the left edge at its lower end.
    w = box_world([Rect(5, 3, 2, 2)])
    assert scan(w, (2, 3, 0), LRF(range=10))[AHEAD] == pytest.approx(3.0, abs=1e-12)


def test_beam_parallel_to_a_segment_passes_it():
    # Rect bottom edge y = 3 runs parallel to, and 1 m above, the beam along y = 2.
    w = box_world([Rect(5, 3, 2, 2)])
    r = scan(w, (2, 2, 0), LRF(range=10))
    assert r[AHEAD] == pytest.approx(8.0)  # reaches the x = 10 wall


def test_polygon_hit():
    # Triangle with a vertical left edge x = 6 (from y = 4 to 6): straight-ahead hit at 4 m.
    w = box_world([Polygon(((6, 4), (8, 5), (6, 6)))])
    assert scan(w, (2, 5, 0), LRF(range=10))[AHEAD] == pytest.approx(4.0)
    # Clockwise vertex order gives the same reading.
    w2 = box_world([Polygon(((6, 6), (8, 5), (6, 4)))])
    np.testing.assert_array_equal(scan(w2, (2, 5, 0), LRF(range=10)), scan(w, (2, 5, 0), LRF(range=10)))


def test_nearest_of_several_obstacles_wins():
    w = box_world([Rect(6, 4, 1, 2), Circle(4, 5, 0.5), Rect(8, 4, 1, 2)])
    assert scan(w, (2, 5, 0), LRF(range=10))[AHEAD] == pytest.approx(1.5)


# ---------------------------------------------------------------------------
# Robot on / near a surface, inside an obstacle
# ---------------------------------------------------------------------------


def test_robot_exactly_on_an_edge_facing_away():
    w = box_world([Rect(4, 2, 2, 2)])
    on_edge = scan(w, (5, 4, math.pi / 2), LRF(range=10))  # on the top edge, facing up
    nearby = scan(w, (5, 4 + 1e-9, math.pi / 2), LRF(range=10))
    assert np.all(on_edge > 0)
    np.testing.assert_allclose(on_edge, nearby, atol=1e-6)
    assert on_edge[AHEAD] == pytest.approx(6.0)


def test_robot_exactly_on_an_edge_facing_into_it():
    w = box_world([Rect(4, 2, 2, 2)])
    r = scan(w, (5, 4, -math.pi / 2), LRF(range=10))  # facing down into the rect
    assert np.all(r[1:-1] == 0.0)  # every beam strictly below the edge enters at once
    # The two side beams graze along the surface without entering it and reach the walls.
    np.testing.assert_allclose(r[[0, -1]], 5.0, atol=1e-12)


def test_robot_on_a_circle_surface():
    w = box_world([Circle(5, 5, 1)])
    away = scan(w, (6, 5, 0), LRF(range=2))
    # Even the two beams tangent to the circle at the robot leave it.
    np.testing.assert_array_equal(away, 2.0)
    into = scan(w, (6, 5, math.pi), LRF(range=2))
    assert np.all(into[1:-1] == 0.0)
    np.testing.assert_allclose(into[[0, -1]], 2.0)  # the tangent beams


def test_robot_on_the_wall():
    w = box_world()
    np.testing.assert_array_equal(scan(w, (0, 5, 0), LRF(range=3)), 3.0)
    # Facing out of the box: every beam but the two along the wall enters it.
    out = scan(w, (0, 5, math.pi), LRF(range=3))
    assert np.all(out[1:-1] == 0.0) and np.all(out[[0, -1]] == 3.0)


def test_robot_exactly_at_a_corner():
    w = box_world([Rect(4, 4, 2, 2)])
    # Lower-left corner, facing away (225 deg): nothing is entered.
    np.testing.assert_array_equal(scan(w, (4, 4, 1.25 * math.pi), LRF(range=3)), 3.0)
    # Facing along +x: exactly the beams from 0 to 90 deg (inclusive) enter the rect.
    r = scan(w, (4, 4, 0.0), LRF(range=3))
    ang = beam_angles(0.0)
    entering = (ang > -1e-12) & (ang < math.pi / 2 + 1e-12)
    assert entering.sum() == 251
    assert np.all(r[entering] == 0.0) and np.all(r[~entering] > 0)


def test_robot_in_a_concave_corner():
    # Inner corner (1, 1) of an L-shaped obstacle; the free notch is x > 1, y > 1.
    L = Polygon(((0.5, 0.5), (3, 0.5), (3, 1), (1, 1), (1, 3), (0.5, 3)))
    w = World("L", (0, 0, 10, 10), (L,), (5, 5, 0), (9, 9), Robot(0.1, LRF(range=2.0)))
    r = scan(w, (1, 1, math.pi / 4), LRF(range=2))  # beams from -45 to 135 deg
    ang = beam_angles(math.pi / 4)
    into = (ang < -1e-12) | (ang > math.pi / 2 + 1e-12)
    assert np.all(r[into] == 0.0)
    assert np.all(r[~into] > 0)


@pytest.mark.parametrize(
    "pose, message",
    [
        ((5, 5, 0), r"the pose \(5, 5\) is inside obstacle 0 \(rect\)"),
        ((8, 8.2, 0), r"the pose \(8, 8.2\) is inside obstacle 1 \(circle\)"),
        ((2.5, 7.2, 0), r"the pose \(2.5, 7.2\) is inside obstacle 2 \(polygon\)"),
        ((11, 5, 0), r"the pose \(11, 5\) is outside the bounds"),
    ],
)
def test_pose_inside_an_obstacle_raises(pose, message):
    w = box_world([Rect(4, 4, 2, 2), Circle(8, 8, 0.5), Polygon(((2, 7), (3, 7), (2.5, 8)))])
    with pytest.raises(ValueError, match=message):
        scan(w, pose)


def test_scan_validates_arguments():
    w = box_world()
    with pytest.raises(ValueError, match="sensor range must be > 0, got -1"):
        scan(w, (5, 5, 0), LRF(range=-1))
    with pytest.raises(TypeError, match="sensor must be an LRF, got float"):
        scan(w, (5, 5, 0), 2.0)
    with pytest.raises(ValueError, match=r"pose\[2\] must be a finite number, got nan"):
        scan(w, (5, 5, float("nan")))


def test_scan_default_range_is_the_robots():
    w = World("w", (0, 0, 10, 10), (), (1, 1, 0), (9, 9), Robot(0.3, LRF(range=1.25)))
    np.testing.assert_array_equal(scan(w, (5, 5, 0)), 1.25)
    assert np.array_equal(scan(w, (5, 5, 0), LRF(beams=11, range=1.25)), np.full(11, 1.25))


def test_culling_does_not_change_readings():
    # Same world, sensor range just enough vs far too much: readings below
    # the short range must agree (culling only drops unreachable obstacles).
    rng = np.random.default_rng(7)
    obs = [Rect(*rng.uniform(1.5, 8.5, 2), *rng.uniform(0.2, 1, 2)) for _ in range(25)]
    obs += [Circle(*rng.uniform(1.5, 8.5, 2), rng.uniform(0.1, 0.4)) for _ in range(10)]
    w = World("dense", (0, 0, 10, 10), tuple(obs), (0.5, 0.5, 0), (9.7, 9.7), Robot(0.2, LRF(range=2.0)))
    pts = rng.uniform(0, 10, size=(300, 2))
    pts = pts[clearance(w, pts) > 0.01][:40]
    for x, y in pts:
        short = scan(w, (x, y, 1.0), LRF(range=1.0))
        full = scan(w, (x, y, 1.0), LRF(range=50.0))
        np.testing.assert_allclose(short, np.minimum(full, 1.0), atol=1e-12)


# ---------------------------------------------------------------------------
# Properties on random worlds
# ---------------------------------------------------------------------------


@st.composite
def random_world(draw):
    """Rects, circles and triangles kept away from the start (1, 1) and goal (1, 9)."""
    obs = []
    for _ in range(draw(st.integers(0, 4))):
        obs.append(Rect(draw(st.floats(2, 9)), draw(st.floats(0, 9)), draw(st.floats(0.1, 2)), draw(st.floats(0.1, 2))))
    for _ in range(draw(st.integers(0, 3))):
        r = draw(st.floats(0.1, 1))
        obs.append(Circle(draw(st.floats(1.5 + r, 10)), draw(st.floats(0, 10)), r))
    for _ in range(draw(st.integers(0, 2))):
        tri = [(draw(st.floats(2.5, 9.5)), draw(st.floats(0.5, 9.5))) for _ in range(3)]
        (ax, ay), (bx, by), (cx, cy) = tri
        assume(abs((bx - ax) * (cy - ay) - (cx - ax) * (by - ay)) > 0.2)
        obs.append(Polygon(tuple(tri)))
    return World("random", (0, 0, 10, 10), tuple(obs), (1, 1, 0), (1, 9), Robot(0.1, LRF(range=2.0)))


def free_pose(world, x, y, heading):
    assume(clearance(world, [x, y])[0] > 1e-3)
    return (x, y, heading)


SLOW = settings(
    deadline=None, max_examples=80, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much]
)
poses = st.tuples(st.floats(0, 10), st.floats(0, 10), st.floats(-4, 4))
ranges = st.floats(0.5, 15)


def _hit_points(pose, r, lrf=LRF()):
    ang = beam_angles(pose[2], lrf)
    return np.column_stack([pose[0] + r * np.cos(ang), pose[1] + r * np.sin(ang)]), ang


@SLOW
@given(random_world(), poses, ranges)
def test_ranges_in_half_open_interval(world, pose, rs):
    pose = free_pose(world, *pose)
    r = scan(world, pose, LRF(range=rs))
    assert r.shape == (501,)
    assert np.all(r > 0) and np.all(r <= rs)


@SLOW
@given(random_world(), poses, ranges)
def test_measured_points_lie_on_a_surface(world, pose, rs):
    pose = free_pose(world, *pose)
    r = scan(world, pose, LRF(range=rs))
    hit = r < rs
    pts, _ = _hit_points(pose, r)
    np.testing.assert_allclose(clearance(world, pts[hit]), 0.0, atol=1e-9)


@SLOW
@given(random_world(), poses, ranges)
def test_beams_do_not_pass_through_obstacles(world, pose, rs):
    """Nothing is skipped: every point of a beam short of its reading is free."""
    pose = free_pose(world, *pose)
    lrf = LRF(beams=61)
    r = scan(world, pose, LRF(lrf.beams, lrf.fov, rs))
    frac = np.linspace(0, 1, 400)[:-1]  # stop short of the hit itself
    ang = beam_angles(pose[2], lrf)
    t = r[:, None] * frac[None, :]
    pts = np.stack([pose[0] + t * np.cos(ang)[:, None], pose[1] + t * np.sin(ang)[:, None]], axis=-1)
    assert clearance(world, pts.reshape(-1, 2)).min() > -1e-9


@settings(SLOW, max_examples=40)
@given(random_world(), poses)
def test_scan_matches_sphere_tracing(world, pose):
    """Independent reference: march each beam by the clearance (sphere tracing)."""
    pose = free_pose(world, *pose)
    rs = 6.0
    lrf = LRF(beams=41)
    r = scan(world, pose, LRF(lrf.beams, lrf.fov, rs))
    ang = beam_angles(pose[2], lrf)
    d = np.column_stack([np.cos(ang), np.sin(ang)])
    t = np.zeros(lrf.beams)
    for _ in range(400):  # iterations of the reference, not a loop over beams
        c = clearance(world, np.array(pose[:2]) + t[:, None] * d)
        t = np.minimum(t + np.maximum(c, 0), rs)
    c = clearance(world, np.array(pose[:2]) + t[:, None] * d)
    # Sphere tracing never overshoots; a beam that glances off a surface
    # converges slowly and is left out of the comparison.
    converged = (c < 1e-11) | (t >= rs)
    np.testing.assert_allclose(r[converged], t[converged], atol=1e-7)


@pytest.mark.parametrize("seed", range(6))
def test_compiled_ray_casting_is_the_numpy_formulation_bit_for_bit(seed):
    from fahp.sim import _kernels as K

    rng = np.random.default_rng(seed)
    ux, uy = LRF().unit
    k = 40
    a = rng.uniform(-2.5, 2.5, (k, 2)) * rng.choice([1.0, 0.0], (k, 1), p=[0.9, 0.1])  # some edges through the robot
    e = rng.uniform(-2, 2, (k, 2))
    wx, wy = a[:, 0], a[:, 1]
    ct, length = wx * e[:, 1] - wy * e[:, 0], np.hypot(e[:, 0], e[:, 1])
    for t_min in (-np.inf, 1e-9):
        out = np.empty(ux.shape)
        K.segment_hits(ux, uy, e[:, 0].copy(), e[:, 1].copy(), wx.copy(), wy.copy(), ct, length, t_min, out)
        want = K.segment_hits_reference(ux, uy, e[:, 0], e[:, 1], wx, wy, ct, length, t_min)
        assert np.array_equal(out.view(np.int64), want.view(np.int64))
    f = rng.uniform(-2.5, 2.5, (k, 2))
    r = rng.uniform(0.05, 1.0, k)
    dist_c = np.hypot(f[:, 0], f[:, 1])
    for t_floor in (-K.INSIDE_TOL, 1e-9):
        out = np.empty(ux.shape)
        K.circle_hits(ux, uy, f[:, 0].copy(), f[:, 1].copy(), r, dist_c, t_floor, out)
        want = K.circle_hits_reference(ux, uy, f[:, 0], f[:, 1], r, dist_c, t_floor)
        assert np.array_equal(out.view(np.int64), want.view(np.int64))


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), share=st.floats(0.0, 1.0))
def test_a_scan_missing_obstacles_is_the_scan_of_the_world_without_them(seed, share):
    """``scan(world, pose, missing=m)`` reads, bit for bit, what the world built without the flagged obstacles
    reads: rectangles, circles and polygons, from a free pose."""
    from fahp.experiments.generate import generate_world

    rng = np.random.default_rng(seed)
    world = generate_world(int(seed % 50), kind="dense" if seed % 2 else None)
    missing = rng.random(len(world.obstacles)) < share
    reduced = World(world.name, world.bounds, tuple(ob for ob, m in zip(world.obstacles, missing) if not m),
                    world.start, world.goal, world.robot)
    pose = np.array([*world.start[:2], rng.uniform(-math.pi, math.pi)])
    assert np.array_equal(scan(world, pose, missing=missing), scan(reduced, pose))
    assert np.array_equal(scan(world, pose, missing=np.zeros(len(world.obstacles), bool)), scan(world, pose))


def test_a_missing_mask_of_the_wrong_size_is_refused():
    w = World("box", (0, 0, 10, 10), (Rect(4.0, 4.0, 1.0, 2.0),), (1.0, 5.0, 0.0), (8.0, 5.0))
    with pytest.raises(ValueError, match="one flag per obstacle"):
        scan(w, (1.0, 5.0, 0.0), missing=[True, False])
