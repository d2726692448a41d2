"""The Dynamic Window Approach (DWA) as a sensor-based baseline planner.

After Fox, Burgard & Thrun, "The dynamic window approach to collision
avoidance", IEEE Robotics & Automation Magazine 4(1), 1997. Every control
period ``dt`` the robot samples the *dynamic window* of velocities reachable
under the acceleration limits (:func:`dynamic_window`), keeps the
*admissible* ones on which it can still brake to a stop short of the obstacle
points its LRF has seen (:class:`fahp.planners.memory.PointMap`), and executes
the one maximising ``G(v, w) = sigma(alpha heading + beta dist + gamma vel)``
(:func:`evaluate_window`). It drives the robot's unicycle under its
:class:`fahp.sim.robot.UnicycleLimits`; a run ends ``"reached"``,
``"stalled"`` or ``"max_steps"``; inside its margin it brakes, as Nav2's DWB. The
weights alpha = 2, beta = 0.2, gamma = 0.2 are ours (set beside PythonRobotics'
and DWB's in ``docs/dwa.md``, with the term-by-term reasoning).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable, ClassVar, NamedTuple

import numpy as np

from .. import model, validate
from ..angles import wrap_angle
from ..sim.loop import Move, Stop, Task
from ..sim.robot import Robot, UnicycleLimits
from . import _kernels
from .memory import PointMap, hit_points

__all__ = ["DWA", "Window", "dynamic_window", "braking_command", "window_samples",
           "evaluate_window"]

#: Sub-steps per control period on which the executed arc is checked.
_CHECK_SUBSTEPS = 4


@dataclass(frozen=True)
class DWA:
    """Parameters of the Dynamic Window Approach (the terms are explained in docs/dwa.md).

    The speed and acceleration limits are the robot's (:attr:`fahp.sim.robot.Robot.limits`).

    Parameters
    ----------
    dt : float
        Control period [s]; velocities are held over it. Default 0.1.
    horizon : float
        Prediction time [s], ``>= dt``, rounded to a whole number of periods.
        Default 3.0: at ``v_max = 0.5`` m/s the prediction reaches 1.5 m, so
        with the robot's 0.3 m radius it stays inside the 2 m sensor range.
    v_samples, omega_samples : int
        Grid size over the dynamic window, each >= 2 (ends included).
        Default 15 x 21.
    heading, clearance, velocity : float
        Weights alpha, beta, gamma of heading, dist and vel, >= 0 and not all
        0. Default 2.0, 0.2, 0.2 (our choice; see docs/dwa.md).
    clearance_cap : float
        Saturation of the dist term [m], > 0. Default 1.5, the reach of the
        prediction at full speed (``v_max * horizon``). It must exceed the
        distance the robot needs to swerve round an obstacle at speed: with
        1.0 m the default robot already stops in front of a box squarely
        across its path instead of going round it.
    goal_tolerance : float
        Arrival radius [m], > 0. Default 0.1.
    max_steps : int
        Budget of control periods, >= 1. Default 3000 (300 s at ``dt = 0.1``).
    margin : float
        Extra clearance [m] demanded of the prediction samples beyond the
        robot radius, ``>= v_max dt / 2`` (the farthest the robot gets from
        a sample between two of them). The rest covers the gaps between the
        sensed points (beam spacing, 1 cm memory cells). Default 0.05.
    stall_time : float
        Window [s], > 0, of the no-progress test. Default 10.
    min_progress : float
        Progress [m], > 0, that must be made within ``stall_time``. Default 0.1.
    smoothing : bool
        Apply sigma (3x3 binomial smoothing of G over the grid). Default True.
    clearing : bool
        Forget a remembered point that a later beam passes through
        (:meth:`fahp.planners.memory.PointMap.clear_beams`, tolerance
        :data:`fahp.model.CLEARING_TOLERANCE`). Default False.
    recovery : bool
        When the no-progress test fires, recover once before giving up:
        forget the memory within the sensing range, brake, spin a full turn in
        place (re-sensing all round), then, if the robot is still inside its
        margin, back up a body length (two radii) at
        :data:`fahp.model.BACKUP_SPEED` straight back
        where the refilled memory has the way free (Nav2's clear, spin, back-up
        sequence), and drive on with the test restarted; ``"stalled"`` if it
        fires again before any progress, or after
        :data:`fahp.model.RECOVERY_RETRIES` recoveries in the run. Default False.
    name : str
        Label of its results. Default ``"DWA"``.

    Raises
    ------
    ValueError
        Naming the bad field, if a value is of the wrong type or out of range
        (``margin`` against the robot's ``v_max`` when a run starts).
    """

    dt: float = 0.1
    horizon: float = 3.0
    v_samples: int = 15
    omega_samples: int = 21
    heading: float = 2.0
    clearance: float = 0.2
    velocity: float = 0.2
    clearance_cap: float = 1.5
    goal_tolerance: float = 0.1
    max_steps: int = 3000
    margin: float = 0.05
    stall_time: float = 10.0
    min_progress: float = 0.1
    smoothing: bool = True
    clearing: bool = False
    recovery: bool = False
    name: str = "DWA"

    #: What :func:`fahp.sim.loop.run` needs: a scan every period; it knows its scan and its memory of earlier hits.
    senses: ClassVar[bool] = True
    knows: ClassVar[str] = "scan + memory"
    sm_max: ClassVar[float] = 1.0

    def __post_init__(self) -> None:
        for name in ("dt", "horizon", "clearance_cap", "goal_tolerance", "stall_time", "min_progress"):
            object.__setattr__(self, name, validate.positive(getattr(self, name), name))
        for name in ("heading", "clearance", "velocity", "margin"):
            object.__setattr__(self, name, validate.non_negative(getattr(self, name), name))
        if self.heading + self.clearance + self.velocity == 0:
            raise ValueError("heading, clearance and velocity weights must not all be 0")
        if self.horizon < self.dt:
            raise ValueError(f"horizon must be >= dt ({self.dt!r}), got {self.horizon!r}")
        object.__setattr__(self, "max_steps", validate.integer(self.max_steps, "max_steps", minimum=1))
        for name in ("v_samples", "omega_samples"):
            object.__setattr__(self, name, validate.integer(getattr(self, name), name, minimum=2))
        for flag in ("smoothing", "clearing", "recovery"):
            object.__setattr__(self, flag, validate.boolean(getattr(self, flag), flag))

    @property
    def horizon_steps(self) -> int:
        """Number of ``dt`` steps of the prediction (>= 1)."""
        return max(1, int(round(self.horizon / self.dt)))

    def brake_steps(self, limits: UnicycleLimits) -> int:
        """Steps of the longest braking manoeuvre under ``limits``, executed step included."""
        n_v = math.ceil(limits.v_max / (limits.a_max * self.dt) - 1e-9)
        n_w = math.ceil(limits.omega_max / (limits.alpha_max * self.dt) - 1e-9)
        return 1 + max(n_v, n_w)

    def check(self, robot: Robot) -> None:
        """Raise ``ValueError`` unless ``margin >= v_max dt / 2`` for ``robot``'s limits (the motion between
        prediction samples)."""
        if self.margin < 0.5 * robot.limits.v_max * self.dt:
            raise ValueError(
                f"margin must be >= v_max * dt / 2 = {0.5 * robot.limits.v_max * self.dt:g} m "
                f"(the motion between prediction samples), got {self.margin!r}"
            )

    def start(self, task: Task, sense: Callable | None = None, progress: Callable | None = None) -> _Run:
        """A run on ``task`` (:func:`fahp.sim.loop.run`), at rest. ``sense(pose, ranges) -> (points (M, 2),
        target (2,))`` gives the hit points to remember and the point the window is scored towards
        (default :func:`fahp.planners.memory.hit_points` and the goal); ``progress(pose) -> (remaining [m], restart)`` the
        no-progress test's measure (default the distance to the goal)."""
        self.check(task.robot)
        return _Run(self, task, sense, progress)


