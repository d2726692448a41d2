"""The simulated laser range finder (LRF) and the candidate waypoints of Section 3.

The paper's robot carries an LRF with a 180 degree field of view sampled at
0.36 degrees, i.e. 501 beams (Eq. 11). Each beam direction P_n is an
*alternative*: the candidate waypoint on the sensing boundary at distance r_s
(Eqs. 12-13). :func:`scan` measures, by exact ray casting against the world's
segments and circles, how far each beam travels before it hits something.
The sensor's geometry is :class:`fahp.sim.robot.LRF`.
"""

from __future__ import annotations

import math

import numpy as np

from .. import validate
from . import _kernels
from .clearance import clearance, point_obstacle
from .robot import LRF
from .shapes import World

__all__ = ["LRF", "beam_angles", "candidates", "scan", "can_scan"]


def beam_angles(heading: float, lrf: LRF = LRF()) -> np.ndarray:
    """Absolute direction of every beam, Eq. 11.

    P_n = theta_r - fov/2 + resolution * (n - 1), n = 1..beams.

    Parameters
    ----------
    heading : float
        Robot heading theta_r [rad].
    lrf : LRF
        Sensor geometry.

    Returns
    -------
    ndarray, shape (beams,)
        Beam angles [rad], increasing from ``heading - fov/2`` to
        ``heading + fov/2``. They are deliberately *not* wrapped to [-pi, pi):
        a continuous, monotone sequence keeps each safety zone (a run of
        free beams, Eq. 17) contiguous even when the FOV straddles +-pi. Use
        :func:`fahp.angles.wrap_angle` where a wrapped angle is needed.

    Raises
    ------
    ValueError
        If ``heading`` is not finite.
    """
    theta = validate.finite(heading, "heading")
    return theta + lrf.relative_angles


def candidates(pose, sensor_range: float, lrf: LRF = LRF()) -> np.ndarray:
    """Candidate waypoints on the sensing boundary, Eqs. 12-13.

    x_Pn = x_r + r_s cos(P_n),  y_Pn = y_r + r_s sin(P_n).

    Parameters
    ----------
    pose : array_like, shape (3,)
        Robot pose ``(x_r, y_r, theta_r)`` [m, m, rad].
    sensor_range : float
        Detection range r_s [m], > 0.
    lrf : LRF
        Sensor geometry.

    Returns
    -------
    ndarray, shape (beams, 2)
        Candidate points [m], one per beam of :func:`beam_angles`.

    Raises
    ------
    ValueError
        If the pose is not three finite numbers or ``sensor_range`` <= 0.
    """
    x, y, theta = (float(v) for v in validate.pose(pose, "pose"))
    rs = validate.positive(sensor_range, "sensor_range")
    ang = beam_angles(theta, lrf)
    return np.column_stack([x + rs * np.cos(ang), y + rs * np.sin(ang)])


#: A hit closer than this [m] means the robot touches the surface it hit.
_TOUCH_TOL = 1e-9
#: Distance [m] along a touching beam at which scan() checks whether the beam
#: really enters the obstacle or only leaves the contact point.
_PROBE = 1e-6


def _inside(world: World, x: float, y: float) -> int:
    """-1 if a scan can be taken at (x, y) (free, or on a surface), else :func:`point_obstacle`'s index."""
    idx = point_obstacle(world, x, y)
    # Cheap containment first; the exact distance only decides the rare
    # on-the-surface case, which is allowed.
    return idx if idx != -1 and clearance(world, [x, y])[0] < -_kernels.INSIDE_TOL else -1


def can_scan(world: World, pose) -> bool:
    """Whether :func:`scan` can be taken at ``pose``: its position is neither inside an obstacle nor outside
    the bounds (a planner predicting its map's scan from a poor estimate asks first)."""
    return _inside(world, float(pose[0]), float(pose[1])) == -1


def _check_pose_free(world: World, x: float, y: float) -> None:
    """Raise ``ValueError`` if the position is inside an obstacle or outside the bounds."""
    idx = _inside(world, x, y)
    if idx != -1:
        where = "outside the bounds" if idx == -2 else f"inside {world.describe(idx)}"
        raise ValueError(f"the pose ({x:g}, {y:g}) is {where}; cannot scan from there")


