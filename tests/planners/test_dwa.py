"""Tests of fahp.planners.dwa: the Dynamic Window Approach baseline (Fox, Burgard & Thrun 1997)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fahp.planners.dwa as dwa_mod
from fahp.angles import wrap_angle
from fahp.experiments.metrics import min_clearance
from fahp.planners import _kernels as K
from fahp.planners._kernels import rollout_reference as rollout
from fahp.planners.dwa import (
    DWA,
    braking_command,
    dynamic_window,
    evaluate_window,
    window_samples,
)
from fahp.planners.memory import PointMap, hit_points
from fahp.sim.clearance import clearance
from fahp.sim.loop import run
from fahp.sim.lrf import scan
from fahp.sim.result import NavigationResult
from fahp.sim.robot import LRF, Robot, UnicycleLimits
from fahp.sim.shapes import Circle, Rect, World
from tests.pointsets import brute_distance, wall_points

LIM = UnicycleLimits()
ROBOT = Robot(0.3, LRF(range=2.0))

OPEN = World("open", (0, 0, 8, 8), (), (1, 1, 0), (6, 5), ROBOT)
SINGLE = World("single", (0, 0, 10, 5), (Circle(5, 2.5, 0.6),), (1, 2.5, 0), (9, 2.5), ROBOT)
# A box squarely across the straight line (its top 0.2 m above it).
BOX = World("box", (0, 0, 10, 5), (Rect(4.5, 0.8, 1.0, 1.9),), (1, 2.5, 0), (9, 2.5), ROBOT)
# A corridor open on the left and closed on the right; the goal lies beyond the end wall.
DEAD_END = World(
    "dead_end", (0, 0, 9, 6),
    (Rect(1.5, 1.6, 5, 0.4), Rect(1.5, 4.0, 5, 0.4), Rect(6.5, 1.6, 0.4, 2.8)),
    (0.8, 3, 0), (8.3, 3), ROBOT,
)


def simulate_dwa(world, dwa=DWA()):
    return run(world, dwa)


@pytest.fixture(scope="module")
def open_run():
    return simulate_dwa(OPEN)


@pytest.fixture(scope="module")
def single_run():
    return simulate_dwa(SINGLE)


@pytest.fixture(scope="module")
def dead_run():
    return simulate_dwa(DEAD_END, DWA(stall_time=4.0))


def assert_limits(tr, lim=LIM, dt=0.1):
    v, w = tr.v, tr.omega
    tol = 1e-12
    assert np.all(v >= 0) and np.all(v <= lim.v_max + tol)
    assert np.all(np.abs(w) <= lim.omega_max + tol)
    assert np.all(np.abs(np.diff(v)) <= lim.a_max * dt + tol)
    assert np.all(np.abs(np.diff(w)) <= lim.alpha_max * dt + tol)


def assert_path_follows_commands(tr, dt=0.1):
    """Every executed step is the exact unicycle arc of its command."""
    p = tr.path
    for k in range(len(tr.v) - 1):
        nxt = rollout(p[k], [[tr.v[k + 1]]], [[tr.omega[k + 1]]], dt)[0, -1]
        assert np.allclose(nxt[:2], p[k + 1, :2], atol=1e-9)
        assert abs(wrap_angle(nxt[2] - p[k + 1, 2])) < 1e-9


# ---------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------


def test_defaults():
    d = DWA()
    assert (d.dt, d.horizon, d.v_samples, d.omega_samples) == (0.1, 3.0, 15, 21)
    assert (d.heading, d.clearance, d.velocity) == (2.0, 0.2, 0.2)
    assert d.horizon_steps == 30
    # 0.5 m/s at 0.05 m/s per step: 10 braking steps after the executed one.
    assert d.brake_steps(UnicycleLimits()) == 11


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"dt": 0}, "dt"),
        ({"dt": -0.1}, "dt"),
        ({"dt": float("nan")}, "dt"),
        ({"dt": "0.1"}, "dt"),
        ({"dt": True}, "dt"),
        ({"horizon": 0.05}, "horizon"),
        ({"horizon": float("inf")}, "horizon"),
        ({"v_samples": 1}, "v_samples"),
        ({"v_samples": 15.0}, "v_samples"),
        ({"v_samples": True}, "v_samples"),
        ({"omega_samples": 0}, "omega_samples"),
        ({"heading": -1.0}, "heading"),
        ({"clearance": float("nan")}, "clearance"),
        ({"velocity": -0.2}, "velocity"),
        ({"heading": 0.0, "clearance": 0.0, "velocity": 0.0}, "heading, clearance and velocity"),
        ({"clearance_cap": 0.0}, "clearance_cap"),
        ({"goal_tolerance": -0.1}, "goal_tolerance"),
        ({"max_steps": 0}, "max_steps"),
        ({"max_steps": 1.5}, "max_steps"),
        ({"margin": -0.01}, "margin"),
        ({"stall_time": 0.0}, "stall_time"),
        ({"min_progress": 0.0}, "min_progress"),
        ({"smoothing": 1}, "smoothing"),
    ],
)
def test_validation_names_the_field(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}"):
        DWA(**kwargs)


def test_numpy_numbers_are_accepted():
    d = DWA(dt=np.float64(0.1), v_samples=np.int64(7), smoothing=np.bool_(False))
    assert type(d.dt) is float and type(d.v_samples) is int and d.smoothing is False


def test_margin_must_cover_the_motion_between_samples():
    """margin >= v_max dt / 2 of the robot that runs it (0.025 m for the default robot)."""
    with pytest.raises(ValueError, match="^margin must be >= v_max"):
        run(OPEN, DWA(margin=0.02))
    DWA(margin=0.02).check(Robot(0.3, LRF(range=2.0), UnicycleLimits(v_max=0.3)))


# ---------------------------------------------------------------------------
# Dynamic window, kinematics, sensing
# ---------------------------------------------------------------------------


def test_dynamic_window_hand_cases():
    # Inside the limits: +- a_max dt = 0.05 m/s and +- alpha_max dt = 0.3 rad/s.
    assert dynamic_window(0.3, 0.2, LIM, 0.1) == pytest.approx((0.25, 0.35, -0.1, 0.5))
    # Clipped by v >= 0, omega_max and v_max.
    assert dynamic_window(0.02, 1.4, LIM, 0.1) == pytest.approx((0.0, 0.07, 1.1, 1.5))
    assert dynamic_window(0.5, -1.5, LIM, 0.1) == pytest.approx((0.45, 0.5, -1.5, -1.2))
    assert dynamic_window(0.0, 0.0, LIM, 0.1) == pytest.approx((0.0, 0.05, -0.3, 0.3))
    lim = UnicycleLimits(v_max=1.0, omega_max=2.0, a_max=2.0, alpha_max=1.0)
    assert dynamic_window(0.5, 0.0, lim, 0.25) == pytest.approx((0.0, 1.0, -0.25, 0.25))


def test_braking_command():
    assert braking_command(0.3, 1.0, LIM, 0.1) == pytest.approx((0.25, 0.7))
    assert braking_command(0.03, -0.2, LIM, 0.1) == pytest.approx((0.0, 0.0))
    assert braking_command(0.3, -1.0, LIM, 0.1) == pytest.approx((0.25, -0.7))


@pytest.mark.parametrize("v, w", [(0.0, 0.0), (0.3, 0.2), (0.02, 0.1), (0.5, -1.5), (0.1, 1.45)])
def test_window_samples_span_the_window_and_hold_the_brake(v, w):
    d = DWA()
    vs, ws = window_samples(d, LIM, v, w)
    v_lo, v_hi, w_lo, w_hi = dynamic_window(v, w, LIM, 0.1)
    assert vs.shape == (15,) and ws.shape == (21,)
    assert vs[0] == pytest.approx(v_lo) and vs[-1] == pytest.approx(v_hi)
    assert np.all(np.diff(vs) > 0) and np.all(np.diff(ws) > 0)
    assert ws.min() >= w_lo - 1e-12 and ws.max() <= w_hi + 1e-12
    v_b, w_b = braking_command(v, w, LIM, 0.1)
    assert vs[0] == pytest.approx(v_b, abs=1e-15) and np.any(ws == w_b)


def test_rollout_straight_and_circle():
    p = rollout([1.0, 2.0, 0.5], [[0.4] * 10], [[0.0] * 10], 0.1)[0]
    assert np.allclose(p[:, 0], 1 + 0.4 * 0.1 * np.arange(11) * math.cos(0.5))
    assert np.allclose(p[:, 1], 2 + 0.4 * 0.1 * np.arange(11) * math.sin(0.5))
    v, w = 0.5, 1.0  # turning radius 0.5 m about (0, 0.5)
    p = rollout([0.0, 0.0, 0.0], [[v] * 40], [[w] * 40], 0.1)[0]
    assert np.allclose(np.hypot(p[:, 0], p[:, 1] - 0.5), 0.5, atol=1e-12)
    assert np.allclose(p[:, 2], w * 0.1 * np.arange(41))
    # Exact: four sub-steps give the same pose as one step.
    one = rollout([0.3, -0.2, 1.0], [[0.45]], [[-1.2]], 0.1)[0, -1]
    four = rollout([0.3, -0.2, 1.0], [[0.45] * 4], [[-1.2] * 4], 0.025)[0, -1]
    assert np.allclose(one, four, atol=1e-14)


def test_held_closed_form_matches_rollout():
    rng = np.random.default_rng(3)
    v, w = rng.uniform(0, 0.5, 40), rng.uniform(-1.5, 1.5, 40)
    w[:3] = [0.0, 1e-12, -1e-9]
    pose = np.array([2.0, -1.0, 2.5])
    held = K.held_reference(pose, v, w, 30, 0.1)
    ref = rollout(pose, v[:, None], np.broadcast_to(w[:, None], (40, 30)), 0.1)
    assert np.allclose(held, ref, atol=1e-12)


def test_hit_points_lie_on_surfaces():
    pose = np.array([3.5, 1.0, 0.0])
    pts = hit_points(pose, scan(SINGLE, pose), SINGLE.robot.sensor)
    # The circle 0.9 m ahead and the wall y = 0 m on the right are in range;
    # one point per beam that hits something.
    ranges = scan(SINGLE, pose)
    assert len(pts) == np.count_nonzero(ranges < 2.0) > 100
    assert np.allclose(clearance(SINGLE, pts), 0.0, atol=1e-9)
    assert np.any(np.abs(pts[:, 1]) < 1e-9) and np.any(np.hypot(pts[:, 0] - 5, pts[:, 1] - 2.5) < 0.6 + 1e-9)
    # Nothing behind the robot is seen.
    assert np.all(pts[:, 0] >= pose[0] - 1e-9)


# ---------------------------------------------------------------------------
# The decision of one cycle
# ---------------------------------------------------------------------------


def reference_window(d: DWA, pose, velocity, goal, points, radius):
    """The whole dynamic window recomputed sample by sample, by brute force."""
    vs, ws = window_samples(d, LIM, *velocity)
    lim, dt = LIM, d.dt
    required = radius + d.margin
    reach = max(d.clearance_cap, lim.v_max**2 / (2 * lim.a_max))
    shape = (vs.size, ws.size)
    dist, free, adm, head = (np.zeros(shape) for _ in range(4))
    for i, v in enumerate(vs):
        for j, w in enumerate(ws):
            held = rollout(pose, [[v] * d.horizon_steps], [[w] * d.horizon_steps], dt)[0]
            dd = brute_distance(points, held[:, :2])
            k = np.arange(len(held))
            hit = (dd < required) & (k >= 1) & ((k - 1) * v * dt <= reach)
            dist[i, j] = v * dt * max(int(np.argmax(hit)) - 1, 0) if hit.any() else np.inf
            vb, wb = [v], [w]
            while vb[-1] > 0 or wb[-1] != 0:
                nb = braking_command(vb[-1], wb[-1], lim, dt)
                vb.append(nb[0])
                wb.append(nb[1])
            tail = rollout(pose, [vb], [wb], dt)[0]
            free[i, j] = np.all(brute_distance(points, tail[1:, :2]) >= required)
            fox = v <= math.sqrt(2 * dist[i, j] * lim.a_max) or i == 0
            adm[i, j] = free[i, j] and fox
            end = tail[-1]
            theta = wrap_angle(math.atan2(goal[1] - end[1], goal[0] - end[0]) - end[2])
            head[i, j] = 1 - abs(theta) / math.pi
    return vs, ws, dist, free.astype(bool), adm.astype(bool), head


@pytest.mark.parametrize(
    "pose, velocity, wall_x",
    [
        ((0.0, 0.0, 0.0), (0.5, 0.0), 1.23),   # wall well ahead: braking is easy
        ((0.0, 0.0, 0.2), (0.3, 0.6), 0.9),    # turning towards a nearer wall
        ((0.0, 0.0, 0.0), (0.05, -0.4), 0.6),  # slow, close
        # Running along a wall at y = 0.42 while turning into it: the held arc
        # hits it soon (Fox's condition binds) although braking would not.
        ((0.0, 0.0, 0.0), (0.5, 1.2), None),
    ],
)
def test_window_hand_case_matches_brute_force(pose, velocity, wall_x):
    d = DWA(smoothing=False)
    pose = np.array(pose)
    goal = np.array([10.0, 0.0])
    pts = wall_points(wall_x) if wall_x is not None else wall_points(0.42, -2.0, 3.0)[:, ::-1]
    win = evaluate_window(d, ROBOT, pose, velocity, goal, pts)
    vs, ws, dist, free, adm, head = reference_window(d, pose, velocity, goal, pts, 0.3)
    assert np.array_equal(win.v, vs) and np.array_equal(win.omega, ws)
    assert np.array_equal(win.brake_free, free)
    assert np.allclose(win.dist, dist, rtol=0, atol=1e-12)
    assert np.array_equal(win.admissible, adm)
    if wall_x is None:
        assert np.any(free & ~adm)
    assert np.allclose(win.heading, head, atol=1e-12)
    assert np.allclose(win.clearance, np.minimum(dist, d.clearance_cap))
    assert np.allclose(win.velocity, vs[:, None] / LIM.v_max * np.ones((1, ws.size)))
    # The objective without sigma: each term divided by its maximum over the
    # admissible samples, weighted 2 / 0.2 / 0.2.
    assert adm.any()
    g = sum(w * t / t[adm].max() for w, t in (
        (2.0, head), (0.2, np.minimum(dist, d.clearance_cap)), (0.2, vs[:, None] / 0.5 * np.ones((1, ws.size)))))
    assert np.allclose(win.score[adm], g[adm]) and np.all(np.isneginf(win.score[~adm]))
    i, j = win.choice
    assert adm[i, j] and g[i, j] == pytest.approx(g[adm].max())
    assert win.command == (vs[i], ws[j])
    # sigma: 3x3 binomial smoothing of G, inadmissible samples counting 0,
    # the grid's edges replicated.
    smooth = evaluate_window(DWA(), ROBOT, pose, velocity, goal, pts)
    gp = np.pad(np.where(adm, g, 0.0), 1, mode="edge")
    k = np.array([1.0, 2.0, 1.0])
    sg = sum(k[a] * k[b] * gp[a:a + adm.shape[0], b:b + adm.shape[1]] for a in range(3) for b in range(3)) / 16
    assert np.allclose(smooth.score[adm], sg[adm]) and np.all(np.isneginf(smooth.score[~adm]))
    i, j = smooth.choice
    assert sg[i, j] == pytest.approx(sg[adm].max())


def test_window_straight_wall_ahead_numbers():
    """Robot at the origin facing +x at 0.5 m/s, a wall of points at x = 1.23."""
    win = evaluate_window(DWA(), ROBOT, np.zeros(3), (0.5, 0.0), (10.0, 0.0), wall_points(1.23))
    j0 = int(np.flatnonzero(win.omega == 0.0)[0])
    # v = 0.5: samples every 0.05 m; the first closer than 0.35 m to x = 1.23
    # is x = 0.9 (sample 18), so dist = 17 * 0.05 = 0.85 m.
    assert win.v[-1] == 0.5 and win.dist[-1, j0] == pytest.approx(0.85)
    # Fox's condition sqrt(2 * 0.85 * 0.5) = 0.92 >= 0.5, and braking from
    # 0.5 m/s covers 0.275 m: admissible; heading straight at the goal = 1.
    assert win.admissible[-1, j0] and win.brake_free[-1, j0]
    assert win.heading[-1, j0] == pytest.approx(1.0)
    assert win.clearance[-1, j0] == pytest.approx(0.85)


def test_window_too_late_to_stop_brakes():
    """A wall 0.55 m ahead at 0.5 m/s: no sample can stop in time; the braking command is returned."""
    win = evaluate_window(DWA(), ROBOT, np.zeros(3), (0.5, 0.0), (10.0, 0.0), wall_points(0.55))
    j0 = int(np.flatnonzero(win.omega == 0.0)[0])
    assert win.dist[-1, j0] == pytest.approx(0.2)
    # Fox's condition fails: sqrt(2 * 0.2 * 0.5) = 0.447 < 0.5.
    assert not win.admissible[-1, j0]
    assert win.choice is None and not win.admissible.any()
    assert win.command == pytest.approx(braking_command(0.5, 0.0, LIM, 0.1))


def test_window_in_the_open_goes_straight_at_full_speed():
    win = evaluate_window(DWA(), ROBOT, np.zeros(3), (0.5, 0.0), (10.0, 0.0), np.zeros((0, 2)))
    assert win.admissible.all() and np.all(np.isinf(win.dist))
    assert win.command == (0.5, 0.0)


def test_window_turns_towards_a_goal_behind():
    win = evaluate_window(DWA(), ROBOT, np.zeros(3), (0.0, 0.0), (-5.0, 0.5), np.zeros((0, 2)))
    assert win.command[1] == pytest.approx(0.3)  # turn left, as fast as the window allows


def test_window_inside_the_margin_admits_only_moves_that_leave_it():
    """A point 0.32 m behind the robot (inside radius + margin = 0.35 m), from rest: driving ahead moves
    away from it and out of the margin, so it is admissible; turning on the spot is not (it stays inside),
    nor is any trajectory that comes nearer than 0.32 m."""
    pts = np.array([[-0.32, 0.0]])
    win = evaluate_window(DWA(), ROBOT, np.zeros(3), (0.0, 0.0), (10.0, 0.0), pts)
    assert win.choice is not None and win.command[0] > 0
    assert not win.admissible[win.v == 0.0].any()  # the first row: v = 0, turning on the spot
    out = win.v * DWA().horizon > 0.03 + 1e-9  # fast enough to get 3 cm away within the horizon
    assert win.admissible[out][:, win.omega == 0.0].all() and not win.admissible[~out][:, win.omega == 0.0].any()


def test_window_inside_the_margin_never_comes_closer():
    """A point 0.32 m ahead: every trajectory moving forwards comes closer to it before it can leave the
    margin, so nothing is admissible and it brakes (the recovery backs it out)."""
    pts = np.array([[0.32, 0.0]])
    win = evaluate_window(DWA(), ROBOT, np.zeros(3), (0.0, 0.0), (10.0, 0.0), pts)
    assert win.choice is None and not win.admissible.any() and win.command == (0.0, 0.0)


def test_window_brakes_when_its_memory_says_it_touches():
    """A point 0.2 m behind (nearer than the 0.3 m radius: a misplaced copy): the memory cannot be trusted
    to lead it out, so nothing is admissible, whichever way it could drive."""
    pts = np.array([[-0.2, 0.0]])
    win = evaluate_window(DWA(), ROBOT, np.zeros(3), (0.0, 0.0), (10.0, 0.0), pts)
    assert win.choice is None and not win.admissible.any()


def test_window_leaving_the_margin_at_speed():
    """At 0.5 m/s, 0.349 m from a point behind it (1 mm inside the margin): driving straight on is
    admissible."""
    pts = np.array([[-0.349, 0.0]])
    win = evaluate_window(DWA(), ROBOT, np.zeros(3), (0.5, 0.0), (10.0, 0.0), pts)
    straight = win.omega == 0.0
    assert win.admissible[-1, straight].all() and win.choice is not None and win.command[0] > 0


def test_pointmap_and_raw_points_decide_alike():
    rng = np.random.default_rng(11)
    pts = np.concatenate([wall_points(1.0, -1.0, 1.0), rng.uniform(-2, 2, (60, 2))])
    pts = pts[np.hypot(pts[:, 0], pts[:, 1]) > 0.36]
    pm = PointMap((-3, -3, 3, 3), 0.35)
    pm.add(pts)
    for _ in range(4):
        pose = np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)])
        vel = (rng.uniform(0, 0.5), rng.uniform(-1.5, 1.5))
        a = evaluate_window(DWA(), ROBOT, pose, vel, (3.0, 1.0), pm)
        b = evaluate_window(DWA(), ROBOT, pose, vel, (3.0, 1.0), pm.points)
        for x, y in zip(a, b):
            assert np.array_equal(np.asarray(x), np.asarray(y))


# ---------------------------------------------------------------------------
# Navigation
# ---------------------------------------------------------------------------


def test_open_world_reaches_goal(open_run):
    assert open_run.status == "reached"
    assert np.hypot(*(open_run.path[-1, :2] - OPEN.goal)) <= 0.1
    straight = math.hypot(5, 4)
    assert straight - 0.1 <= np.hypot(*np.diff(open_run.path[:, :2], axis=0).T).sum() < straight + 1.0
    assert open_run.emergency == 0


def test_velocities_respect_limits_every_step(open_run, single_run, dead_run):
    for tr in (open_run, single_run, dead_run):
        assert_limits(tr)
        assert_path_follows_commands(tr)
        # a timing per decision: one per executed step, and one for a decision that stopped the run
        assert tr.cycle_time.shape == tr.cycle_cpu.shape == (len(tr.v) - 1 + (tr.status == "stalled"),)
        assert tr.v.shape == tr.t.shape == (len(tr.path),)


def test_limits_of_a_different_robot():
    lim = UnicycleLimits(v_max=0.8, omega_max=1.0, a_max=1.0, alpha_max=2.0)
    world = World("offset", (0, 0, 10, 5), (Circle(5, 2.3, 0.6),), (1, 2.5, 0), (9, 2.5), Robot(0.3, LRF(), lim))
    tr = simulate_dwa(world, DWA(dt=0.05, max_steps=600))
    assert tr.status == "reached"
    assert_limits(tr, lim, 0.05)
    assert_path_follows_commands(tr, 0.05)
    assert tr.v.max() == pytest.approx(0.8)
    assert min_clearance(world, tr.path) >= world.robot.radius


def test_goes_around_a_single_obstacle(single_run):
    tr = single_run
    assert tr.status == "reached"
    xy = tr.path[:, :2]
    # The circle sits on the straight line: the robot passes beside it.
    assert np.hypot(xy[:, 0] - 5, xy[:, 1] - 2.5).min() >= 0.6 + 0.3
    assert np.abs(xy[:, 1] - 2.5).max() > 0.5
    assert min_clearance(SINGLE, tr.path) >= SINGLE.robot.radius


def test_goes_around_a_box_across_the_path():
    tr = simulate_dwa(BOX)
    assert tr.status == "reached"
    assert min_clearance(BOX, tr.path) >= BOX.robot.radius
    xy = tr.path[:, :2]
    beside = (xy[:, 0] > 4.5) & (xy[:, 0] < 5.5)
    # Past the box on one side: over the top or through the 0.8 m gap below it.
    assert beside.any()
    assert np.all(xy[beside, 1] >= 2.7 + 0.3) or np.all(xy[beside, 1] <= 0.8 - 0.3)


def test_short_dist_cap_is_a_local_minimum():
    """With dist saturating at 1 m the robot notices the box too late, stops and stays."""
    tr = simulate_dwa(BOX, DWA(clearance_cap=1.0, stall_time=4.0))
    assert tr.status == "stalled"
    assert 4.5 - 0.45 < tr.path[-1, 0] < 4.5 - 0.3
    assert min_clearance(BOX, tr.path) >= BOX.robot.radius


def test_dead_end_stalls_without_collision(dead_run):
    tr = dead_run
    assert tr.status == "stalled"
    assert min_clearance(DEAD_END, tr.path) >= DEAD_END.robot.radius
    end = tr.path[-1]
    assert 6.5 - 0.45 < end[0] < 6.5 - 0.3 and 2.0 + 0.3 < end[1] < 4.0 - 0.3  # at the end wall
    # The last stall_time seconds made no progress towards the goal.
    d = np.hypot(*(tr.path[:, :2] - DEAD_END.goal).T)
    assert d[-41:].min() > d[:-40].min() - 0.1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_never_closer_than_the_radius_in_clutter(seed):
    rng = np.random.default_rng(seed)
    obs = [Circle(*rng.uniform(1.5, 6.5, 2), rng.uniform(0.2, 0.6)) for _ in range(5)]
    obs += [Rect(*rng.uniform(1.5, 6, 2), *rng.uniform(0.3, 1.2, 2)) for _ in range(3)]
    world = None
    while world is None:
        try:
            world = World("clutter", (0, 0, 8, 8), tuple(obs), (0.6, 0.6, rng.uniform(-3, 3)), (7.4, 7.4), ROBOT)
        except ValueError:
            obs.pop()
    tr = simulate_dwa(world, DWA(max_steps=400))  # CollisionError would be raised inside
    assert tr.status in ("reached", "stalled", "max_time")
    assert min_clearance(world, tr.path) >= world.robot.radius
    assert_limits(tr)


def test_collision_guard_raises(monkeypatch):
    """Force the robot into a wall: the executed-step check must catch it."""
    real = dwa_mod.evaluate_window

    def reckless(*args, **kwargs):
        return real(*args, **kwargs)._replace(command=(0.5, 0.0))

    monkeypatch.setattr(dwa_mod, "evaluate_window", reckless)
    world = World("wall", (0, 0, 3, 3), (), (1, 1.5, 0), (0.5, 0.5), ROBOT)
    r = simulate_dwa(world)
    assert r.status == "collision" and r.contact.kind == "wall"
    assert r.path[-1, 0] == pytest.approx(3.0 - ROBOT.radius, abs=1e-8)  # stopped at first contact
    assert len(r.t) == len(r.v) == len(r.path)


def test_deterministic(single_run):
    again = simulate_dwa(SINGLE)
    assert again.status == single_run.status
    assert np.array_equal(again.path, single_run.path)
    assert np.array_equal(again.v, single_run.v) and np.array_equal(again.omega, single_run.omega)


def test_navigate_dwa_result():
    res = run(SINGLE, DWA())
    assert isinstance(res, NavigationResult)
    assert res.planner == "DWA" and res.status == "reached"
    assert res.subgoal_safety.shape == (0,) and res.sm_max == 1.0 and res.decisions == 0
    assert res.path.shape[1] == 3 and np.array_equal(res.path[0], np.array(SINGLE.start))


def test_max_time():
    # the goal 0.5 m behind the robot is within reach of 1 s (0.5 m/s * 1 s + 0.1 m), turning round is not
    back = World("back", (0, 0, 8, 8), (), (4, 4, 3.14159), (4.5, 4), ROBOT)
    tr = simulate_dwa(back, DWA(max_steps=10))
    assert tr.status == "max_steps" and tr.path.shape == (11, 3) and tr.duration == pytest.approx(1.0)
    # OPEN's goal, 6.4 m away, is out of reach within 1 s: no cycle is run
    tr = simulate_dwa(OPEN, DWA(max_steps=10))
    assert tr.status == "max_steps" and tr.path.shape == (1, 3) and tr.duration == 0.0


def test_start_within_tolerance_is_reached():
    world = World("there", (0, 0, 4, 4), (), (2, 2, 0), (2.05, 2), ROBOT)
    tr = simulate_dwa(world)
    assert tr.status == "reached" and tr.path.shape == (1, 3) and tr.v.tolist() == [0.0] and tr.cycle_cpu.size == 0


# ---------------------------------------------------------------------------


def test_executed_arc_is_rollout_bit_for_bit():
    # The executed step's arc is computed on scalars for speed; it must be rollout's, to the bit.
    rng = np.random.default_rng(4)
    for _ in range(500):
        pose = np.array([rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-np.pi, np.pi)])
        v = float(rng.choice([0.0, rng.uniform(0, 0.5)]))
        w = float(rng.choice([0.0, -0.0, rng.uniform(-1.5, 1.5)]))
        n = dwa_mod._CHECK_SUBSTEPS
        want = rollout(pose, np.full((1, n), v), np.full((1, n), w), 0.1 / n)[0]
        assert np.array_equal(dwa_mod._executed_arc(pose, v, w, 0.1).view(np.int64), want.view(np.int64))


def test_smoothing_is_ndimage_convolve_bit_for_bit():
    from scipy.ndimage import convolve

    rng = np.random.default_rng(9)
    for shape in ((15, 21), (2, 2), (3, 7)):
        for _ in range(100):
            g = rng.uniform(0, 3, shape) * (rng.uniform(size=shape) > 0.3)
            out = np.empty(shape)
            K.smooth(g, K.KERNEL, out)
            assert np.array_equal(out.view(np.int64), convolve(g, K.KERNEL, mode="nearest").view(np.int64))


def test_scoring_is_the_numpy_formulation_bit_for_bit():
    rng = np.random.default_rng(11)
    bits = lambda a: np.asarray(a, dtype=float).view(np.int64)
    for case in range(400):
        nv, nw = int(rng.integers(2, 16)), int(rng.integers(2, 22))
        k, n_h = nv * nw, 30
        vf = np.repeat(np.sort(rng.uniform(0, 0.5, nv)), nw)
        vf[: nw * int(rng.integers(0, 2))] = 0.0
        first = rng.integers(0, n_h + 1, k)
        brake_free = rng.uniform(size=k) > rng.choice([0.0, 0.3, 1.0])
        # bearings and end headings on and around the wrap's edges (+-pi, multiples of 2 pi)
        bearing = rng.choice([np.pi, -np.pi, 0.0, -0.0, 2 * np.pi]) * (rng.uniform(size=k) > 0.5) + rng.normal(0, 2, k)
        th_end = rng.choice([-3 * np.pi, np.pi, 0.0]) + rng.normal(0, 1e-15 if case % 3 else 3, nw)
        weights = tuple(float(rng.choice([0.0, 0.2, 2.0, rng.uniform(0, 3)])) for _ in range(3))
        args = (vf, nw, 0.1, n_h, first, brake_free, vf[0], float(rng.uniform(0.2, 2)), bearing, th_end,
                float(rng.choice([1.5, 0.05])), 0.5, weights, bool(case % 2))
        dist, heading, clear, vel, g, score = (np.empty(k) for _ in range(6))
        admissible = np.empty(k, dtype=bool)
        best = K.window_score(*args, K.KERNEL, dist, admissible, heading, clear, vel, g, score)
        want = K.window_score_reference(*args)
        assert best == want[0]
        for got, expected in zip((dist, admissible, heading, clear, vel), want[1:6]):
            assert np.array_equal(bits(got), bits(expected))
        if best >= 0:
            assert np.array_equal(bits(score), bits(want[6]))


@pytest.mark.parametrize("pose", [(np.nan, 1.0, 0.0), (1.0, np.inf, 0.0), (1.0, 1.0, np.nan)])
def test_window_refuses_a_non_finite_pose(pose):
    """Also when every sample would lie in the certified ball (no obstacle point anywhere near)."""
    for points in (np.zeros((0, 2)), np.array([[50.0, 50.0]])):
        with pytest.raises(ValueError, match="must be finite"):  # the position by the memory's query
            evaluate_window(DWA(), ROBOT, pose, (0.2, 0.0), (5.0, 5.0), points)


def test_window_skip_only_skips_samples_inside_the_certified_ball():
    """The compiled loop does not compute a held sample whose arc length |v| t is below its `inside`
    radius; each such sample, computed as the loop would, passes the ball test it skips (large
    coordinates and the negative speeds of a negative current speed included)."""
    rng = np.random.default_rng(12)
    d = DWA()
    for case in range(200):
        px, py = float(rng.choice([1.0, 1e3, 1e6])) * rng.uniform(-1, 1, 2)
        th = float(rng.uniform(-np.pi, np.pi))
        v0, w0 = float(rng.uniform(-0.6, 0.5)), float(rng.uniform(-1.0, 1.0))
        geo = dwa_mod._window_geometry(d, LIM, v0, w0, math.copysign(1.0, v0), math.copysign(1.0, w0))
        free2 = float(rng.uniform(0.0, 2.0)) ** 2
        inside = math.sqrt(free2) * (1.0 - 1e-9) - 1e-12 * (1.0 + abs(px) + abs(py) + geo.reach)  # as in the loop
        ang = th + geo.half
        nw = geo.ws.size
        for k in range(geo.vf.size):
            v, j = geo.vf[k], k % nw
            c = v * geo.t * geo.sinc[j]
            dx, dy = (px + c * np.cos(ang[j])) - px, (py + c * np.sin(ang[j])) - py
            skipped = abs(v) * geo.t < inside
            assert np.all(dx[skipped] * dx[skipped] + dy[skipped] * dy[skipped] <= free2)


@pytest.mark.parametrize("velocity", [(-0.1, 0.0), (np.nan, 0.0), (0.2, np.inf), (-1e-12, 0.3)])
def test_window_refuses_a_negative_or_non_finite_velocity(velocity):
    """The robot does not reverse (the dynamic window starts at v >= 0); a negative speed is refused."""
    with pytest.raises(ValueError, match="velocity must be"):
        evaluate_window(DWA(), ROBOT, (0.0, 0.0, 0.0), velocity, (5.0, 5.0), wall_points(1.0))


def _numpy_geometry(d, lim, v0, w0):
    """The numpy formulation of ``dwa._window_geometry``: the window's samples, and the omega tables'
    reference (:func:`fahp.planners._kernels.omega_tables_reference`)."""
    vs, ws = dwa_mod.window_samples(d, lim, v0, w0)
    t = np.arange(d.horizon_steps + 1) * d.dt
    nb = d.brake_steps(lim)
    half, sinc, brake_th, brake_half, brake_sinc = K.omega_tables_reference(ws, t, lim.alpha_max, d.dt, nb)
    return dict(half=half, t=t[1:], sinc=sinc, brake_th=brake_th, brake_half=brake_half,
                brake_dv=np.arange(nb) * lim.a_max * d.dt, brake_sinc=brake_sinc, vf=np.repeat(vs, ws.size),
                wf=np.tile(ws, vs.size))


def test_window_geometry_is_the_numpy_formulation_bit_for_bit():
    """Yaw rates at, near and across zero (the sign and the sinc's 0/0), at the limits, and other limits."""
    rng = np.random.default_rng(13)
    bits = lambda a: np.asarray(a, dtype=float).view(np.int64)
    dwas = [(DWA(), LIM), (DWA(horizon=2.0, omega_samples=8, margin=0.06),
                           UnicycleLimits(v_max=1.2, omega_max=2.5, a_max=0.7, alpha_max=4.0))]
    for case in range(300):
        d, lim = dwas[case % 2]
        v0 = float(rng.choice([0.0, lim.v_max, rng.uniform(0, lim.v_max)]))
        w0 = float(rng.choice([0.0, -0.0, 1e-300, -lim.omega_max, lim.omega_max, rng.normal(0, 0.5)]))
        geo = dwa_mod._window_geometry.__wrapped__(d, lim, v0, w0, math.copysign(1.0, v0), math.copysign(1.0, w0))
        want = _numpy_geometry(d, lim, v0, w0)
        for name, expected in want.items():
            assert np.array_equal(bits(getattr(geo, name)), bits(expected)), (case, name)
