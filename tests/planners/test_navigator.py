"""The decision API for a real robot: LaserScan-shaped input (REP 117), any scanner, one decision path."""

import math
from types import SimpleNamespace as NS

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fahp import model
from fahp.bags import record
from fahp.experiments.factory import load_factory
from fahp.planners import registry
from fahp.planners.navigator import (
    Navigator,
    Scan,
    pose_from_msg,
    pose_from_odometry,
    quaternion_from_yaw,
    yaw_from_quaternion,
)
from fahp.planners.subgoal import Planner


def laser_msg(ranges, angle_min=-math.pi / 2, inc=None, range_min=0.0, range_max=2.0, sec=1, nanosec=0):
    ranges = np.asarray(ranges, dtype=np.float32)
    inc = math.pi / (len(ranges) - 1) if inc is None else inc
    return NS(header=NS(stamp=NS(sec=sec, nanosec=nanosec), frame_id="laser"), angle_min=angle_min,
              angle_increment=inc, range_min=range_min, range_max=range_max, ranges=ranges)


def pose_msg(x, y, yaw):
    qx, qy, qz, qw = quaternion_from_yaw(yaw)
    return NS(pose=NS(pose=NS(position=NS(x=x, y=y, z=0.0), orientation=NS(x=qx, y=qy, z=qz, w=qw))))


def test_rep117_readings_hand_computed():
    s = Scan.from_msg(laser_msg([np.inf, -np.inf, np.nan, 0.01, 30.0, 10.0, 1.2, 0.5],
                                range_min=0.05, range_max=25.0))
    r, valid = s.readings(2.0)
    # +inf: no return -> free to r_s; -inf: too close -> an echo at range_min; nan, below range_min and beyond
    # range_max: invalid; a valid reading beyond r_s reads r_s.
    np.testing.assert_array_equal(valid, [True, True, False, False, False, True, True, True])
    np.testing.assert_allclose(r, [2.0, 0.05, 2.0, 2.0, 2.0, 2.0, np.float32(1.2), 0.5])
    assert s.stamp == 1.0 and s.beams == 8


def test_invalid_beams_are_refused_and_leave_no_hit():
    ranges = np.full(181, np.inf)
    ranges[80:101] = np.nan  # straight ahead: no valid reading
    nav = Navigator(Planner.from_weights([1.0, 0.0, 0.0]))
    cmd = nav.decide(laser_msg(ranges), (0.0, 0.0, 0.0), (20.0, 0.0))
    ev = cmd.evaluation
    assert set(ev.refused[80:101]) == {"invalid"} and (ev.refused[:80] == "").all()
    assert ev.choice in (79, 101)  # the nearest valid beam to the target, which is dead ahead
    assert len(nav._run.memory.points) == 0  # no echo was remembered
    ranges[90] = -np.inf  # something touching the laser: every move is blocked
    ranges[80:90] = np.inf
    touching = laser_msg(ranges, range_min=0.05)
    assert Navigator("fahp").decide(touching, (0.0, 0.0, 0.0), (20.0, 0.0)).status == "blocked"


def test_a_far_seeing_scanner_is_read_at_r_s():
    ranges = np.full(181, 10.0)  # a wall 10 m away all round, a 25 m scanner
    nav = Navigator("fahp")
    ev = nav.decide(laser_msg(ranges, range_max=25.0), (0.0, 0.0, 0.0), (20.0, 5.0)).evaluation
    assert nav.planner.r_s == model.R_S and nav.sensor.range == 25.0
    assert ev.free.all() and ev.ranges.max() == model.R_S and len(nav._run.memory.points) == 0
    near = Navigator("fahp").decide(laser_msg(np.full(181, 1.0), range_max=25.0), (0.0, 0.0, 0.0), (20.0, 5.0))
    assert near.status == "blocked"  # a wall 1 m away all round leaves no candidate at 1.67 m
    own = Navigator(Planner("fahp", r_s=1.5)).decide(laser_msg(ranges, range_max=25.0), (0, 0, 0), (20, 5))
    assert own.evaluation.reach < 1.5


