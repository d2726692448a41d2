"""The predictive FAHP's tracking: clusters, association, constant-velocity estimates, the clearance of a move
from where the movers will be."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fahp.model import TRACK_GAP as GAP
from fahp.planners.movers import Tracks, clusters, move_clearance, predicted_clearance
from fahp.planners.subgoal import Planner
from fahp.sim.robot import LRF, UnicycleLimits


def arc(cx, cy, r=0.3, n=9):
    a = np.linspace(-0.8, 0.8, n) + math.pi
    return np.column_stack((cx + r * np.cos(a), cy + r * np.sin(a)))


def test_clusters_cut_at_the_gap_and_drop_walls():
    wall = np.column_stack((np.full(40, 2.0), np.linspace(-2, 2, 40)))  # 4 m long: no person
    hits = np.vstack([arc(1.0, 1.0), wall, arc(1.0, -1.5)])
    parts = clusters(hits)
    assert len(parts) == 2 and all(len(p) == 9 for p in parts)
    assert clusters(np.zeros((0, 2))) == []
    two = np.array([[0.0, 0.0], [GAP * 0.99, 0.0], [GAP * 0.99 + GAP, 0.0]])
    assert [len(p) for p in clusters(two)] == [2, 1]


def test_tracks_estimate_a_constant_velocity():
    tracks = Tracks()
    tracks.update(0.0, np.vstack([arc(1.0, 1.0), arc(1.5, -1.0)]))
    assert tracks.moving() == []  # a new cluster has no velocity yet
    tracks.update(0.5, np.vstack([arc(1.0, 1.0 + 0.5), arc(1.5, -1.0)]))  # the first walks at 1 m/s in y
    (pts, v), = tracks.moving()
    np.testing.assert_allclose(v, [0.0, 1.0], atol=1e-12)
    assert np.allclose(pts.mean(axis=0), arc(1.0, 1.5).mean(axis=0))
    tracks.update(1.0, arc(5.0, 5.0))  # too far for anyone to have walked in 0.5 s: a new track
    assert tracks.moving() == []
    tracks.update(None, arc(5.0, 5.0))  # no clock, no velocity
    assert tracks.moving() == []


def test_predicted_clearance_hand_computed():
    limits = UnicycleLimits()  # 0.5 m/s, 1.5 rad/s
    lrf = LRF(3, math.pi)      # beams at -90, 0, +90 degrees
    pose = np.zeros(3)
    # a point 1.5 m ahead walking towards the robot at 0.5 m/s: straight ahead the gap closes at 1 m/s over the
    # 2 s drive of 1 m, so they meet; the move to the left (turn 1.047 s, then drive) passes it by
    mover = [(np.array([[1.5, 0.0]]), np.array([-0.5, 0.0]))]
    d = predicted_clearance(pose, lrf, 1.0, limits, mover, 9.0)
    assert d[1] == pytest.approx(0.0, abs=1e-12)
    # left: during the turn the point comes to 1.5 - 0.5 * pi / 3 = 0.976 m; then the robot drives +y at 0.5
    # while the point goes -x at 0.5: relative start (0.976, 0), rate (-0.5, -0.5), least |.| at t = 0.976 s
    x = 1.5 - 0.5 * (math.pi / 2) / 1.5
    assert d[2] == pytest.approx(math.hypot(x - 0.5 * x, -0.5 * x), abs=1e-9)
    assert move_clearance(pose, (1.0, 0.0), limits, mover, 9.0) == pytest.approx(0.0, abs=1e-12)
    assert predicted_clearance(pose, lrf, 1.0, limits, [], 9.0).tolist() == [9.0, 9.0, 9.0]


@settings(max_examples=40, deadline=None)
@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(-1.5, 1.5), st.floats(-1.5, 1.5), st.floats(-math.pi, math.pi))
def test_move_clearance_against_sampling(px, py, vx, vy, heading):
    limits = UnicycleLimits()
    pose = np.array([0.0, 0.0, 0.0])
    end = (1.2 * math.cos(heading), 1.2 * math.sin(heading))
    mover = [(np.array([[px, py]]), np.array([vx, vy]))]
    got = move_clearance(pose, end, limits, mover, 99.0)
    turn = abs(heading) / limits.omega_max
    ts = np.linspace(0.0, turn + 1.2 / limits.v_max, 20001)
    s = np.clip((ts - turn) * limits.v_max, 0.0, 1.2)
    robot = np.column_stack((s * math.cos(heading), s * math.sin(heading)))
    person = np.array([px, py]) + ts[:, None] * np.array([vx, vy])
    assert got == pytest.approx(np.hypot(*(person - robot).T).min(), abs=2e-3)


def test_the_predictive_planner_needs_sensing():
    with pytest.raises(ValueError, match="prediction tracks the scans"):
        Planner(feasibility="oracle", predict=True)
    assert Planner(predict=True).predict and not Planner().predict
