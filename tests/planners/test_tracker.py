import numpy as np
import pytest

from fahp.experiments.metrics import min_clearance, resample, steep_turns
from fahp.planners.subgoal import Planner, navigate
from fahp.planners.tracker import execute, unicycle_baseline
from fahp.sim.io import world_from_dict
from fahp.sim.robot import UnicycleLimits

OPEN = world_from_dict({"name": "open", "bounds": [0, 0, 12, 12], "obstacles": [], "start": [1, 1, 0.0], "goal": [10, 9]})
WALL = world_from_dict({"name": "wall", "bounds": [0, 0, 12, 12], "obstacles": [{"rect": [4, 3, 1.0, 6.0]}],
                        "start": [1, 6, 0.0], "goal": [10, 6]})


def test_executed_trajectory_follows_the_plan_and_keeps_clearance():
    plan = navigate(WALL, Planner(method="ahp", rotation="printed", o1="distance", rm=[[1, 4, 6], [1 / 4, 1, 2], [1 / 6, 1 / 2, 1]]))
    assert plan.status == "reached"
    ex = execute(WALL, plan)
    assert ex.status == "reached"
    assert np.hypot(*(ex.path[-1, :2] - WALL.goal)) <= 0.05
    assert min_clearance(WALL, ex.path) >= WALL.robot.radius
    lim = UnicycleLimits()
    assert np.all(ex.v <= lim.v_max + 1e-9) and np.all(np.abs(ex.omega) <= lim.omega_max + 1e-9)
    assert ex.duration > 0 and np.all(np.diff(ex.t) > 0)


def test_baseline_reaches_in_the_open_and_stops_on_its_scan_before_a_wall():
    r = unicycle_baseline(OPEN)
    assert r.status == "reached" and r.planner == "unicycle"
    assert np.hypot(*(r.path[-1, :2] - OPEN.goal)) <= 0.05
    blocked = unicycle_baseline(WALL)
    assert blocked.status == "stopped" and blocked.contact is None
    assert min_clearance(WALL, blocked.path) >= WALL.robot.radius + 0.001
    # It braked to rest within its deceleration limit, short of the wall at x = 4.
    assert 3.4 < blocked.path[-1, 0] < 3.8 and blocked.v[-1] == 0.0
    lim = UnicycleLimits()
    assert np.all(np.diff(blocked.v[-6:]) >= -lim.a_max * 0.05 - 1e-12)


def test_the_protective_stop_sees_only_what_the_lrf_sees():
    # A box behind the robot's start is never in its field of view: driving away from it is no stop.
    behind = world_from_dict({"name": "behind", "bounds": [0, 0, 12, 12], "obstacles": [{"rect": [0.2, 5, 0.5, 2]}],
                              "start": [1.5, 6, 0.0], "goal": [10, 6]})
    assert unicycle_baseline(behind).status == "reached"


def test_resample_keeps_two_metre_subgoal_paths():
    p = np.array([[0, 0], [2, 0], [2, 2], [4, 2]], float)
    np.testing.assert_allclose(resample(p, 2.0), p)
    assert steep_turns(p, 30, spacing=2.0) == 2  # the two right angles, at the 2 m points


def test_bad_plan_raises():
    with pytest.raises(ValueError, match="at least two poses"):
        execute(OPEN, np.zeros((1, 3)))
    with pytest.raises(ValueError, match="spacing"):
        resample([[0, 0], [1, 1]], 0)