def test_an_asymmetric_field_places_the_candidates_on_its_beams():
    """200 beams from -0.5 rad in steps of 0.01 rad; distance alone picks the beam pointing at a far target."""
    nav = Navigator(Planner.from_weights([1.0, 0.0, 0.0]))
    ranges = np.full(200, np.inf)
    bearing = 0.7
    ev = nav.decide(laser_msg(ranges, angle_min=-0.5, inc=0.01), (1.0, 2.0, 0.4),
                    (1.0 + 50 * math.cos(0.4 + bearing), 2.0 + 50 * math.sin(0.4 + bearing))).evaluation
    np.testing.assert_allclose(nav.sensor.relative_angles, -0.5 + 0.01 * np.arange(200), atol=1e-12)
    assert ev.choice == 120  # -0.5 + 0.01 * 120 = 0.7
    # The same scanner sweeping clockwise (negative increment, ranges reversed) decides the same.
    nav2 = Navigator(Planner.from_weights([1.0, 0.0, 0.0]))
    ev2 = nav2.decide(laser_msg(ranges, angle_min=-0.5 + 0.01 * 199, inc=-0.01), (1.0, 2.0, 0.4),
                      (1.0 + 50 * math.cos(0.4 + bearing), 2.0 + 50 * math.sin(0.4 + bearing))).evaluation
    assert ev2.choice == 120


def test_a_later_scan_must_keep_the_sensor_geometry():
    nav = Navigator("fahp")
    nav.decide(laser_msg(np.full(181, np.inf)), (0.0, 0.0, 0.0), (10.0, 0.0))
    with pytest.raises(ValueError, match=r"scan 1: angle_increment .* differs from the sensor's"):
        nav.decide(laser_msg(np.full(181, np.inf), inc=0.017), (0.0, 0.0, 0.0), (10.0, 0.0))
    with pytest.raises(ValueError, match=r"beams 182 differs"):
        nav.decide(laser_msg(np.full(182, np.inf)), (0.0, 0.0, 0.0), (10.0, 0.0))
    with pytest.raises(ValueError, match="range_max"):
        nav.decide(laser_msg(np.full(181, np.inf), range_max=3.0), (0.0, 0.0, 0.0), (10.0, 0.0))


@pytest.mark.parametrize("bad, match", [
    (dict(angle_increment=0.0), "must not be 0"),
    (dict(range_min=2.0, range_max=1.0), "range_min < range_max"),
    (dict(angle_min=float("nan")), "angle_min"),
    (dict(ranges=[1.0]), ">= 2 beams"),
    (dict(ranges=np.ones((3, 3))), "one reading per beam"),
    (dict(angle_increment=0.1, ranges=np.ones(100)), "exceeds a full turn"),
])
def test_bad_scans_raise(bad, match):
    fields = dict(angle_min=-1.0, angle_increment=0.01, range_min=0.0, range_max=2.0, ranges=np.ones(11))
    with pytest.raises(ValueError, match=match):
        Scan(**{**fields, **bad})


def test_message_adapters():
    assert yaw_from_quaternion(*quaternion_from_yaw(0.3)) == pytest.approx(0.3, abs=1e-15)
    assert yaw_from_quaternion(0.0, 0.0, 1.0, 0.0) == pytest.approx(math.pi)
    np.testing.assert_allclose(pose_from_odometry(pose_msg(1.5, -2.0, -2.5)), [1.5, -2.0, -2.5], atol=1e-15)
    stamped = NS(header=NS(frame_id="odom"), pose=pose_msg(3.0, 4.0, 1.0).pose.pose)
    np.testing.assert_allclose(pose_from_msg(stamped), [3.0, 4.0, 1.0], atol=1e-15)
    with pytest.raises(TypeError, match="not a Pose-shaped message"):
        pose_from_msg(NS(x=1))
    bad = pose_msg(0.0, 0.0, 0.0)
    bad.pose.pose.orientation.w = 2.0
    with pytest.raises(ValueError, match="unit quaternion"):
        pose_from_msg(bad)
    with pytest.raises(TypeError, match="not a LaserScan-shaped message"):
        Scan.from_msg(NS(angle_min=0.0))
    # A goal as a PoseStamped and a pose as an Odometry message are taken directly.
    cmd = Navigator("fahp").decide(laser_msg(np.full(181, np.inf)), pose_msg(0.0, 0.0, 0.0),
                                   NS(pose=pose_msg(10.0, 0.0, 0.0).pose.pose))
    assert cmd.kind == "move" and cmd.pose[0] > 1.0


