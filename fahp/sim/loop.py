"""The one simulation loop: sense, let the planner decide, move, judge.

:func:`run` owns the truth (the :class:`fahp.sim.shapes.World`). It hands a
planner a :class:`Task` once (the goal, the robot, the workspace's extent and
the :class:`fahp.sim.oracle.Oracle`, the one door to the truth) and then, every
cycle, a :class:`Percept` (its pose and its scan). The planner answers with a
:class:`Move` (the poses it drives through) or a :class:`Stop`; the loop moves
the robot, the judge (:class:`fahp.sim.judge.PathGuard`) checks the body's sweep
against the true obstacles, and the run ends when the planner's pose *estimate*
is within its goal tolerance (or it says it has arrived), when it stops, or
when its budget of ``max_steps`` cycles is spent (a cycle is a decision of a
sub-goal planner, a gradient step of APF, a control period of the DWA, a sample
of the unicycle). An arrival is ``"reached"`` only if the true position is within
:func:`arrival_tolerance`, else ``"missed"``. Every run returns one :class:`fahp.sim.result.NavigationResult`.
A planner is any object with the attributes of :class:`Planner` (docs/api.md shows one).
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple, Protocol

import numpy as np

from .. import model, validate
from .judge import CollisionError, PathGuard, first_contact
from .lrf import scan
from .noise import Channel, Noise, parse_noise
from .oracle import Oracle
from .people import along, first_person_contact, robot_track
from .result import NavigationResult
from .robot import Robot
from .shapes import World

__all__ = ["KNOWLEDGE", "Task", "Percept", "Move", "Stop", "Planner", "Mind", "known_map", "MIN_CAP", "budget_cap", "arrival_tolerance", "duration", "run"]

#: What a planner may know besides its pose and the goal: its current scan; the scan and its memory of
#: earlier scans; those and the building's map (the obstacles of :data:`fahp.model.MAP_KINDS`); the full
#: true map (APF, as the paper gives it; the oracle rule kept for comparison).
KNOWLEDGE = ("scan", "scan + memory", "known map", "full map")


class Task(NamedTuple):
    """What a planner is told once, at the start of a run.

    Attributes
    ----------
    start : ndarray (3,)
        The start pose ``(x, y, theta)`` [m, m, rad].
    goal : ndarray (2,)
        The target [m].
    robot : Robot
        Body radius, sensor and motion limits.
    bounds : tuple of float
        ``(xmin, ymin, xmax, ymax)`` [m], the workspace's extent.
    known_map : World or None
        The building's map (:func:`known_map`), for a planner that knows ``"known map"``.
    oracle : Oracle or None
        The door to the true world (:mod:`fahp.sim.oracle`), for a planner that knows ``"full map"``.
    """

    start: np.ndarray
    goal: np.ndarray
    robot: Robot
    bounds: tuple
    known_map: World | None = None
    oracle: Oracle | None = None


class Percept(NamedTuple):
    """What a planner is given every cycle.

    Attributes
    ----------
    step : int
        Budget cycles used so far.
    pose : ndarray (3,)
        The robot's pose ``(x, y, theta)`` [m, m, rad].
    ranges : ndarray (beams,) or None
        The scan of ``task.robot.sensor`` [m] (None for a planner that does not sense).
    steps_left : int
        Budget cycles left (>= 1).
    odom : ndarray (3,) or None
        The pose in the odometry frame (:meth:`fahp.sim.noise.Channel.odometry`): the dead reckoning,
        which drifts but never jumps when the localiser corrects ``pose``; None when it is ``pose`` itself.
    valid : ndarray of bool (beams,) or None
        Which beams have a valid reading (a real scanner's, REP 117: :mod:`fahp.planners.navigator`); None
        when every beam has one (the simulator's scans).
    stamp : float or None
        [s] the scan's time on the robot's clock, in a run among people (:mod:`fahp.sim.people`); None in a
        world that stands still.
    """

    step: int
    pose: np.ndarray
    ranges: np.ndarray | None
    steps_left: int
    odom: np.ndarray | None = None
    valid: np.ndarray | None = None
    stamp: float | None = None


class Move(NamedTuple):
    """A planner's motion for one decision.

    Attributes
    ----------
    poses : ndarray (k, 3)
        The poses recorded after the current one, k >= 1 [m, m, rad].
    sweep : ndarray (m, 2) or None
        The polyline the body's centre sweeps, the current position first
        (default: the current position, then ``poses``), which the judge checks.
    v, omega : ndarray (k,) or None
        Speed [m/s] and yaw rate [rad/s] at the recorded poses (timed planners).
    safety : float or None
        The safety margin of the chosen sub-goal (sub-goal planners).
    steps : int
        Budget cycles this move uses (>= 1).
    stop : str or None
        The status the run ends with after this move.
    brake : bool
        Nothing was admissible and the planner brakes (counted in ``emergency``).
    recovery : bool
        The move is a step of the planner's recovery (clearing, a turn for a full look, backing up),
        counted in ``recoveries``.
    """

    poses: np.ndarray
    sweep: np.ndarray | None = None
    v: np.ndarray | None = None
    omega: np.ndarray | None = None
    safety: float | None = None
    steps: int = 1
    stop: str | None = None
    brake: bool = False
    recovery: bool = False


class Stop(NamedTuple):
    """The planner ends the run with ``status`` (``"blocked"``, ``"stalled"``, ...)."""

    status: str


class Mind(Protocol):
    """A planner during one run: its memory, and its decision."""

    def decide(self, percept: Percept) -> Move | Stop: ...


class Planner(Protocol):
    """What :func:`run` needs of a planner (a frozen dataclass of its settings, by convention).

    Attributes
    ----------
    name : str
        Label of its results.
    max_steps : int
        Its budget of cycles.
    senses : bool
        Whether it is given a scan every cycle.
    dt : float or None
        [s] length of a cycle of a timed planner (None for an untimed one).
    goal_tolerance : float or None
        [m] the planner has arrived once its pose estimate is this close to the goal; None for a planner that
        says so itself (``Stop("reached")``, the unicycle executor at the end of its last leg).
    knows : str
        What it is told, one of :data:`KNOWLEDGE`.
    sm_max : float
        Plateau of the safety margin of its sub-goals (1 if it makes none).
    """

    name: str
    max_steps: int
    senses: bool
    dt: float | None
    goal_tolerance: float | None
    knows: str
    sm_max: float

    def start(self, task: Task) -> Mind: ...


def known_map(world: World) -> World:
    """The building's map of ``world``: its obstacles whose kind is in :data:`fahp.model.MAP_KINDS` (walls,
    stations, racks, pillars), the same start, goal and robot; people, boxes and kind-less obstacles are
    not on it."""
    kept = tuple(ob for ob in world.obstacles if ob.kind in model.MAP_KINDS)
    return World(f"{world.name}-map", world.bounds, kept, world.start, world.goal, world.robot,
                 description="known map")


#: Cycles :func:`budget_cap` never goes below: the unicycle's default budget, the largest of all.
MIN_CAP = 6000


def budget_cap(world: World, planner, start, goal) -> int:
    """The most cycles a run in ``world`` can need: a path of ``4 (W + H) + |goal - start|`` (four times
    round the workspace, and the way there) at the planner's shortest move, twice (a sub-goal planner
    turns before it drives), and never fewer than :data:`MIN_CAP` (the largest default budget).

    A shortest move is ``v_max dt`` for a timed planner, the smallest candidate reach of a sub-goal
    planner, an APF step, else the robot's radius.
    """
    x0, y0, x1, y1 = world.bounds
    length = 4 * ((x1 - x0) + (y1 - y0)) + float(np.hypot(goal[0] - start[0], goal[1] - start[1]))
    robot, local = world.robot, getattr(planner, "local", planner)
    if planner.dt is not None:
        step = robot.limits.v_max * planner.dt
    elif hasattr(local, "radii"):
        step = min(r for r, _ in local.radii(robot))
    else:
        step = float(getattr(local, "step", robot.radius))
    return int(max(MIN_CAP, 2 * math.ceil(length / step)))


def _task(world: World, planner, start: np.ndarray, goal: np.ndarray, people=None) -> Task:
    knows = planner.knows
    if knows not in KNOWLEDGE:
        raise ValueError(f"planner {planner.name!r} knows {knows!r}, not one of {KNOWLEDGE}")
    return Task(start.copy(), goal.copy(), world.robot, world.bounds,
                known_map(world) if knows in ("known map", "full map") else None,
                Oracle(world, people) if knows == "full map" else None)


def _arrived(goal: np.ndarray, pose: np.ndarray, tolerance: float | None) -> bool:
    return tolerance is not None and float(np.hypot(goal[0] - pose[0], goal[1] - pose[1])) <= tolerance


def arrival_tolerance(planner) -> float:
    """[m] how far from the goal the judge accepts a run the planner ends as arrived:
    :data:`fahp.model.ARRIVAL_TOLERANCE`, or the planner's own ``goal_tolerance`` if that is larger (so a
    noiseless run, whose estimate is the truth, is never judged short of where its planner stops)."""
    own = planner.goal_tolerance
    return model.ARRIVAL_TOLERANCE if own is None else max(float(own), model.ARRIVAL_TOLERANCE)


def run(world: World, planner: Planner, *, start=None, goal=None, max_steps: int | None = None,
        noise: Noise | str | None = None, noise_seed: int = 0, progress=None, people=None,
        time_limit: float | None = None) -> NavigationResult:
    """Run ``planner`` in ``world``: sense, decide, move, judge, until the run ends.

    Parameters
    ----------
    world : World
        The truth: obstacles, start, goal and robot.
    planner : Planner
    start : array_like (3,), optional
        Start pose [m, m, rad]; default ``world.start``.
    goal : array_like (2,), optional
        The point the run is judged against [m]; default ``world.goal``.
    max_steps : int, optional
        Budget of cycles; default ``planner.max_steps``.
    noise : Noise or str, optional
        What the planner's sensing and the robot's wheels get wrong (:mod:`fahp.sim.noise`; a level
        name or ``K=V`` pairs); default none: the planner sees the truth's scan from its true pose.
    noise_seed : int
        Seed of the run's noise (>= 0); the same seed gives the same run.
    progress : callable, optional
        Called as ``progress(cycles used, budget)`` after every cycle (the command line's progress line).
    people : Crowd, optional
        People who walk (:class:`fahp.sim.people.Crowd`, advanced in place): each scan sees them where they
        are at its time, each move is timed (:func:`duration`) and judged against them in time, and a run
        that touches one ends ``"collision"`` with a contact of kind ``"walker"``. None (default): a world
        that stands still, as before.
    time_limit : float, optional
        [s] a run among people still going at this time ends ``"timeout"``.

    Returns
    -------
    NavigationResult

    Raises
    ------
    ValueError
        If ``max_steps`` is not an integer >= 1, the planner's ``knows`` is not in :data:`KNOWLEDGE`,
        or the noise is not a level or valid ``K=V`` pairs.
    """
    robot = world.robot
    pose = np.array(world.start if start is None else start, dtype=float)
    target = np.array(world.goal if goal is None else goal, dtype=float)
    budget = planner.max_steps if max_steps is None else validate.integer(max_steps, "max_steps", minimum=1)
    budget = min(budget, budget_cap(world, planner, pose, target))  # no run needs more (budget_cap)
    noise = Noise() if noise is None else parse_noise(noise)
    channel = None if noise.none else Channel(noise, noise_seed, knows_map=planner.knows in ("known map", "full map"))
    mind = planner.start(_task(world, planner, pose, target, people))
    guard = PathGuard(world, robot.radius)
    path, v, omega, safety, wall, cpu = [pose], [0.0], [0.0], [], [], []
    emergency, recoveries, used, contact = 0, 0, 0, None
    status = "max_steps"
    seen, elapsed = pose, 0.0  # the pose the planner is told, and the time since it was last told one
    clock, clocks = 0.0, [0.0]  # [s] the run's time and each pose's, among people
    while True:
        seen = pose if channel is None else channel.estimate(pose, elapsed)
        if _arrived(target, seen, planner.goal_tolerance):  # the planner's estimate says it has arrived
            status = "reached"
            break
        if used >= budget:
            break
        if people is not None and time_limit is not None and clock >= time_limit:
            status = "timeout"
            break
        ranges = None
        if planner.senses:
            seen_world = world if people is None else world.plus(people.circles(clock))
            missing = channel.missing(len(seen_world.obstacles)) if channel is not None else None
            ranges = scan(seen_world, pose, robot.sensor, missing=missing)
        if channel is not None:
            ranges = None if ranges is None else channel.ranges(ranges, robot.sensor.range)
        tic, tic_cpu = time.perf_counter(), time.process_time()
        odom = None if channel is None else channel.odometry()
        action = mind.decide(Percept(used, seen, ranges, budget - used, odom, None,
                                     None if people is None else clock))
        wall.append(time.perf_counter() - tic)
        cpu.append(time.process_time() - tic_cpu)
        if isinstance(action, Stop):
            status = action.status
            break
        if channel is not None:  # commanded from the estimate, executed from the truth
            poses, moved = channel.execute(seen, pose, action.poses, action.sweep)
            action = action._replace(poses=poses, sweep=moved)
            elapsed = duration(planner, robot, pose, action)
        sweep = np.vstack([pose[None, :2], action.poses[:, :2]]) if action.sweep is None else action.sweep
        walker = None
        if people is not None:  # the move in time, against the people walking meanwhile
            times, xy = _timed(planner, robot, clock, pose, action)
            people.advance(times[-1], robot=lambda t: along(times, xy, t))
            walker = first_person_contact(people, times, xy, robot.radius)
        try:
            guard.check(sweep)
            if walker is not None:
                raise CollisionError("a walker")
        except CollisionError:
            contact = first_contact(world, sweep, robot.radius, step=used + 1)
            if walker is not None:  # a person touched first, or only a person
                static_t = None if contact is None else _contact_time(times, contact, len(sweep))
                if static_t is None or walker.time < static_t:
                    contact = _walker_contact(times, walker, used + 1, len(sweep))
            if contact is None:  # the guard and the exact query disagree: a bug, not an outcome
                raise
            kept = _until(action, contact)
            if people is not None:
                hit = walker.time if contact.kind == "walker" else _contact_time(times, contact, len(sweep))
                clocks.extend(times[1:len(kept)].tolist() + [hit])
            path.extend(kept)
            if action.v is not None:
                v.extend(np.asarray(action.v)[np.minimum(np.arange(len(kept)), len(action.v) - 1)])
                omega.extend(np.asarray(action.omega)[np.minimum(np.arange(len(kept)), len(action.omega) - 1)])
            status = "collision"
            break
        path.extend(action.poses)
        if people is not None:
            clocks.extend(times[1:].tolist())
            clock = float(times[-1])
        if action.v is not None:
            v.extend(action.v)
            omega.extend(action.omega)
        if action.safety is not None:
            safety.append(action.safety)
        emergency += action.brake
        recoveries += action.recovery
        used += action.steps
        if progress is not None:
            progress(used, budget)
        pose = action.poses[-1]
        if action.stop is not None:
            status = action.stop
            break
    error = None
    if status == "reached":  # the planner says it has arrived; the judge measures where it truly is
        error = float(np.hypot(target[0] - pose[0], target[1] - pose[1]))
        if error > arrival_tolerance(planner):
            status = "missed"
    timed = planner.dt is not None
    return NavigationResult(
        status, np.array(path), np.array(safety), planner.sm_max, planner.name,
        t=planner.dt * np.arange(len(path)) if timed else None,
        v=np.array(v) if timed else None, omega=np.array(omega) if timed else None,
        cycle_time=np.array(wall), cycle_cpu=np.array(cpu), emergency=emergency, contact=contact, steps=used,
        recoveries=recoveries,
        arrival_error=error, clock=None if people is None else np.array(clocks[:len(path)]))


def duration(planner, robot: Robot, pose: np.ndarray, action: Move) -> float:
    """[s] how long a move takes: its cycles for a timed planner, else its length at ``v_max`` and its
    turns at ``omega_max``."""
    if planner.dt is not None:
        return planner.dt * action.steps
    p = np.vstack([pose, action.poses])
    turn = np.abs((np.diff(p[:, 2]) + np.pi) % (2 * np.pi) - np.pi).sum()
    return float(np.hypot(*np.diff(p[:, :2], axis=0).T).sum() / robot.limits.v_max + turn / robot.limits.omega_max)


def _timed(planner, robot: Robot, t0: float, pose: np.ndarray, action: Move) -> tuple[np.ndarray, np.ndarray]:
    """The move as breakpoints in time: each recorded pose, reached after :func:`duration` of the step to
    it (a timed planner's poses a cycle apart; a turn in place keeps the centre still while it lasts)."""
    p = np.vstack([pose[None], action.poses])
    if planner.dt is not None:
        steps = np.full(len(action.poses), planner.dt * action.steps / len(action.poses))
    else:
        turn = np.abs((np.diff(p[:, 2]) + np.pi) % (2 * np.pi) - np.pi)
        steps = np.hypot(*np.diff(p[:, :2], axis=0).T) / robot.limits.v_max + turn / robot.limits.omega_max
    return robot_track(t0, pose, action.poses, steps)


def _contact_time(times, contact, sweep_points: int) -> float:
    """[s] when a contact happened along the timed move: at its segment and fraction of the poses, or, on a
    move with its own sweep (the DWA's arcs), in proportion along the sweep's vertices."""
    if sweep_points != len(times):
        return float(times[0] + (contact.segment + contact.fraction) / max(sweep_points - 1, 1) * (times[-1] - times[0]))
    i = min(contact.segment, len(times) - 2)
    return float(times[i] + contact.fraction * (times[i + 1] - times[i]))


def _walker_contact(times, walker, step: int, sweep_points: int):
    """A person contact as the judge's :class:`fahp.sim.judge.Contact` (kind ``"walker"``), its segment
    and fraction on the move's sweep."""
    from .judge import Contact

    if sweep_points != len(times):
        u = (walker.time - times[0]) / max(times[-1] - times[0], 1e-300) * max(sweep_points - 1, 1)
        i = min(int(u), sweep_points - 2)
        frac = u - i
    else:
        i = min(max(int(np.searchsorted(times, walker.time, side="right")) - 1, 0), len(times) - 2)
        span = times[i + 1] - times[i]
        frac = 0.0 if span <= 0 else (walker.time - times[i]) / span
    return Contact(step, i, float(min(max(frac, 0.0), 1.0)), walker.point, walker.person, "walker",
                   f"walker {walker.person}")


def _until(action: Move, contact) -> np.ndarray:
    """The poses of a move up to its first contact: those before the touching segment, then the contact
    point with the heading of the next pose (for a move with its own sweep, the contact point alone)."""
    if action.sweep is None:
        before = action.poses[:contact.segment]
        heading = action.poses[contact.segment, 2]
    else:
        before, heading = action.poses[:0], action.poses[0, 2]
    return np.vstack([before, [[contact.point[0], contact.point[1], heading]]])
