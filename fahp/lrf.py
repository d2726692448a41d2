"""Simulated laser range finder (LRF) and the candidate waypoints of Section 3.

The paper's robot carries an LRF with a 180 degree field of view sampled at
0.36 degrees, i.e. 501 beams (Eq. 11). Each beam direction P_n is an
*alternative*: the candidate waypoint on the sensing boundary at distance r_s
(Eqs. 12-13). :func:`scan` measures, by exact ray casting against the world's
segments and circles, how far each beam travels before it hits something.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import validate
from .compiled import jit
from .world import World, clearance, point_obstacle

__all__ = ["LRF", "beam_angles", "candidates", "scan"]


@dataclass(frozen=True)
class LRF:
    """Geometry of a laser range finder: number of beams and field of view.

    Parameters
    ----------
    beams : int
        Number of beams, >= 2. Default 501 (the paper's n = 1..501).
    fov : float
        Field of view [rad], 0 < fov <= 2*pi. Default pi (+-pi/2 about the
        heading). With ``fov = 2*pi`` the first and last beam coincide.

    Raises
    ------
    ValueError
        If ``beams`` is not an integer >= 2 or ``fov`` is outside (0, 2*pi].
    """

    beams: int = 501
    fov: float = np.pi

    def __post_init__(self) -> None:
        object.__setattr__(self, "beams", validate.integer(self.beams, "beams", minimum=2))
        fov = validate.finite(self.fov, "fov")
        if not 0 < fov <= 2 * np.pi:
            raise ValueError(f"fov must be in (0, 2*pi], got {fov:g}")
        object.__setattr__(self, "fov", fov)

    @property
    def resolution(self) -> float:
        """Angle between neighbouring beams [rad], ``fov / (beams - 1)`` (0.36 deg by default)."""
        return self.fov / (self.beams - 1)

    @cached_property
    def relative_angles(self) -> np.ndarray:
        """Beam angles relative to the heading [rad], ``-fov/2 + resolution * (n - 1)``, shape (beams,)."""
        out = -self.fov / 2 + self.resolution * np.arange(self.beams)
        out.setflags(write=False)
        return out

    def directions(self, heading: float) -> tuple[np.ndarray, np.ndarray]:
        """``cos P_n, sin P_n`` of every beam (Eq. 11) for a heading [rad], from cached tables.

        By the angle-sum identities, so a decision cycle needs no trigonometry
        over the 501 beams.
        """
        ux, uy = self.unit
        c, s = np.cos(heading), np.sin(heading)
        return c * ux - s * uy, s * ux + c * uy

    @cached_property
    def unit(self) -> tuple[np.ndarray, np.ndarray]:
        """Beam unit vectors ``(cos, sin)`` of :attr:`relative_angles`, in the robot frame (read-only); scans
        rotate the world instead of the 501 beams."""
        ux, uy = np.cos(self.relative_angles), np.sin(self.relative_angles)
        ux.setflags(write=False)
        uy.setflags(write=False)
        return ux, uy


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
        :func:`fahp.geometry.wrap_angle` where a wrapped angle is needed.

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


#: How far inside an obstacle [m] a pose may be (rounding of a robot that is
#: exactly on a surface) before :func:`scan` refuses it.
_INSIDE_TOL = 1e-9
#: Relative slack on the segment parameter s in [0, 1], so that a beam aimed
#: exactly at a corner hits it instead of slipping between the two edges.
_S_TOL = 1e-12
#: Rays within this angle [rad] of a segment's direction count as parallel and
#: miss it; the adjacent edges of the (closed) outline catch the hit instead.
_PARALLEL_TOL = 1e-12
#: A hit closer than this [m] means the robot touches the surface it hit.
_TOUCH_TOL = 1e-9
#: Distance [m] along a touching beam at which scan() checks whether the beam
#: really enters the obstacle or only leaves the contact point.
_PROBE = 1e-6


def _check_pose_free(world: World, x: float, y: float) -> None:
    """Raise ``ValueError`` if the position is inside an obstacle or outside the bounds."""
    idx = point_obstacle(world, x, y)
    # Cheap containment first; the exact distance only decides the rare
    # on-the-surface case, which is allowed.
    if idx != -1 and clearance(world, [x, y])[0] < -_INSIDE_TOL:
        where = "outside the bounds" if idx == -2 else f"inside {world.describe(idx)}"
        raise ValueError(f"the pose ({x:g}, {y:g}) is {where}; cannot scan from there")


@jit
def _segment_hits(ux, uy, ex, ey, wx, wy, ct, length, t_min, out):
    """``out[b]``: the nearest hit of beam b on the given segments (robot frame), as :func:`_cast_segments`.

    Per (segment, beam) numpy's operations one by one; the nearest, then
    ``maximum(t, 0)``.
    """
    for b in range(ux.shape[0]):
        best = math.inf
        for k in range(ex.shape[0]):
            denom = ux[b] * ey[k] - uy[b] * ex[k]
            if not denom < -_PARALLEL_TOL * length[k]:
                continue
            cs = wx[k] * uy[b] - wy[k] * ux[b]
            if not (cs <= -_S_TOL * denom and cs >= (1 + _S_TOL) * denom):
                continue
            t = ct[k] / denom
            if not t < t_min and not best <= t:
                best = t
        out[b] = best if best > 0.0 else 0.0  # numpy's maximum(t, 0): +0.0 for either zero


@jit
def _circle_hits(ux, uy, fx, fy, r, dist_c, t_floor, out):
    """``out[b]``: the nearest entry of beam b into the given circles (robot frame), as :func:`_cast_circles`."""
    for b in range(ux.shape[0]):
        best = math.inf
        for k in range(fx.shape[0]):
            bb = ux[b] * fx[k] + uy[b] * fy[k]
            cc = (dist_c[k] - r[k]) * (dist_c[k] + r[k])
            disc = bb * bb - cc
            ok = disc >= -1e-12 * r[k] * r[k]
            sq = math.sqrt(disc if disc >= 0.0 else 0.0)
            t1 = cc / (sq - bb) if bb < 0 else -bb - sq
            if ok and t1 >= t_floor and not best <= t1:
                best = t1
        out[b] = best if best > 0.0 else 0.0  # numpy's maximum(t, 0): +0.0 for either zero


def _cast_segments(
    world: World, x: float, y: float, heading: float, ux: np.ndarray, uy: np.ndarray, rs: float, t_min: float
) -> np.ndarray:
    """Distance along each beam to the first front-facing segment hit (inf if none).

    Parameters
    ----------
    world : World
        Supplies the segments, oriented with the free space on their right.
    x, y, heading : float
        Robot pose [m, m, rad].
    ux, uy : ndarray, shape (B,)
        Beam unit vectors in the robot frame.
    rs : float
        Sensor range [m]; segments whose bounding box is farther are culled.
    t_min : float
        Hits closer than this [m] are ignored (``-inf`` keeps them all).

    Returns
    -------
    ndarray, shape (B,)
    """
    a, e, length, lo, hi = world.segment_geometry
    out = np.empty(ux.shape)
    _scan_segments(a, e, length, lo, hi, float(x), float(y), math.cos(heading), math.sin(heading), float(rs),
                   float(t_min), ux, uy, out)
    return out


@jit
def _scan_segments(a, e, length, lo, hi, x, y, c, s, rs, t_min, ux, uy, out):
    """:func:`_cast_segments` after its look-ups: the culls, the rotation into the robot frame
    (``c, s`` the heading's cos and sin), then :func:`_segment_hits`; numpy's operations one by one.
    """
    m = a.shape[0]
    ex, ey, wx, wy, ct, ln = np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    n = 0
    for k in range(m):
        # Bounding-box cull: a segment whose box, grown by rs, misses the robot is out of range
        # for every beam.
        if not (lo[k, 0] - rs <= x and hi[k, 0] + rs >= x and lo[k, 1] - rs <= y and hi[k, 1] + rs >= y):
            continue
        wxk, wyk = a[k, 0] - x, a[k, 1] - y
        # cross(w, e) is minus the distance of the origin from the segment's line times |e|:
        # negative on the free (right) side. Back-face cull: from the obstacle side of its line an
        # edge can only be left, never entered (this is also what lets a robot standing exactly on
        # an edge see away from it).
        ctk = wxk * e[k, 1] - wyk * e[k, 0]
        if not ctk <= _INSIDE_TOL * length[k]:
            continue
        # Rotate the few kept segments into the robot frame rather than the beams into the world
        # frame (cross products are rotation invariant).
        ex[n], ey[n] = c * e[k, 0] + s * e[k, 1], c * e[k, 1] - s * e[k, 0]
        wx[n], wy[n] = c * wxk + s * wyk, c * wyk - s * wxk
        ct[n], ln[n] = ctk, length[k]
        n += 1
    # o + t d = a + s e  =>  t = cross(w, e) / cross(d, e),  s = cross(w, d) / cross(d, e).
    # Entering through the obstacle (left) side means cross(d, e) < 0, and then s in [0, 1] is
    # equivalent to denom <= cs <= 0 (with a little slack so a beam aimed exactly at a corner
    # cannot slip between two edges). No segment kept: inf for every beam.
    _segment_hits(ux, uy, ex[:n], ey[:n], wx[:n], wy[:n], ct[:n], ln[:n], t_min, out)


def _cast_circles(
    world: World, x: float, y: float, heading: float, ux: np.ndarray, uy: np.ndarray, rs: float, t_min: float
) -> np.ndarray:
    """Distance along each beam to the first circle entered (inf if none).

    Parameters
    ----------
    world : World
        Supplies the circles.
    x, y, heading : float
        Robot pose [m, m, rad].
    ux, uy : ndarray, shape (B,)
        Beam unit vectors in the robot frame.
    rs : float
        Sensor range [m]; farther circles are culled.
    t_min : float
        Hits closer than this [m] are ignored (``-inf`` keeps them all).

    Returns
    -------
    ndarray, shape (B,)
    """
    out = np.empty(ux.shape)
    _scan_circles(world.circles, float(x), float(y), math.cos(heading), math.sin(heading), float(rs),
                  max(-_INSIDE_TOL, float(t_min)), ux, uy, out)
    return out


@jit
def _scan_circles(circ, x, y, c, s, rs, t_floor, ux, uy, out):
    """:func:`_cast_circles` after its look-ups: the range cull, the rotation into the robot frame,
    then :func:`_circle_hits`; numpy's operations one by one.
    """
    m = circ.shape[0]
    fx, fy, r, dist_c = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    n = 0
    for k in range(m):
        fxk, fyk = x - circ[k, 0], y - circ[k, 1]
        d = math.hypot(fxk, fyk)
        if not d - circ[k, 2] <= rs:
            continue
        fx[n], fy[n], r[n], dist_c[n] = c * fxk + s * fyk, c * fyk - s * fxk, circ[k, 2], d
        n += 1
    # |o + t d - c|^2 = r^2  =>  t^2 + 2 b t + cc = 0; a tangent ray has disc = 0 up to rounding
    # and counts as touching. Entry root without cancellation: t1 = cc / (sq - b) when b < 0; when
    # b >= 0 the circle is behind (or the robot sits on it) and t1 = -b - sq <= 0.
    _circle_hits(ux, uy, fx[:n], fy[:n], r[:n], dist_c[:n], t_floor, out)


def scan(world: World, pose, lrf: LRF = LRF(), sensor_range: float | None = None) -> np.ndarray:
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
    lrf : LRF
        Sensor geometry.
    sensor_range : float, optional
        Maximum range [m], > 0; defaults to ``world.robot.sensor_range``.

    Returns
    -------
    ndarray, shape (beams,)
        ``min(hit distance, sensor_range)`` per beam [m]. Readings are > 0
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
        If the pose is not three finite numbers, ``sensor_range`` <= 0, or
        the pose is inside an obstacle or outside the bounds.
    """
    x, y, theta = (float(v) for v in validate.pose(pose, "pose"))
    rs = world.robot.sensor_range
    if sensor_range is not None and not (type(sensor_range) is float and sensor_range == rs):
        rs = validate.positive(sensor_range, "sensor_range")  # (the planners pass the robot's own range)
    _check_pose_free(world, x, y)
    ux, uy = lrf.unit
    t = _cast(world, x, y, theta, ux, uy, rs, -np.inf)
    # A robot standing on a surface gets t = 0 from every outline through its
    # position, e.g. both edges at a corner, though only beams that actually
    # enter an obstacle should read 0. Probe a point just along each such
    # beam; where it is free, cast again ignoring the contact. This only runs
    # when the robot touches a surface.
    touch = np.flatnonzero(t <= _TOUCH_TOL) if t.min() <= _TOUCH_TOL else ()
    if len(touch):
        ang = theta + lrf.relative_angles[touch]
        probe = np.column_stack([x + _PROBE * np.cos(ang), y + _PROBE * np.sin(ang)])
        leaves = touch[clearance(world, probe) > 0]
        if leaves.size:
            t[leaves] = _cast(world, x, y, theta, ux[leaves], uy[leaves], rs, _TOUCH_TOL)
    return np.minimum(t, rs)


def _cast(world: World, x: float, y: float, heading: float, ux, uy, rs: float, t_min: float) -> np.ndarray:
    """Nearest hit along each beam over segments and circles (inf if none); see :func:`scan`."""
    t = _cast_segments(world, x, y, heading, ux, uy, rs, t_min)
    if len(world.circles):
        t = np.minimum(t, _cast_circles(world, x, y, heading, ux, uy, rs, t_min))
    return t