def test_navigator_refuses_what_it_cannot_run():
    with pytest.raises(TypeError, match="sub-goal planner"):
        Navigator("dwa")
    with pytest.raises(ValueError, match="feasibility must be 'sensed'"):
        Navigator(Planner(feasibility="oracle"))
    with pytest.raises(ValueError, match="mount must be"):
        Navigator(mount=(0.0, 0.0))
    with pytest.raises(ValueError, match="goal must be"):
        Navigator().decide(laser_msg(np.full(181, np.inf)), (0.0, 0.0, 0.0), (1.0, 2.0, 3.0, 4.0))


def test_arrival_and_the_turn_then_move_cycle():
    nav = Navigator("fahp")
    free = laser_msg(np.full(181, np.inf))
    assert nav.decide(free, (0.0, 0.0, 0.0), (0.05, 0.0)).status == "reached"
    first = nav.decide(free, (0.0, 0.0, 0.0), (0.0, 10.0))  # the goal to the left: turn to face it first
    assert first.kind == "turn" and first.pose[:2].tolist() == [0.0, 0.0] and first.evaluation is not None
    then = nav.decide(free, first.pose, (0.0, 10.0))  # the scan facing it shows the move clear
    assert then.kind == "move" and then.evaluation is None
    assert then.pose[1] == pytest.approx(first.evaluation.reach)


@settings(max_examples=50, deadline=None)
@given(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi))
def test_mount_offset_round_trip(mx, my, myaw, heading):
    nav = Navigator("fahp", mount=(mx, my, myaw))
    pose = np.array([1.0, -2.0, heading])
    np.testing.assert_allclose(nav.base_pose(nav.laser_pose(pose)), pose, atol=1e-12)
    nav.decide(laser_msg(np.full(181, np.inf)), pose, (30.0, 0.0))
    assert nav.robot.radius == pytest.approx(0.3 + math.hypot(mx, my))
    assert nav.sensor.relative_angles[0] == pytest.approx(-math.pi / 2 + myaw)


@pytest.mark.parametrize("level", ["none", "typical"])
def test_the_navigator_decides_as_the_simulated_planner(level):
    """One decision path: the simulator's percepts fed to a navigator give the run's every evaluation."""
    world = load_factory()
    planner = registry.build("fahp_safe")
    _, cycles = record(world, planner, noise=level, noise_seed=5, max_steps=60)
    # the memory on the run's extent: its grid's origin enters the clearance's last bit
    nav = Navigator(planner, sensor=world.robot.sensor, bounds=world.bounds)
    for c in cycles:
        msg = Scan(float(world.robot.sensor.relative_angles[0]), world.robot.sensor.resolution, 0.0,
                   world.robot.sensor.range, c.ranges)
        cmd = nav.decide(msg, c.estimate, world.goal)
        mine, theirs = cmd.evaluation, c.evaluation
        assert (mine is None) == (theirs is None)
        if theirs is not None:
            assert mine.choice == theirs.choice and np.array_equal(mine.scores, theirs.scores)
            np.testing.assert_array_equal(mine.feasible, theirs.feasible)
        if c.action.__class__.__name__ == "Move":
            np.testing.assert_array_equal(cmd.pose, c.action.poses[-1])


@pytest.mark.parametrize("method, preference", [("ahp", "dist"), ("ahp", "safety"), ("fahp", "dist"),
                                                ("fahp", "safety")])
def test_the_paper_factory_runs_are_the_committed_ones_and_the_navigator_decides_them(method, preference):
    """The factory runs of Figs. 10 and 12 as committed (data/results/navigation_*.json), and a navigator fed
    their percepts commands every one of their moves."""
    import json

    from fahp import paths

    world = load_factory()
    planner = Planner(method, preference)
    result, cycles = record(world, planner)
    committed = json.loads((paths.RESULTS / f"navigation_{method}_{preference}.json").read_text())
    assert result.status == committed["status"] and result.decisions == committed["decisions"]
    np.testing.assert_allclose(result.path, np.array(committed["path"]), atol=1e-8)
    nav = Navigator(planner, sensor=world.robot.sensor, bounds=world.bounds)
    for c in cycles:
        lrf = world.robot.sensor
        cmd = nav.decide(Scan(float(lrf.relative_angles[0]), lrf.resolution, 0.0, lrf.range, c.ranges),
                         c.estimate, world.goal)
        np.testing.assert_array_equal(cmd.pose, c.action.poses[-1])
