"""Tests of the recovery behaviours: a sub-goal planner's full look and back-up, the DWA's spin."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fahp.model import RECOVERY_RETRIES
from fahp.planners import registry
from fahp.planners.dwa import DWA
from fahp.planners.subgoal import RECOVERY_TURNS, Planner
from fahp.sim.loop import run
from fahp.sim.shapes import Rect, World


def _pocket(goal=(1.0, 5.0)) -> World:
    """A robot at (5, 5) facing +x into a pocket closed 0.55 m ahead and on both sides; open behind."""
    walls = (Rect(5.55, 4.25, 0.2, 1.5), Rect(3.0, 5.55, 2.75, 0.2), Rect(3.0, 4.25, 2.75, 0.2))
    return World("pocket", (0, 0, 10, 10), walls, (5.0, 5.0, 0.0), goal)


def test_a_sub_goal_planner_without_recovery_is_blocked_at_once():
    r = run(_pocket(), Planner("fahp", "dist", adaptive=True))
    assert r.status == "blocked" and r.recoveries == 0 and len(r.path) == 1


def test_the_full_look_finds_the_way_out_behind():
    """With recovery it turns a quarter, sees the open side, and reaches the target behind it."""
    r = run(_pocket(), Planner("fahp", "dist", adaptive=True, recovery=True))
    assert r.status == "reached" and 1 <= r.recoveries <= RECOVERY_TURNS
    assert np.allclose(r.path[1], [5.0, 5.0, math.pi / 2])  # its first move: a quarter turn in place
    assert r.path[-1][0] == pytest.approx(1.0) and r.path[:, 0].min() >= 1.0 - 1e-9


def test_a_robot_boxed_in_recovers_six_times_and_then_gives_up():
    """Closed behind too: it recovers, shuffles between the two places the box leaves it, and after
    Nav2's six retries it is blocked for good, well within its budget."""
    from fahp import model

    w = _pocket()
    w = World("box", w.bounds, w.obstacles + (Rect(3.9, 4.25, 0.2, 1.5),), w.start, (5.0, 9.0))
    r = run(w, Planner("fahp", "dist", adaptive=True, recovery=True))
    assert model.RECOVERY_RETRIES == 6
    assert r.status == "blocked" and r.steps < 100
    turns_in_place = np.flatnonzero((np.diff(r.path[:, 2]) != 0) & (np.hypot(*np.diff(r.path[:, :2], axis=0).T) == 0))
    assert r.recoveries >= model.RECOVERY_RETRIES and len(turns_in_place) >= r.recoveries - 6


def test_a_robot_that_cannot_turn_out_backs_up_a_body_length():
    """A closed slot 1.55 m long, its candidates (fixed radius) farther than that: four quarter turns find
    nothing, it backs a body length (the look saw the rear free), looks again, and is blocked."""
    walls = (Rect(5.55, 4.0, 0.2, 2.0), Rect(3.8, 4.0, 0.2, 2.0), Rect(3.8, 5.55, 2.0, 0.2), Rect(3.8, 4.25, 2.0, 0.2))
    w = World("slot", (0, 0, 10, 10), walls, (5.0, 5.0, 0.0), (1.0, 9.0))
    r = run(w, Planner("fahp", "dist", recovery=True))
    assert r.status == "blocked" and r.recoveries == 2 * RECOVERY_TURNS + 1
    back = r.path[RECOVERY_TURNS + 1]
    assert back[0] == pytest.approx(5.0 - 0.6) and back[1] == pytest.approx(5.0) and back[2] == pytest.approx(0.0)


def test_recovery_and_clearing_need_the_sensed_rule():
    with pytest.raises(ValueError, match="feasibility 'sensed'"):
        Planner(feasibility="oracle", recovery=True)
    with pytest.raises(TypeError):
        Planner(clearing="yes")


def _wall_ahead() -> World:
    """The DWA's classic local minimum: a wide wall squarely across the way, the goal behind it."""
    return World("wall", (0, 0, 12, 12), (Rect(4.0, 1.0, 0.3, 10.0),), (2.5, 6.0, 0.0), (8.0, 6.0))


def _spins(path) -> list:
    """The total turn [rad] of each stretch of the path where the robot turns without moving."""
    still = np.all(np.abs(np.diff(path[:, :2], axis=0)) < 1e-12, axis=1) & (np.diff(path[:, 2]) != 0)
    turns, total = [], 0.0
    for k, s in enumerate(still):
        if s:
            total += abs(float(np.diff(np.unwrap(path[k:k + 2, 2]))[0]))
        elif total:
            turns.append(total)
            total = 0.0
    return turns + ([total] if total else [])


def test_the_dwa_spins_before_it_stalls():
    """The plain DWA stalls in front of the wall. With recovery it spins a full turn in place, sees the way
    round the wall's end, and gets there; stuck again, it spins again, at most RECOVERY_RETRIES times."""
    plain = run(_wall_ahead(), DWA())
    spun = run(_wall_ahead(), DWA(recovery=True))
    assert plain.status == spun.status == "stalled" and plain.recoveries == 0
    turns = [t for t in _spins(spun.path) if t > 1.0]
    assert 1 <= len(turns) <= RECOVERY_RETRIES
    assert turns == pytest.approx([2 * math.pi] * len(turns), abs=0.05)
    assert spun.path[:, 0].max() > 4.0 > plain.path[:, 0].max()  # past the wall's face


def test_the_dwa_backs_out_of_its_margin_after_the_look():
    """A robot 0.32 m from a wall straight ahead (inside radius + margin): nothing forward is admissible, so it
    recovers at once: a full turn in place, then a body length (0.6 m) straight back, the way behind free."""
    w = World("close", (0, 0, 12, 12), (Rect(5.32, 1.0, 0.3, 10.0),), (5.0, 6.0, 0.0), (11.0, 6.0))
    r = run(w, DWA(recovery=True), max_steps=400)
    back = r.path[:, 0].min()
    assert back == pytest.approx(5.0 - 0.6, abs=1e-6) and r.contact is None
    assert _spins(r.path[:np.argmin(r.path[:, 0])])[0] == pytest.approx(2 * math.pi, abs=0.05)


@pytest.mark.parametrize("name", ["fahp_safe", "fahp+route", "ahp+route", "dwa+route"])
def test_the_safe_and_route_planners_recover_and_clear(name):
    p = registry.build(name)
    local = getattr(p, "local", p)
    assert local.recovery and local.clearing


@pytest.mark.parametrize("name", ["ahp", "fahp", "buckley", "dwa"])
def test_the_papers_rows_and_the_plain_dwa_do_not(name):
    p = registry.build(name)
    assert not p.recovery and not p.clearing


def test_a_re_plan_does_not_restart_the_no_progress_clock():
    """A route that is re-planned every period, the robot not moving along it: Nav2's progress checker does not
    restart when the planner re-plans, nor does the DWA's; it stalls after stall_time as without re-plans."""
    from fahp.planners import dwa as dwa_module
    from fahp.sim.loop import _task

    w = _wall_ahead()
    planner = DWA()
    mind = dwa_module._Run(planner, _task(w, planner, np.array(w.start), np.array(w.goal)), None,
                           lambda pose: (5.0, True))
    pose = np.array(w.start)
    stalled = [t for t in np.arange(1, 200) * planner.dt if mind._stalled(pose, t)]
    assert stalled[0] == pytest.approx(planner.stall_time)
