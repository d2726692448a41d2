"""A route planner's local planner in the odometry frame: its memory does not jump when the localiser corrects.

A robot that localises on a map has a pose estimate that jumps at every
correction (an AMCL update, every 0.25 m or 0.2 rad); hit points remembered
from the estimates before and after a jump are copies of one wall, shifted by
the jump, and narrow a passage the robot fits through. Nav2 keeps its local
costmap in the ``odom`` frame for this reason: the wheels' dead reckoning drifts,
but it does not jump. :class:`LocalFrame` runs a local planner there: the
carrot and the goal (map frame) are carried into the odometry frame by the
transform between the two estimates of the moment, and the move back. The
odometry frame drifts from the map without bound; whenever the robot's position
in the local planner's coordinates lies more than :data:`ANCHOR` from its map
estimate, those coordinates are moved onto the map estimate: a change of
coordinates of everything the local planner holds, which leaves every distance
between its memory and the robot as it was (:class:`Rigid`).
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple

import numpy as np

from ..angles import wrap_angle
from ..sim.loop import Move, Task

__all__ = ["FRAMES", "ANCHOR", "Rigid", "LocalFrame"]

#: Where a route planner's local planner keeps its memory (:data:`fahp.model.LOCAL_FRAME`): ``"odom"``,
#: the odometry frame (Nav2's local costmap); ``"map"``, the localised estimate's frame.
FRAMES = ("odom", "map")

#: [m] how far the local planner's coordinates may drift from the map estimate before they are moved
#: back onto it (a change of coordinates, no answer changes but for rounding and the 1 cm cells the
#: memory keeps its points in); the local planner's memory is sized for the workspace padded by this,
#: the sensing range and a metre for the estimate's own error.
ANCHOR = 1.0


class Rigid(NamedTuple):
    """A rigid motion of the plane: rotate by ``theta`` [rad] about the origin, then shift by ``(x, y)`` [m]."""

    x: float
    y: float
    theta: float

    @classmethod
    def between(cls, a, b) -> "Rigid":
        """The motion that carries pose ``a`` onto pose ``b`` (``(x, y, heading)`` each)."""
        th = float(b[2]) - float(a[2])
        c, s = math.cos(th), math.sin(th)
        return cls(float(b[0]) - (c * float(a[0]) - s * float(a[1])), float(b[1]) - (s * float(a[0]) + c * float(a[1])), th)

    def inverse(self) -> "Rigid":
        """The motion that undoes this one."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Rigid(-(c * self.x + s * self.y), -(-s * self.x + c * self.y), -self.theta)

    def then(self, other: "Rigid") -> "Rigid":
        """This motion followed by ``other``."""
        c, s = math.cos(other.theta), math.sin(other.theta)
        return Rigid(c * self.x - s * self.y + other.x, s * self.x + c * self.y + other.y, self.theta + other.theta)

    def points(self, xy) -> np.ndarray:
        """The points ``xy`` (M, 2) or (2,) moved."""
        xy = np.asarray(xy, dtype=float)
        c, s = math.cos(self.theta), math.sin(self.theta)
        x, y = xy[..., 0], xy[..., 1]
        return np.stack((c * x - s * y + self.x, s * x + c * y + self.y), axis=-1)

    def poses(self, poses) -> np.ndarray:
        """The poses (K, 3) or (3,) moved, headings wrapped to [-pi, pi)."""
        p = np.asarray(poses, dtype=float)
        out = np.empty(p.shape)
        out[..., :2] = self.points(p[..., :2])
        out[..., 2] = wrap_angle(p[..., 2] + self.theta)
        return out


class LocalFrame:
    """One run of a local planner in the odometry frame (a :class:`fahp.sim.loop.Mind`).

    Parameters
    ----------
    task : Task
        The run's task (map frame).
    begin : callable
        ``begin(task) -> mind``: starts the local planner on a task. Its mind must have a ``goal``
        attribute (the goal in its coordinates) and a ``reframe(rigid)`` method (move what it holds).

    Attributes
    ----------
    to_map, to_local : Rigid or None
        The local planner's coordinates to the map frame and back, this cycle; None while they are the
        map's own (no odometry pose is given: no noise, or no localiser).
    """

    def __init__(self, task: Task, begin: Callable):
        self.task, self.begin = task, begin
        self.mind = None
        self.anchor = Rigid(0.0, 0.0, 0.0)  # the odometry frame to the local planner's coordinates
        self.to_map = self.to_local = None

    def map(self, pose) -> np.ndarray:
        """A pose of the local planner in the map frame."""
        return pose if self.to_map is None else self.to_map.poses(pose)

    def local(self, xy) -> np.ndarray:
        """A point (or points) of the map frame in the local planner's coordinates."""
        return xy if self.to_local is None else self.to_local.points(xy)

    def decide(self, percept):
        if self.mind is None:  # in the map's own frame when there is no odometry pose to keep it in
            task = self.task
            if percept.odom is not None:
                x0, y0, x1, y1 = task.bounds
                pad = ANCHOR + task.robot.sensor_range + 1.0
                task = task._replace(bounds=(x0 - pad, y0 - pad, x1 + pad, y1 + pad))
            self.mind = self.begin(task)
        if percept.odom is None:
            return self.mind.decide(percept)
        here = self.anchor.poses(percept.odom)
        if math.hypot(here[0] - percept.pose[0], here[1] - percept.pose[1]) > ANCHOR:
            shift = Rigid.between(here, percept.pose)
            self.anchor = self.anchor.then(shift)
            self.mind.reframe(shift)
            here = self.anchor.poses(percept.odom)
        self.to_map = Rigid.between(here, percept.pose)
        self.to_local = self.to_map.inverse()
        self.mind.goal = self.to_local.points(self.task.goal)
        action = self.mind.decide(percept._replace(pose=here, odom=None))
        if not isinstance(action, Move):
            return action
        sweep = None if action.sweep is None else self.to_map.points(action.sweep)
        return action._replace(poses=self.to_map.poses(action.poses), sweep=sweep)
