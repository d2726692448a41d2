"""Tests of fahp.planners.frames: rigid motions, the local planner in the odometry frame, and its re-anchoring."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fahp.planners import frames
from fahp.planners.dwa import DWA
from fahp.planners.frames import ANCHOR, LocalFrame, Rigid
from fahp.planners.memory import PointMap
from fahp.planners.route import RoutePlanner, route_planner
from fahp.sim.loop import Move, Percept, Task, known_map, run
from fahp.sim.shapes import Rect, World

coord = st.floats(-50, 50, allow_nan=False)
angle = st.floats(-math.pi, math.pi, allow_nan=False, exclude_max=True)
poses = st.tuples(coord, coord, angle).map(np.array)


@given(poses, poses, st.lists(st.tuples(coord, coord), min_size=1, max_size=5))
def test_a_rigid_motion_carries_a_onto_b_keeps_distances_and_undoes(a, b, pts):
    t = Rigid.between(a, b)
    assert np.allclose(t.poses(a)[:2], b[:2], atol=1e-9)
    assert abs(math.remainder(t.poses(a)[2] - b[2], 2 * math.pi)) < 1e-9
    p = np.array(pts)
    q = t.points(p)
    assert np.allclose(np.hypot(*(q - b[:2]).T), np.hypot(*(p - a[:2]).T), atol=1e-9)  # distances kept
    assert np.allclose(t.inverse().points(q), p, atol=1e-9)
    assert np.allclose(t.then(t.inverse()).points(p), p, atol=1e-9)
    u = Rigid.between(b, a)
    assert np.allclose(t.then(u).points(p), p, atol=1e-8)


def test_a_quarter_turn_by_hand():
    t = Rigid(1.0, 2.0, math.pi / 2)
    assert np.allclose(t.points([1.0, 0.0]), [1.0, 3.0])
    assert np.allclose(t.poses([[0.0, 1.0, math.pi / 2]]), [[0.0, 2.0, -math.pi]])


def test_a_moved_memory_answers_as_before_about_the_moved_robot():
    """A change of coordinates of the memory: every distance from the moved robot is the one from the robot,
    and a point carried off the bounds is forgotten."""
    rng = np.random.default_rng(3)
    pm = PointMap((0, 0, 10, 10), 0.3)
    pts = rng.uniform(1, 9, (300, 2))
    pm.add(pts)
    t = Rigid(0.4, -0.3, 0.1)
    moved = pm.moved(t.points)
    q = rng.uniform(2, 8, (50, 2))
    assert np.allclose(moved.distance(t.points(q)), pm.distance(q), atol=1e-9)
    assert len(pm.moved(Rigid(9.5, 0.0, 0.0).points).points) == np.sum(pm.points[:, 0] <= 0.5)


def world():
    """A 10 x 20 hall: stations on the map, an unknown box squarely on the way."""
    obs = (Rect(7.0, 8.0, 2.0, 3.0, kind="station"), Rect(4.0, 9.0, 2.0, 1.0, kind="box"),
           Rect(1.0, 13.0, 2.5, 1.0, kind="station"))
    return World("box", (0, 0, 10, 20), obs, (5.0, 18.0, -np.pi / 2), (5.0, 2.0))


@pytest.mark.parametrize("local", [route_planner("fahp"), DWA(clearing=True, recovery=True)], ids=["fahp", "dwa"])
def test_without_noise_the_odometry_frame_is_the_map_bit_for_bit(local):
    w = world()
    a = run(w, RoutePlanner(local, frame="odom", max_steps=2000))
    b = run(w, RoutePlanner(local, frame="map", max_steps=2000))
    assert a.status == b.status and np.array_equal(a.path, b.path)


@pytest.mark.parametrize("local", [route_planner("fahp"), DWA(clearing=True, recovery=True)], ids=["fahp", "dwa"])
def test_under_noise_the_frames_differ_and_a_seed_repeats(local):
    w = world()
    odom = [run(w, RoutePlanner(local, max_steps=2000), noise="typical", noise_seed=4) for _ in range(2)]
    mapped = run(w, RoutePlanner(local, frame="map", max_steps=2000), noise="typical", noise_seed=4)
    assert np.array_equal(odom[0].path, odom[1].path)
    assert not np.array_equal(odom[0].path, mapped.path)


class _Echo:
    """A local planner's mind that records what it is given and moves 0.1 m ahead in its own coordinates."""

    def __init__(self, task):
        self.task, self.goal, self.seen, self.reframes = task, task.goal, [], 0
        self.memory = PointMap(task.bounds, 0.3)

    def decide(self, percept):
        self.seen.append(percept.pose.copy())
        p = percept.pose
        return Move(np.array([[p[0] + 0.1 * math.cos(p[2]), p[1] + 0.1 * math.sin(p[2]), p[2]]]))

    def reframe(self, rigid):
        self.reframes += 1
        self.memory = self.memory.moved(rigid.points)
        self.goal = rigid.points(self.goal)