# ---------------------------------------------------------------------------
# Dynamic window and kinematics
# ---------------------------------------------------------------------------


def dynamic_window(v: float, omega: float, limits: UnicycleLimits, dt: float) -> tuple[float, float, float, float]:
    """The velocities reachable within ``dt``, intersected with the velocity limits.

    Parameters
    ----------
    v, omega : float
        Current speed [m/s] (``0 <= v <= v_max``) and yaw rate [rad/s].
    limits : UnicycleLimits
    dt : float
        Control period [s].

    Returns
    -------
    v_lo, v_hi, w_lo, w_hi : float
        ``[max(0, v - a_max dt), min(v_max, v + a_max dt)]`` and
        ``[max(-omega_max, omega - alpha_max dt), min(omega_max, omega + alpha_max dt)]``.
    """
    dv, dw = limits.a_max * dt, limits.alpha_max * dt
    return (max(0.0, v - dv), min(limits.v_max, v + dv),
            max(-limits.omega_max, omega - dw), min(limits.omega_max, omega + dw))


def braking_command(v, omega, limits: UnicycleLimits, dt: float):
    """One step of maximal deceleration: ``v`` down by ``a_max dt`` (not below 0), ``omega`` towards 0.

    Broadcasts over array inputs.
    """
    v_b = np.maximum(0.0, np.asarray(v, dtype=float) - limits.a_max * dt)
    w = np.asarray(omega, dtype=float)
    w_b = np.sign(w) * np.maximum(0.0, np.abs(w) - limits.alpha_max * dt)
    if v_b.ndim == 0:
        return float(v_b), float(w_b)
    return v_b, w_b