def scan(world: World, pose, sensor: LRF | None = None, missing=None) -> np.ndarray:
    """Range reading of every LRF beam by exact ray casting.

    Each beam of :func:`beam_angles` is cast against every segment
    (obstacle outlines and the four walls) and every circle. Segments whose
    bounding box is farther than the sensor range, segments seen from
    behind and circles out of range are culled before the beams x obstacles
    cast.

    Parameters
    ----------
    world : World
        World to scan (its segments, walls included, and circles).
    pose : array_like, shape (3,)
        Robot pose ``(x, y, heading)`` [m, m, rad].
    sensor : LRF, optional
        The sensor; default ``world.robot.sensor`` (its range r_s is the maximum reading).
    missing : array_like of bool, optional
        One flag per obstacle: the obstacles this scan does not see (the beams read what lies behind
        them), the readings of the world without them, bit for bit.

    Returns
    -------
    ndarray, shape (beams,)
        ``min(hit distance, r_s)`` per beam [m]. Readings are > 0
        whenever the robot is clear of every surface; a robot standing exactly
        on a surface (an edge, a corner, a circle) reads 0 for the beams
        that enter the obstacle and normal ranges for the others. A beam
        that merely grazes a corner or is tangent to a circle counts as a
        hit; a beam running exactly along an edge from beyond its end hits
        the outline at that end, while one starting on the edge grazes along
        it without a hit.

    Raises
    ------
    ValueError
        If the pose is not three finite numbers, the pose is inside an
        obstacle or outside the bounds, or ``missing`` does not hold one flag per obstacle.
    TypeError
        If ``sensor`` is not an :class:`LRF`.
    """
    x, y, theta = (float(v) for v in validate.pose(pose, "pose"))
    if sensor is None:
        sensor = world.robot.sensor
    elif not isinstance(sensor, LRF):
        raise TypeError(f"sensor must be an LRF, got {type(sensor).__name__}")
    rs = sensor.range
    _check_pose_free(world, x, y)
    seen = None
    if missing is not None:
        missing = np.asarray(missing, dtype=bool)
        if missing.shape != (len(world.obstacles),):
            raise ValueError(f"missing must hold one flag per obstacle, shape ({len(world.obstacles)},), "
                             f"got {missing.shape}")
        if missing.any():  # the rows of the surfaces that remain, walls (owner -1) always
            keep = np.append(~missing, True)
            seen = (keep[world.segment_owner], keep[world.circle_owner])
    ux, uy = sensor.unit
    t = _cast(world, x, y, theta, ux, uy, rs, -np.inf, seen)
    # A robot standing on a surface gets t = 0 from every outline through its
    # position, e.g. both edges at a corner, though only beams that actually
    # enter an obstacle should read 0. Probe a point just along each such
    # beam; where it is free, cast again ignoring the contact. This only runs
    # when the robot touches a surface.
    touch = np.flatnonzero(t <= _TOUCH_TOL) if t.min() <= _TOUCH_TOL else ()
    if len(touch):
        ang = theta + sensor.relative_angles[touch]
        probe = np.column_stack([x + _PROBE * np.cos(ang), y + _PROBE * np.sin(ang)])
        leaves = touch[clearance(world, probe) > 0]
        if leaves.size:
            t[leaves] = _cast(world, x, y, theta, ux[leaves], uy[leaves], rs, _TOUCH_TOL, seen)
    return np.minimum(t, rs)


def _cast(world: World, x: float, y: float, heading: float, ux, uy, rs: float, t_min: float,
          seen=None) -> np.ndarray:
    """The distance along each beam (unit vectors ``ux, uy`` in the robot frame) to the nearest front-facing
    segment or circle entered, hits closer than ``t_min`` [m] ignored; inf where none (see :func:`scan`).
    ``seen``, ``(segment rows, circle rows)`` masks, leaves the other surfaces out.

    Segments whose bounding box is farther than ``rs`` [m], segments seen from
    behind and circles out of range are culled in the kernels.
    """
    c, s = math.cos(heading), math.sin(heading)
    a, e, length, lo, hi = world.segment_geometry
    circles = world.circles
    if seen is not None:
        a, e, length, lo, hi = (np.ascontiguousarray(v[seen[0]]) for v in (a, e, length, lo, hi))
        circles = np.ascontiguousarray(circles[seen[1]])
    t = np.empty(ux.shape)
    _kernels.scan_segments(a, e, length, lo, hi, float(x), float(y), c, s, float(rs), float(t_min), ux, uy, t)
    if len(circles):
        out = np.empty(ux.shape)
        _kernels.scan_circles(circles, float(x), float(y), c, s, float(rs),
                              max(-_kernels.INSIDE_TOL, float(t_min)), ux, uy, out)
        t = np.minimum(t, out)
    return t
