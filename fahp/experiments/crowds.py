"""Scenarios with people who walk, and the metrics the crowd-navigation literature reports.

:func:`circle_crossing` is CrowdNav's test scenario (Chen et al. 2019, ``crowd_nav/configs/env.config``):
the robot crosses a circle of radius 4 m from (0, -4) to (0, 4) while people, placed on the circle with
uniform noise of half their preferred speed in x and y (at least their radius, the other's and the 0.2 m
discomfort distance from every start and goal), cross to the point opposite; test case ``k`` draws them
as CrowdNav's does, from ``numpy.random.RandomState(1000 + k)``, so its starts are CrowdNav's. The people
are ORCA agents (pyrvo) unless told otherwise. :func:`crowd_metrics` measures a run among people:
success, the contact's kind, time to goal, path length, the least distance to a person's body, and
CrowdNav's discomfort (the share of time within 0.2 m of one).
"""

from __future__ import annotations

import math

import numpy as np

from .. import validate
from ..sim.people import Crowd, Walker
from ..sim.robot import Robot
from ..sim.shapes import World

__all__ = ["CROWDNAV", "circle_crossing", "crowd_metrics"]

#: CrowdNav's circle-crossing settings (``crowd_nav/configs/env.config``): the circle's radius [m], the
#: people's radius [m] and preferred speed [m/s], the time step [s], the time limit [s], the discomfort
#: distance [m], the number of test cases, and the seed offset of the test cases (``crowd_sim.py``).
CROWDNAV = {"circle_radius": 4.0, "radius": 0.3, "v_pref": 1.0, "time_step": 0.25, "time_limit": 25.0,
            "discomfort": 0.2, "test_size": 500, "test_seed": 1000}

#: [m] personal space: within this of a person's body the robot intrudes on it (the proxemics literature's
#: 0.45 m intimate zone).
PERSONAL_SPACE = 0.45


def circle_crossing(case: int, people: int = 5, *, robot: Robot | None = None, visible: bool = False,
                    model: str = "orca") -> tuple[World, Crowd]:
    """CrowdNav's circle-crossing test case ``case``: the world (open, the robot from (0, -4) facing the
    goal (0, 4)) and its crowd.

    Parameters
    ----------
    case : int
        The test case, >= 0 (CrowdNav's test cases are 0..499).
    people : int
        How many, >= 1 (CrowdNav's default 5).
    robot : Robot, optional
        Default the model's (0.3 m, the paper's LRF, 0.5 m/s).
    visible : bool
        The people see the robot (ORCA treats it as an agent) or not (CrowdNav's default test: invisible).
    model : {"orca", "linear"}
        How the people move (:data:`fahp.sim.people.PERSON_MODELS`).

    Raises
    ------
    ValueError
        If ``case`` or ``people`` is out of range.
    """
    case = validate.integer(case, "case", minimum=0)
    people = validate.integer(people, "people", minimum=1)
    c = CROWDNAV
    robot = Robot() if robot is None else robot
    R, r, v = c["circle_radius"], c["radius"], c["v_pref"]
    start, goal = (0.0, -R), (0.0, R)
    rng = np.random.RandomState(c["test_seed"] + case)
    placed: list[tuple] = []  # (x, y, gx, gy, radius) of the robot and the people so far
    placed.append((start[0], start[1], goal[0], goal[1], robot.radius))
    walkers = []
    for _ in range(people):
        for attempt in range(10_000):
            angle = rng.random_sample() * 2 * math.pi
            px = R * math.cos(angle) + (rng.random_sample() - 0.5) * v
            py = R * math.sin(angle) + (rng.random_sample() - 0.5) * v
            if all(math.hypot(px - ax, py - ay) >= r + ar + c["discomfort"]
                   and math.hypot(px - gx, py - gy) >= r + ar + c["discomfort"] for ax, ay, gx, gy, ar in placed):
                break
        else:
            raise ValueError(f"no room for {people} people on the circle")
        placed.append((px, py, -px, -py, r))
        walkers.append(Walker((px, py), ((-px, -py),), speed=v, radius=r))
    side = R + 4.0
    world = World(f"circle-crossing-{case}", (-side, -side, side, side), (), (start[0], start[1], math.pi / 2),
                  goal, robot, description=f"CrowdNav circle crossing, test case {case}, {people} people")
    return world, Crowd(walkers, model=model, dt=c["time_step"], sees_robot=visible, robot_radius=robot.radius)


def crowd_metrics(result, crowd: Crowd, radius: float, discomfort: float = CROWDNAV["discomfort"]) -> dict:
    """What the crowd-navigation literature reports of a run among people.

    Returns a dict: ``status``, ``success`` (reached), ``collision_person``, ``collision_static``,
    ``timeout``, ``time_s`` (the run's time, to the goal when reached), ``path_m``, ``min_gap_m`` (the least
    distance between the robot's body and a person's over the run, sampled at the crowd's steps and the
    robot's poses), ``discomfort`` (the share of that time with a gap under ``discomfort`` m, CrowdNav's
    discomfort frequency) and ``intrusion`` (under :data:`PERSONAL_SPACE`).
    """
    clock = result.clock
    if clock is None:
        raise ValueError("the run was not among people (its result has no clock)")
    end = float(clock[-1])
    ts = np.unique(np.concatenate([clock, [t for t in crowd.times if t <= end]]))
    path = result.path
    xy = np.column_stack([np.interp(ts, clock, path[:, 0]), np.interp(ts, clock, path[:, 1])])
    if len(crowd):
        people = np.array([crowd.at(t) for t in ts])
        gaps = np.hypot(*(people - xy[:, None, :]).transpose(2, 0, 1)) - radius - crowd.radii[None, :]
        gap = gaps.min(axis=1)
    else:
        gap = np.full(len(ts), np.inf)
    dt = np.diff(ts)
    span = max(end, 1e-12)
    kind = None if result.contact is None else result.contact.kind
    return {"status": result.status, "success": result.status == "reached",
            "collision_person": result.status == "collision" and kind == "walker",
            "collision_static": result.status == "collision" and kind != "walker",
            "timeout": result.status == "timeout", "time_s": end,
            "path_m": float(np.hypot(*np.diff(path[:, :2], axis=0).T).sum()),
            "min_gap_m": max(float(gap.min()), 0.0) if len(gap) else float("inf"),  # 0 at a contact (not -1e-9)
            "discomfort": float((dt * (gap[:-1] < discomfort)).sum() / span) if len(dt) else 0.0,
            "intrusion": float((dt * (gap[:-1] < PERSONAL_SPACE)).sum() / span) if len(dt) else 0.0}