def window_samples(dwa: DWA, limits: UnicycleLimits, v: float, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Sample grid of the dynamic window: ``(vs, ws)`` of sizes ``v_samples`` and ``omega_samples``.

    Evenly spaced with both ends included; the sample of ``ws`` nearest the
    braking yaw rate (:func:`braking_command`) is replaced by it, so the
    braking command ``(vs[0], w_brake)`` is always on the grid (``vs[0]`` is
    already the braking speed). Both arrays are increasing.
    """
    v_lo, v_hi, w_lo, w_hi = dynamic_window(v, omega, limits, dwa.dt)
    vs = np.linspace(v_lo, v_hi, dwa.v_samples)
    ws = np.linspace(w_lo, w_hi, dwa.omega_samples)
    _, w_brake = braking_command(v, omega, limits, dwa.dt)
    ws[np.argmin(np.abs(ws - w_brake))] = w_brake
    return vs, ws


class _Geometry(NamedTuple):
    """What a decision needs that depends on the current velocity only (see :func:`_window_geometry`)."""

    vs: np.ndarray
    ws: np.ndarray
    vf: np.ndarray
    wf: np.ndarray
    command: tuple[float, float]
    half: np.ndarray  # (nw, n_h): omega t / 2 at the held samples 1..n_h, per omega of ws
    t: np.ndarray  # (n_h,): their times
    sinc: np.ndarray  # (nw, n_h): sinc(omega t / 2) at them; the chord is v t sinc
    reach: float  # arc length beyond which held samples are not asked about
    brake_th: np.ndarray  # (nw, nb + 1): heading change along the braking manoeuvre, per omega
    brake_half: np.ndarray  # (nw, nb): half the heading change of each braking step, per omega
    brake_dv: np.ndarray  # (nb,): speed lost before each braking step
    brake_sinc: np.ndarray  # (nw, nb): sinc of each braking step's half turn, per omega


@lru_cache(maxsize=256)  # a run revisits a few hundred velocities: 16 kept 41 % of the asks, 256 kept 86 %
def _window_geometry(dwa: DWA, lim: UnicycleLimits, v0: float, w0: float, sign_v: float, sign_w: float) -> _Geometry:
    """The velocity-only part of :func:`evaluate_window`, cached (the robot often keeps its velocity).

    The same expressions as :func:`window_samples`, :func:`fahp.planners._kernels.held_reference` and
    :func:`fahp.planners._kernels.rollout_reference` (the per-yaw-rate ones in ``omega_tables``),
    evaluated once per current velocity; the pose-dependent rest is done per
    decision, so every number is the one those functions give. ``sign_v``,
    ``sign_w`` keep +0.0 and -0.0 apart in the cache key.
    """
    dt = dwa.dt
    vs, ws = window_samples(dwa, lim, v0, w0)
    nv, nw = vs.size, ws.size
    vf, wf = np.repeat(vs, nw), np.tile(ws, nv)  # the grid (vs[k // nw], ws[k % nw]), flattened
    n_h, nb = dwa.horizon_steps, dwa.brake_steps(lim)
    t = np.arange(n_h + 1) * dt
    # What depends on omega alone is kept per omega; the window kernel forms the products with the speeds
    # (v t times sinc, as the rollout and held references multiply them).
    half, sinc = np.empty((nw, n_h)), np.empty((nw, n_h))
    brake_th, brake_half, brake_sinc = np.empty((nw, nb + 1)), np.empty((nw, nb)), np.empty((nw, nb))
    _kernels.omega_tables(ws, t, lim.alpha_max, dt, half, sinc, brake_th, brake_half, brake_sinc)
    geometry = _Geometry(vs, ws, vf, wf, braking_command(v0, w0, lim, dt), half, t[1:], sinc,
                         max(dwa.clearance_cap, lim.v_max**2 / (2.0 * lim.a_max)), brake_th, brake_half,
                         np.arange(nb) * lim.a_max * dt, brake_sinc)
    for a in geometry:
        if isinstance(a, np.ndarray):
            a.setflags(write=False)
    return geometry


# ---------------------------------------------------------------------------
# One decision
# ---------------------------------------------------------------------------


class Window(NamedTuple):
    """One DWA decision, every intermediate kept (arrays are ``(v_samples, omega_samples)``).

    Attributes
    ----------
    v, omega : ndarray (nv,), (nw,)
        Sample grid [m/s], [rad/s] (:func:`window_samples`).
    dist : ndarray
        Arc length to the first obstacle on the held trajectory [m] (inf if none).
    brake_free : ndarray of bool
        Whether the braking manoeuvre stays clear.
    admissible : ndarray of bool
        ``brake_free & (v <= sqrt(2 dist a_max))`` (the second condition
        waived on the maximal-deceleration row ``v == v[0]``).
    heading, clearance, velocity : ndarray
        The raw terms: ``1 - |theta|/pi``, ``min(dist, cap)`` [m], ``v / v_max``.
    score : ndarray
        G after normalisation, weighting and sigma; ``-inf`` where inadmissible.
    choice : tuple of int or None
        Grid index ``(i, j)`` of the chosen sample; None if nothing is admissible.
    command : tuple of float
        ``(v, omega)`` to execute: the chosen sample, or the braking command.
    """

    v: np.ndarray
    omega: np.ndarray
    dist: np.ndarray
    brake_free: np.ndarray
    admissible: np.ndarray
    heading: np.ndarray
    clearance: np.ndarray
    velocity: np.ndarray
    score: np.ndarray
    choice: tuple[int, int] | None
    command: tuple[float, float]


def evaluate_window(dwa: DWA, robot: Robot, pose, velocity, goal, points) -> Window:
    """Compute the dynamic window at ``pose`` and choose a velocity.

    Parameters
    ----------
    dwa : DWA
    robot : Robot
        Its radius (predictions must keep ``radius + margin`` from the points) and limits.
    pose : array_like (3,)
        ``(x, y, theta)`` [m, m, rad].
    velocity : (float, float)
        Current ``(v, omega)`` [m/s, rad/s], finite, ``v >= 0`` (the robot does not reverse).
    goal : array_like (2,)
        [m]
    points : array_like (M, 2) or PointMap
        Obstacle points in the world frame [m] (M may be 0); a
        :class:`PointMap` gives the same answer faster.

    Returns
    -------
    Window
    """
    pose = np.asarray(pose, dtype=float)
    goal = np.asarray(goal, dtype=float)
    v0, w0 = float(velocity[0]), float(velocity[1])
    if not (v0 >= 0 and math.isfinite(v0) and math.isfinite(w0)):
        raise ValueError(f"velocity must be (v >= 0, omega), both finite, got ({v0!r}, {w0!r})")
    lim, dt = robot.limits, dwa.dt
    geo = _window_geometry(dwa, lim, v0, w0, math.copysign(1.0, v0), math.copysign(1.0, w0))
    vs, ws, vf, wf = geo.vs.copy(), geo.ws.copy(), geo.vf, geo.wf
    nv, nw = vs.size, ws.size

    # Held trajectories over the horizon (samples 1..n_h, the closed form of
    # the held reference), and braking manoeuvres (the rollout reference). Samples of the held
    # trajectories beyond arc length `reach` cannot change the decision: the
    # dist term saturates at clearance_cap, and admissibility needs
    # dist >= v^2 / (2 a_max) only; those are not asked about.
    # The angles depend on omega alone: window_hits takes their cos and sin once per omega.

    required = robot.radius + dwa.margin
    pmap = points if isinstance(points, PointMap) else PointMap.from_points(points)
    # The robot's own clearance d0, exact up to the farthest any sample gets from the robot (then
    # that distance): every sample within d0 - required of the robot is free (1-Lipschitz).
    bound = geo.reach + lim.v_max * dt + required
    d0 = min(float(pmap.distance(pose[None, :2], bound)[0]), bound)
    # Already inside its margin (a point newly seen, or misplaced by the pose estimate's error), the
    # robot may only leave it: admissible are the trajectories that come no closer to any point than it
    # is now, sample by sample and while braking, and whose last sample within the reach is back outside
    # the margin (none that turns on the spot). If the memory says it is closer than its radius, nothing
    # is admissible and it brakes (Nav2's DWB likewise rejects every trajectory through the inscribed
    # cost and reports failure, and the recovery takes over; docs/dwa.md).
    escape = robot.radius <= d0 < required
    floor = d0 if escape else required
    free2 = (d0 - required) ** 2 if d0 >= required else (0.0 if escape else -1.0)
    # Each trajectory's first blocked sample (exact; the Lipschitz ball and then the grid settle
    # most samples). Column j of `first` is sample j + 1.
    k = vf.size
    first, brake_free = np.empty(k, dtype=np.int64), np.empty(k, dtype=bool)
    x_end, y_end = np.empty(k), np.empty(k)
    if not _kernels.window_hits(float(pose[0]), float(pose[1]), float(pose[2]), vf, dt, geo.t, geo.sinc, geo.half, geo.reach,
                                geo.brake_dv, geo.brake_sinc, geo.brake_th, geo.brake_half, free2,
                                floor, *pmap.kernel_args(floor), first, brake_free, x_end, y_end):
        raise ValueError("the pose must be finite")
    if escape:
        brake_free &= _leaves(pose, vf, nw, dt, geo, pmap, required)
    bearing = np.arctan2(goal[1] - y_end, goal[0] - x_end)  # numpy's arctan2; the rest in window_score
    dist, heading, clear, vel, g, score = (np.empty(k) for _ in range(6))
    admissible = np.empty(k, dtype=bool)
    best = _kernels.window_score(vf, nw, dt, geo.t.size, first, brake_free, vs[0], lim.a_max, bearing,
                                 pose[2] + geo.brake_th[:, -1], dwa.clearance_cap, lim.v_max,
                                 (dwa.heading, dwa.clearance, dwa.velocity), dwa.smoothing, _kernels.KERNEL,
                                 dist, admissible, heading, clear, vel, g, score)
    if best < 0:
        choice, command = None, geo.command
        score = np.full(k, -np.inf)
    else:
        choice, command = (best // nw, best % nw), (float(vf[best]), float(wf[best]))

    shape = (nv, nw)
    return Window(v=vs, omega=ws, dist=dist.reshape(shape), brake_free=brake_free.reshape(shape),
                  admissible=admissible.reshape(shape), heading=heading.reshape(shape),
                  clearance=clear.reshape(shape), velocity=vel.reshape(shape),
                  score=score.reshape(shape), choice=choice, command=command)


def _leaves(pose, vf, nw: int, dt: float, geo, pmap: PointMap, required: float) -> np.ndarray:
    """Whether each trajectory's last held sample within the reach keeps ``required`` from every point:
    the trajectories that take a robot inside its margin back out of it (a trajectory at rest does not)."""
    j = np.arange(vf.size) % nw
    n = geo.t.size
    with np.errstate(divide="ignore", invalid="ignore"):
        last = np.where(vf > 0, np.minimum(n - 1, np.floor(geo.reach / (vf * dt) + 1e-9)), 0).astype(np.int64)
    c = vf * geo.t[last] * geo.sinc[j, last]
    a = pose[2] + geo.half[j, last]
    end = np.column_stack([pose[0] + c * np.cos(a), pose[1] + c * np.sin(a)])
    return (vf > 0) & ~pmap.blocked(end, required)


# ---------------------------------------------------------------------------
# A run
# ---------------------------------------------------------------------------


def _executed_arc(pose: np.ndarray, v: float, w: float, dt: float) -> np.ndarray:
    """The arc of one step, sampled at ``_CHECK_SUBSTEPS`` sub-steps (exact), shape (n + 1, 3).

    The rollout reference of ``(v, w)`` held over the n sub-steps, its operations on scalars in one
    compiled loop (``arc``): the running sums in order, numba's sin and cos being numpy's.
    """
    out = np.empty((_CHECK_SUBSTEPS + 1, 3))
    _kernels.arc(float(pose[0]), float(pose[1]), float(pose[2]), float(v), float(w), float(dt), _CHECK_SUBSTEPS, out)
    return out


class _Run:
    """One DWA run: the memory of hit points, the velocity, and the no-progress test."""

    def __init__(self, dwa: DWA, task: Task, sense: Callable | None, progress: Callable | None):
        self.dwa, self.task, self.sense, self.progress = dwa, task, sense, progress
        self.memory = PointMap(task.bounds, task.robot.radius + dwa.margin)
        self.goal = task.goal  # in the coordinates of its poses (moved by reframe)
        self.v, self.w = 0.0, 0.0
        self.best = float(np.hypot(*(task.goal - task.start[:2]))) if progress is None else math.inf
        self.t_best = 0.0  # [s] when progress was last made
        self.begun = False  # the first decision sets t_best to its time (a local planner started again mid-run)
        self.spin: float | None = None  # [rad] turned so far by a recovery's spin in progress
        self.looked = False  # a recovery's spin has just ended: back up next if still inside the margin
        self.backing: float | None = None  # [m] still to back up in a recovery's back-up in progress
        self.episodes = 0  # recoveries in the run

    def decide(self, percept) -> Move | Stop:
        dwa, task = self.dwa, self.task
        pose = percept.pose
        if not self.begun:  # a run's start, or a local planner started again on a new route
            self.t_best, self.begun = percept.step * dwa.dt, True
        if percept.step == 0:
            d_goal = float(np.hypot(*(self.goal - pose[:2])))
            if d_goal - dwa.goal_tolerance > task.robot.limits.v_max * dwa.dt * percept.steps_left:
                return Stop("max_steps")  # out of reach within the budget even straight at v_max
        elif self.spin is None and self.backing is None and self._stalled(pose, percept.step * dwa.dt):
            if not dwa.recovery or self.episodes >= model.RECOVERY_RETRIES:
                return Stop("stalled")
            self._begin_recovery(pose)
        if self.sense is None:
            points, target = hit_points(pose, percept.ranges, task.robot.sensor), self.goal
        else:
            points, target = self.sense(pose, percept.ranges)
        if dwa.clearing:
            self.memory.clear_beams(pose, percept.ranges, task.robot.sensor, model.CLEARING_TOLERANCE)
        self.memory.add(points)
        if self.spin is not None:
            return self._spin(pose, percept.step * dwa.dt)
        if self.looked:
            self.looked = False
            self.backing = self._backup(pose)
        if self.backing is not None:
            return self._back(pose, percept.step * dwa.dt)
        at_rest = self.v == 0.0 and self.w == 0.0
        win = evaluate_window(dwa, task.robot, pose, (self.v, self.w), target, self.memory)
        if win.choice is None and at_rest and dwa.recovery and self.episodes < model.RECOVERY_RETRIES:
            self._begin_recovery(pose)  # at rest with no admissible velocity: no wait for the stall test
            return self._spin(pose, percept.step * dwa.dt)
        self.v, self.w = win.command
        return self._step(pose, brake=win.choice is None)

    def reframe(self, rigid) -> None:
        """Move the memory and the goal by ``rigid`` (a change of the coordinates its poses come in,
        :class:`fahp.planners.frames.LocalFrame`); the velocity and the recovery's state are the robot's own."""
        self.memory = self.memory.moved(rigid.points)
        self.goal = rigid.points(self.goal)

    def _begin_recovery(self, pose) -> None:
        """Start a recovery: forget the memory within the sensing range, then spin (:meth:`_spin`)."""
        self.memory.clear_around(pose[:2], self.task.robot.sensor_range)
        self.spin, self.episodes = 0.0, self.episodes + 1

    def _step(self, pose, brake: bool = False, recovery: bool = False) -> Move:
        """The move of one period at the current ``(v, w)``: its arc, sub-sampled for the judge."""
        arc = _executed_arc(pose, self.v, self.w, self.dwa.dt)
        end = arc[-1].copy()
        end[2] = wrap_angle(end[2])
        return Move(end[None], sweep=arc[:, :2], v=(self.v,), omega=(self.w,), brake=brake, recovery=recovery)

    def _spin(self, pose, t: float) -> Move:
        """One period of the recovery's spin: brake to rest, turn at up to ``omega_max`` (left) within
        ``alpha_max``, and brake the turn so that it ends after a full turn; then the no-progress test
        restarts at ``t`` and the window decides again."""
        lim, dt = self.task.robot.limits, self.dwa.dt
        if self.v > 0.0 or self.w < 0.0:  # first come to rest (and stop a right turn)
            self.v, self.w = braking_command(self.v, self.w, lim, dt)
        else:
            left = 2.0 * math.pi - self.spin
            stop = self.w * self.w / (2.0 * lim.alpha_max)  # the turn it needs to brake its yaw rate
            w = self.w - lim.alpha_max * dt if stop >= left else min(lim.omega_max, self.w + lim.alpha_max * dt)
            self.w = max(0.0, min(w, left / dt))
            self.spin += self.w * dt
            if self.w == 0.0 or self.spin >= 2.0 * math.pi - 1e-9:
                self.spin, self.t_best = None, t  # the test restarts; progress still counts from the best
                self.looked = True
        return self._step(pose, recovery=True)

    def _backup(self, pose) -> float | None:
        """[m] how far to back up after a recovery's look, or None: a body length (two radii) if the robot
        is inside its margin and the way straight back keeps ``radius + margin`` from every remembered
        point behind the robot (a point ahead of it only recedes as it backs)."""
        robot = self.task.robot
        required = robot.radius + self.dwa.margin
        if not float(self.memory.distance(pose[None, :2], required)[0]) < required:
            return None
        back = 2.0 * robot.radius
        u = np.array([math.cos(pose[2]), math.sin(pose[2])])
        rel = self.memory.points - pose[:2]
        along = rel @ u  # <= 0 behind the robot
        behind = rel[(along <= 0.0) & (np.hypot(rel[:, 0], rel[:, 1]) < back + required)]
        k = np.clip(-(behind @ u), 0.0, back)  # the foot of each point on the way back
        gap = np.hypot(behind[:, 0] + k * u[0], behind[:, 1] + k * u[1])
        return None if (gap < required).any() else back

    def _back(self, pose, t: float) -> Move:
        """One period of the recovery's back-up: straight back at up to :data:`fahp.model.BACKUP_SPEED`,
        accelerating and braking within ``a_max``; then at rest, the test restarted at ``t``."""
        lim, dt = self.task.robot.limits, self.dwa.dt
        speed = min(model.BACKUP_SPEED, math.sqrt(2.0 * lim.a_max * self.backing), -self.v + lim.a_max * dt)
        speed = min(speed, self.backing / dt)
        self.v, self.w = -speed, 0.0
        self.backing -= speed * dt
        if self.backing <= 1e-9 or speed <= 0.0:
            self.backing, self.t_best = None, t
        move = self._step(pose, recovery=True)
        if self.backing is None:
            self.v = 0.0
        return move

    def _stalled(self, pose, t: float) -> bool:
        """The no-progress test after the step that ended at time ``t`` [s]."""
        d_goal = float(np.hypot(*(self.goal - pose[:2])))
        remaining, restart = (d_goal, False) if self.progress is None else self.progress(pose)
        if restart:  # a new route: progress is measured along it from here, the clock runs on (Nav2's
            self.best = remaining  # progress checker does not restart when the planner re-plans)
            return t - self.t_best >= self.dwa.stall_time - 1e-9
        if remaining <= self.best - self.dwa.min_progress:
            self.best, self.t_best = remaining, t
            return False
        return t - self.t_best >= self.dwa.stall_time - 1e-9
