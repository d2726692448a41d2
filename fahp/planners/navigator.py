"""A sub-goal planner on a real robot: one decision from each LaserScan, its memory kept between calls.

:class:`Navigator` is the entry a robot's node calls: given a scan in the ``sensor_msgs/LaserScan``
convention (:class:`Scan`), the pose estimate in the odometry frame and the goal in the same frame, it
returns a :class:`Command` (turn to face a sub-goal, drive to it, back up, or stop) with the cycle's
:class:`fahp.planners.cycle.Evaluation` (every candidate's objectives, score and refusal, the weights).
It decides through the same run as the simulator (:class:`fahp.planners.subgoal.Planner`'s), so a
recorded scan gives the decision the simulated robot made. The sensor is the first scan's (any beam
count, field of view and ``angle_min``); readings follow REP 117 (:meth:`Scan.readings`); the candidates
are placed at ``r_s`` (:data:`fahp.model.R_S` unless the planner declares its own), however far the
scanner sees. The adapters from message-shaped objects (:meth:`Scan.from_msg`,
:func:`pose_from_odometry`, :func:`pose_from_msg`) read attributes only: no ROS import. docs/robot.md
gives the node.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from .. import model, validate
from ..sim.loop import Move, Percept, Stop, Task
from ..sim.robot import LRF, Robot, UnicycleLimits
from .cycle import Evaluation
from .subgoal import Planner

__all__ = ["Scan", "Command", "Navigator", "yaw_from_quaternion", "quaternion_from_yaw", "pose_from_odometry",
           "pose_from_msg", "stamp_seconds", "EXTENT"]

#: [m] half the side of the square round the first pose that a navigator's memory covers when no bounds
#: are given (100 m x 100 m: a memory grid of at most 2 x 20 M cells, :class:`fahp.planners.memory.PointMap`).
EXTENT = 50.0

#: The geometry fields of a scan that must not change from the first (the sensor is the first scan's).
GEOMETRY = ("beams", "angle_min", "angle_increment", "range_min", "range_max")


def stamp_seconds(stamp) -> float:
    """[s] a ``builtin_interfaces/Time``-shaped stamp (``sec``, ``nanosec``) as one number."""
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


@dataclass(frozen=True, eq=False)
class Scan:
    """One laser scan in the ``sensor_msgs/LaserScan`` convention.

    Parameters
    ----------
    angle_min, angle_increment : float
        [rad] angle of the first beam in the laser's frame and between neighbouring beams (negative for a
        scanner that sweeps clockwise; the beams are then read in reverse).
    range_min, range_max : float
        [m] the scanner's valid readings, ``0 <= range_min < range_max``.
    ranges : array_like (beams,)
        [m] one reading per beam, >= 2 beams; REP 117's ``+inf`` (no return), ``-inf`` (too close) and
        ``nan`` (erroneous) allowed.
    stamp : float or None
        [s] the scan's time.

    Raises
    ------
    ValueError
        If a field is not finite, the increment is 0, the field of view exceeds a full turn, the ranges
        are not one-dimensional with >= 2 beams, or the range limits are out of order.
    TypeError
        If a field is not a number.
    """

    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: np.ndarray
    stamp: float | None = None

    def __post_init__(self):
        for name in ("angle_min", "angle_increment", "range_min", "range_max"):
            object.__setattr__(self, name, validate.finite(getattr(self, name), f"scan {name}"))
        if self.angle_increment == 0:
            raise ValueError("scan angle_increment must not be 0")
        if not 0 <= self.range_min < self.range_max:
            raise ValueError(f"scan range limits must satisfy 0 <= range_min < range_max, got "
                             f"{self.range_min:g} and {self.range_max:g}")
        try:
            r = np.array(self.ranges, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"scan ranges must be numbers, got {type(self.ranges).__name__}") from None
        if r.ndim != 1 or r.size < 2:
            raise ValueError(f"scan ranges must be one reading per beam, >= 2 beams, got shape {r.shape}")
        if abs(self.angle_increment) * (r.size - 1) > 2 * math.pi + 1e-6:
            raise ValueError(f"scan field of view {abs(self.angle_increment) * (r.size - 1):g} rad exceeds a full turn")
        r.setflags(write=False)
        object.__setattr__(self, "ranges", r)
        if self.stamp is not None:
            object.__setattr__(self, "stamp", validate.finite(self.stamp, "scan stamp"))

    @classmethod
    def from_msg(cls, msg) -> Scan:
        """A scan from an object shaped like ``sensor_msgs/LaserScan`` (its attributes; ``header.stamp``
        if present).

        Raises
        ------
        TypeError
            If a field is missing.
        """
        try:
            fields = {name: getattr(msg, name) for name in ("angle_min", "angle_increment", "range_min",
                                                             "range_max", "ranges")}
        except AttributeError as e:
            raise TypeError(f"not a LaserScan-shaped message: {e}") from None
        header = getattr(msg, "header", None)
        stamp = stamp_seconds(header.stamp) if header is not None and hasattr(header, "stamp") else None
        return cls(**fields, stamp=stamp)

    @property
    def beams(self) -> int:
        """The number of beams."""
        return int(self.ranges.size)

    def geometry(self) -> dict:
        """The fields that define the sensor (:data:`GEOMETRY`)."""
        return {"beams": self.beams, "angle_min": self.angle_min, "angle_increment": self.angle_increment,
                "range_min": self.range_min, "range_max": self.range_max}

    def lrf(self, yaw: float = 0.0) -> LRF:
        """The scanner as an :class:`fahp.sim.robot.LRF` whose beams run counter-clockwise from the
        first, seen from a body turned by ``-yaw`` (the laser mounted at ``yaw`` in the body's frame)."""
        first = self.angle_min if self.angle_increment > 0 else self.angle_min + self.angle_increment * (self.beams - 1)
        return LRF(beams=self.beams, fov=min(abs(self.angle_increment) * (self.beams - 1), 2 * math.pi),
                   range=self.range_max, angle_min=first + yaw)

    def readings(self, r_s: float) -> tuple[np.ndarray, np.ndarray]:
        """The readings the model decides from, counter-clockwise, and which of them are valid (REP 117).

        ``+inf`` (no return: no object within range) and a valid reading beyond ``r_s`` read ``r_s`` (the
        beam is free as far as the model looks); ``-inf`` (too close to measure) reads ``range_min`` (an
        echo: the beam is blocked); ``nan`` and a finite reading outside ``[range_min, range_max]`` are
        invalid (to be discarded, as the LaserScan message says): no echo, and no candidate on that beam.
        """
        r = self.ranges if self.angle_increment > 0 else self.ranges[::-1]
        with np.errstate(invalid="ignore"):
            valid = (np.isposinf(r) | np.isneginf(r)
                     | (np.isfinite(r) & (r >= self.range_min) & (r <= self.range_max)))
        out = np.where(np.isneginf(r), self.range_min, np.where(valid, np.minimum(r, r_s), r_s))
        return np.minimum(out, r_s).astype(float), valid


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """[rad] the heading (rotation about z) of a unit quaternion, in (-pi, pi]."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quaternion_from_yaw(yaw: float) -> tuple[float, float, float, float]:
    """``(x, y, z, w)`` of a rotation by ``yaw`` [rad] about z."""
    return 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)


def pose_from_msg(msg) -> np.ndarray:
    """``(x, y, yaw)`` [m, m, rad] of an object shaped like ``geometry_msgs/Pose``, ``PoseStamped`` or
    ``PoseWithCovariance`` (its ``pose`` is followed down to ``position`` and ``orientation``).

    Raises
    ------
    TypeError
        If the object has no position and orientation.
    ValueError
        If they are not finite or the quaternion is far from unit length.
    """
    p = msg
    for _ in range(3):
        if hasattr(p, "position") and hasattr(p, "orientation"):
            break
        p = getattr(p, "pose", None)
    if not (hasattr(p, "position") and hasattr(p, "orientation")):
        raise TypeError(f"not a Pose-shaped message: {type(msg).__name__} has no pose.position and pose.orientation")
    q = p.orientation
    values = [float(v) for v in (p.position.x, p.position.y, q.x, q.y, q.z, q.w)]
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"pose must be finite, got {values}")
    if abs(math.sqrt(sum(v * v for v in values[2:])) - 1.0) > 1e-3:
        raise ValueError(f"pose orientation must be a unit quaternion, got {values[2:]}")
    return np.array([values[0], values[1], yaw_from_quaternion(*values[2:])])


def pose_from_odometry(msg) -> np.ndarray:
    """``(x, y, yaw)`` [m, m, rad] of an object shaped like ``nav_msgs/Odometry`` (``pose.pose``)."""
    return pose_from_msg(msg)


class Command(NamedTuple):
    """What the robot is to do after one scan.

    Attributes
    ----------
    kind : {"turn", "move", "back", "stop"}
        Turn in place to face ``pose``'s heading (then scan again: the move is checked on the scan facing
        it); drive straight to ``pose``; back straight up to ``pose`` (a recovery); stop.
    pose : ndarray (3,) or None
        The base's target pose in the odometry frame [m, m, rad] (None for a stop).
    status : str or None
        Why the run ends, after this command: ``"reached"`` (the estimate is within the goal tolerance),
        ``"blocked"`` (no move left, after the recovery if the planner has one) or ``"looping"`` (back at
        the same pose :data:`fahp.planners.subgoal.LOOP_REVISITS` times; the move is still made, as in
        the simulator). None: call again with the scan taken after the command.
    evaluation : Evaluation or None
        The sub-goal decision of this scan (None when the scan only confirmed the move it had turned to
        face, or the goal was in sight and clear).
    recovery : bool
        The command is a step of the recovery (a quarter turn, backing up).
    """

    kind: str
    pose: np.ndarray | None
    status: str | None = None
    evaluation: Evaluation | None = None
    recovery: bool = False


class Navigator:
    """One sub-goal planner on a robot: a decision per scan, the memory of hit points kept between calls.

    Parameters
    ----------
    planner : Planner or str
        A sub-goal planner, or a registry name (``"fahp_safe"``, ``"fahp_dist"``, ...;
        :mod:`fahp.planners.registry`); its ``feasibility`` must be ``"sensed"``. Without its own ``r_s``
        it is read at :data:`fahp.model.R_S`.
    radius : float
        [m] the body's radius. Default 0.3 (the paper's robot).
    sensor : Scan or LRF, optional
        The scanner; default the first scan's geometry.
    mount : (x, y, yaw), optional
        [m, m, rad] the laser's pose in the base frame (``/tf_static`` base_link -> laser); default at the
        centre, facing ahead. An offset is allowed for by deciding at the laser's position with a disc of
        ``radius + |(x, y)|`` (it holds the body however the robot turns) and moving the sub-goal back.
    bounds : (xmin, ymin, xmax, ymax), optional
        [m] the odometry-frame area the memory covers; default :data:`EXTENT` round the first pose.
    limits : UnicycleLimits, optional
        The robot's speed limits (kept for the record; the decision does not use them).

    Raises
    ------
    TypeError
        If ``planner`` is not a sub-goal planner.
    ValueError
        If the planner decides from the truth, the mount is not three finite numbers, or the radius is not
        finite and > 0.
    """

    def __init__(self, planner: Planner | str = "fahp_safe", *, radius: float = 0.3, sensor: Scan | LRF | None = None,
                 mount=(0.0, 0.0, 0.0), bounds=None, limits: UnicycleLimits | None = None):
        if isinstance(planner, str):
            from .registry import build

            planner = build(planner)
        if not isinstance(planner, Planner):
            raise TypeError(f"the navigator runs a sub-goal planner (fahp.planners.subgoal.Planner), "
                            f"got {type(planner).__name__}")
        if planner.feasibility != "sensed":
            raise ValueError("a navigator decides from its scans: the planner's feasibility must be 'sensed'")
        self.planner = planner if planner.r_s is not None else replace(planner, r_s=model.R_S)
        self.radius = validate.length(radius, "robot radius")
        mount = validate.array(mount, "mount")
        if mount.shape != (3,):
            raise ValueError(f"mount must be (x, y, yaw) of the laser in the base frame, got shape {mount.shape}")
        self.mount = mount
        self.limits = UnicycleLimits() if limits is None else limits
        self.bounds = None if bounds is None else tuple(float(b) for b in validate.array(bounds, "bounds"))
        self._geometry: dict | None = None
        self.robot: Robot | None = None
        self._run = None
        self._scans = 0
        if isinstance(sensor, Scan):
            self._set_sensor(sensor)
        elif isinstance(sensor, LRF):
            self._set_lrf(sensor)
        elif sensor is not None:
            raise TypeError(f"sensor must be a Scan or an LRF, got {type(sensor).__name__}")

    @property
    def sensor(self) -> LRF | None:
        """The scanner as the planner sees it (beams counter-clockwise, angles from the base's heading)."""
        return None if self.robot is None else self.robot.sensor

    def _set_lrf(self, lrf: LRF) -> None:
        offset = float(np.hypot(self.mount[0], self.mount[1]))
        robot = Robot(self.radius + offset, lrf, self.limits)
        self.planner.radii(robot)  # refuses a scanner or body that leaves no room for a move
        self.robot = robot

    def _set_sensor(self, scan: Scan) -> None:
        self._geometry = scan.geometry()
        self._set_lrf(scan.lrf(float(self.mount[2])))

    def _check(self, scan: Scan) -> None:
        if self._geometry is None:
            if self.robot is not None:  # declared as an LRF: the scan must have its beams
                if scan.beams != self.robot.sensor.beams:
                    raise ValueError(f"scan {self._scans}: beams {scan.beams} differs from the sensor's "
                                     f"{self.robot.sensor.beams}")
                return
            self._set_sensor(scan)
            return
        for name, value in scan.geometry().items():
            if value != self._geometry[name]:
                raise ValueError(f"scan {self._scans}: {name} {value!r} differs from the sensor's "
                                 f"{self._geometry[name]!r} (taken from the first scan)")

    def laser_pose(self, pose) -> np.ndarray:
        """The laser's position with the base's heading: where the decision is made from."""
        x, y, th = pose
        c, s = math.cos(th), math.sin(th)
        return np.array([x + c * self.mount[0] - s * self.mount[1], y + s * self.mount[0] + c * self.mount[1], th])

    def base_pose(self, laser) -> np.ndarray:
        """The base's pose whose laser is at ``laser`` (the inverse of :meth:`laser_pose`)."""
        x, y, th = laser
        c, s = math.cos(th), math.sin(th)
        return np.array([x - c * self.mount[0] + s * self.mount[1], y - s * self.mount[0] - c * self.mount[1], th])

    def decide(self, scan, pose, goal) -> Command:
        """The command after one scan.

        Parameters
        ----------
        scan : Scan or LaserScan-shaped
            The scan; its geometry must be the sensor's.
        pose : array_like (3,) or Odometry-/Pose-shaped
            The base's pose estimate in the odometry frame [m, m, rad].
        goal : array_like (2,) or PoseStamped-shaped
            The goal in the same frame [m]; a new goal keeps the memory.

        Returns
        -------
        Command

        Raises
        ------
        ValueError
            If the scan's geometry differs from the sensor's, or the pose or goal is not finite, or the
            robot has left the memory's bounds.
        TypeError
            If a message lacks a field.
        """
        scan = scan if isinstance(scan, Scan) else Scan.from_msg(scan)
        self._check(scan)
        self._scans += 1
        pose = self._pose(pose, "pose")
        goal = pose_from_msg(goal)[:2] if _is_msg(goal) else validate.array(goal, "goal")
        if goal.shape != (2,):
            raise ValueError(f"goal must be (x, y), got shape {goal.shape}")
        laser = self.laser_pose(pose)
        if self._run is None:
            x, y = laser[:2]
            bounds = self.bounds or (x - EXTENT, y - EXTENT, x + EXTENT, y + EXTENT)
            self._run = self.planner.start(Task(laser.copy(), goal.copy(), self.robot, bounds))
            self._run.facing = model.FACING_TOLERANCE  # float32 beam angles: a turn of 1e-7 rad is none
        run = self._run
        run.goal = goal
        if math.hypot(goal[0] - pose[0], goal[1] - pose[1]) <= self.planner.goal_tolerance:
            return Command("stop", None, "reached")
        ranges, valid = scan.readings(run.robot.sensor_range)
        action = run.decide(Percept(self._scans - 1, laser, ranges, 1, None, valid))
        if isinstance(action, Stop):
            return Command("stop", None, action.status, run.last)
        return self._command(laser, action, run.last)

    def _command(self, laser, action: Move, evaluation) -> Command:
        end = action.poses[-1]
        target = self.base_pose(end)
        if end[0] == laser[0] and end[1] == laser[1]:
            kind = "turn"
        else:
            kind = "back" if action.recovery else "move"
        return Command(kind, target, action.stop, evaluation, action.recovery)

    @staticmethod
    def _pose(value, name: str) -> np.ndarray:
        if _is_msg(value):
            return pose_from_msg(value)
        p = validate.array(value, name)
        if p.shape != (3,):
            raise ValueError(f"{name} must be (x, y, theta), got shape {p.shape}")
        return p


def _is_msg(value) -> bool:
    """Whether ``value`` is shaped like a pose message rather than an array."""
    return hasattr(value, "pose") or hasattr(value, "position")