def test_the_local_planner_sees_its_odometry_and_its_move_comes_back_on_the_map():
    w = world()
    task = Task(np.array(w.start), np.array(w.goal), w.robot, w.bounds, known_map(w))
    frame = LocalFrame(task, _Echo)
    pose, odom = np.array([5.0, 5.0, 0.2]), np.array([5.3, 4.9, 0.25])  # 0.32 m and 0.05 rad apart
    move = frame.decide(Percept(0, pose, None, 10, odom))
    inner = frame.mind
    assert np.array_equal(inner.seen[0], odom)  # within ANCHOR: the local coordinates are the odometry's
    assert inner.task.bounds[0] < w.bounds[0]  # sized for a drifting frame
    assert np.allclose(move.poses[0], [5.0 + 0.1 * math.cos(0.2), 5.0 + 0.1 * math.sin(0.2), 0.2])  # from the map pose
    assert np.allclose(np.hypot(*(inner.goal - odom[:2])), np.hypot(*(np.array(w.goal) - pose[:2])))
    # The odometry drifts 2 m away: the local coordinates are moved back onto the map estimate, once.
    far = odom + np.array([2.0, 0.0, 0.0])
    frame.decide(Percept(1, pose, None, 9, far))
    assert inner.reframes == 1 and np.allclose(inner.seen[1], pose)
    frame.decide(Percept(2, pose, None, 8, far + np.array([0.1, 0.0, 0.0])))
    assert inner.reframes == 1 and np.hypot(*(inner.seen[2][:2] - pose[:2])) == pytest.approx(0.1)
    assert ANCHOR < 2.0 and frames.FRAMES == ("odom", "map")


def test_without_an_odometry_pose_the_local_planner_runs_on_the_map():
    w = world()
    task = Task(np.array(w.start), np.array(w.goal), w.robot, w.bounds, known_map(w))
    frame = LocalFrame(task, _Echo)
    pose = np.array([5.0, 5.0, 0.2])
    move = frame.decide(Percept(0, pose, None, 10))
    assert frame.mind.task is task and np.array_equal(frame.mind.seen[0], pose)
    assert np.allclose(move.poses[0, :2], pose[:2] + 0.1 * np.array([math.cos(0.2), math.sin(0.2)]))


@pytest.mark.parametrize("local", [route_planner("fahp"), DWA(clearing=True, recovery=True)], ids=["fahp", "dwa"])
def test_a_drifting_odometry_re_anchors_and_the_run_still_arrives(local, monkeypatch):
    """A wheel mismatch of 0.1 rad/m and a 30 % turn bias carry the odometry frame metres off the map: the
    local coordinates are moved back onto it (counted), and the robot still arrives."""
    anchored, then = [], Rigid.then
    monkeypatch.setattr(Rigid, "then", lambda self, other: anchored.append(other) or then(self, other))
    r = run(world(), RoutePlanner(local, max_steps=2000), noise="typical,drift=0.1,turn_bias=0.3", noise_seed=1)
    assert r.status == "reached" and len(anchored) >= 1


def test_a_bad_frame_is_refused():
    with pytest.raises(ValueError, match="frame must be one of"):
        RoutePlanner(route_planner("fahp"), frame="base_link")
