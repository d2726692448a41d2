"""Route-guided navigation: a global route on the known map, a local planner that follows a carrot on it.

The split of ROS 2 Nav2 (a global planner on the map, a local controller on
the sensor): each world's obstacles are divided into the *map* (kinds in
:data:`MAP_KINDS`: walls, stations, racks, pillars) and the *unknown*
(everything else: people, boxes, unlabelled obstacles), which only the LRF
reveals. The route is :func:`fahp.shortest.shortest_path` on the map
(:func:`plan_route`); the local planner's target is the carrot
(:meth:`Route.carrot`): the point :data:`LOOKAHEAD` sensing ranges along the
route beyond the robot's projection on it. An unknown obstacle is *seen*
(and from then on known in full) once a scan hit point lies on its surface
(:func:`seen_obstacles`); when a seen obstacle comes closer than the robot
radius to the route within sensing range of the projection or to the
straight segment robot -> carrot, the route is re-planned on the map plus
every obstacle seen so far. Local planners: the AHP-family sub-goal decision
(:func:`navigate_route`, with :func:`fahp.planner.subgoal`) and the DWA
(:func:`navigate_dwa_route`). Every move is checked against the true world.
The rules and their reasons: ``docs/route.md``.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from . import validate
from .compiled import jit
from .dwa import DWA, simulate_dwa
from .geometry import point_segment_distance, segments_nearest, wrap_angle
from .lrf import LRF, scan
from .planner import Planner, make_planner, navigate
from .result import NavigationResult
from .shortest import shortest_path
from .world import Circle, Robot, World

__all__ = [
    "MAP_KINDS",
    "LOOKAHEAD",
    "ROUTE_MARGIN",
    "TOUCH_TOL",
    "split_obstacles",
    "hit_points",
    "known_world",
    "plan_route",
    "Route",
    "seen_obstacles",
    "RouteFollower",
    "navigate_route",
    "navigate_dwa_route",
    "route_planner",
]

#: Obstacle kinds on the known map; every other obstacle (people, boxes, no kind) is unknown.
MAP_KINDS = frozenset({"wall", "station", "rack", "pillar"})

#: Look-ahead of the carrot, in sensing ranges beyond the robot's projection on the route.
LOOKAHEAD = 1.0

#: [m] extra clearance asked of the route beyond the robot radius (dropped if no route keeps it).
ROUTE_MARGIN = 0.1

#: [m] a scan hit point this close to an unknown obstacle's surface means the LRF saw that obstacle.
TOUCH_TOL = 1e-6

def split_obstacles(world: World) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """Indices of the map obstacles (kind in :data:`MAP_KINDS`) and of the unknown ones."""
    known = tuple(i for i, ob in enumerate(world.obstacles) if ob.kind in MAP_KINDS)
    unknown = tuple(i for i, ob in enumerate(world.obstacles) if ob.kind not in MAP_KINDS)
    return known, unknown


def known_world(world: World, indices, start=None) -> World:
    """``world`` with only the obstacles ``indices`` (and its walls), starting from ``start`` (x, y).

    The robot is a point (radius 1e-9) so any position the real robot reached
    is a valid start; :func:`plan_route` passes the clearance to
    :func:`fahp.shortest.shortest_path` itself.
    """
    xy = world.start[:2] if start is None else (float(start[0]), float(start[1]))
    return World(f"{world.name}-known", world.bounds, tuple(world.obstacles[i] for i in sorted(indices)),
                 (xy[0], xy[1], 0.0), world.goal, Robot(1e-9, world.robot.sensor_range), description="known map")


def plan_route(world: World, indices, start=None) -> np.ndarray | None:
    """The shortest route (N, 2) from ``start`` to the goal among the obstacles ``indices``, or None.

    Planned with clearance ``radius + ROUTE_MARGIN``, else ``radius``, else
    ``radius - 1e-6`` (a robot that reached a position exactly at its
    clearance); None if even that finds no route.
    """
    return _plan(world, tuple(sorted(indices)), None if start is None else (float(start[0]), float(start[1])))


@lru_cache(maxsize=16)
def _plan(world: World, indices: tuple, start) -> np.ndarray | None:
    known = known_world(world, indices, start)
    radius = world.robot.radius
    for r in (radius + ROUTE_MARGIN, radius, radius - 1e-6):
        sp = shortest_path(known, radius=r)
        if sp.status == "ok":
            sp.path.setflags(write=False)
            return sp.path
    return None


class Route:
    """A polyline route with arc-length look-ups.

    Parameters
    ----------
    points : array_like (N, 2)
        Vertices [m], N >= 1, start first, goal last.
    """

    def __init__(self, points):
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(p) == 0:
            raise ValueError("a route needs at least one point")
        if len(p) == 1:
            p = np.vstack([p, p])
        self.points = p
        self.edges = np.diff(p, axis=0)
        self.s = np.concatenate([[0.0], np.cumsum(np.hypot(*self.edges.T))])

    @property
    def length(self) -> float:
        """Route length [m]."""
        return float(self.s[-1])

    def point_at(self, s: float) -> np.ndarray:
        """The point at arc length ``s`` (clipped to the route) [m]."""
        s = min(max(float(s), 0.0), self.length)
        i = min(int(np.searchsorted(self.s, s, side="right")) - 1, len(self.edges) - 1)
        seg = self.s[i + 1] - self.s[i]
        t = 0.0 if seg <= 0 else (s - self.s[i]) / seg
        return self.points[i] + t * self.edges[i]

    def project(self, xy, s_min: float = 0.0, s_max: float = math.inf) -> float:
        """Arc length of the route point nearest ``xy`` among those with ``s_min <= s <= s_max`` (the first if tied).

        ``s_min`` is raised to 0 and ``s_max`` lowered to the length (``s_min`` to at most ``s_max``).

        Raises
        ------
        ValueError
            If ``xy`` is not two finite numbers, ``s_min`` is NaN, or ``s_max`` is NaN or below 0
            (no route point in the window).
        """
        x, y = (float(v) for v in validate.pose(xy, "xy", sizes=(2,)))
        if math.isnan(s_min) or math.isnan(s_max) or s_max < 0:
            raise ValueError(f"the window [s_min, s_max] must hold a route point, got [{s_min!r}, {s_max!r}]")
        s_max = min(s_max, self.length)
        s_min = min(max(s_min, 0.0), s_max)
        return _project(self.points, self.edges, self.s, x, y, float(s_min), float(s_max))

    def piece(self, s0: float, s1: float) -> np.ndarray:
        """The route between arc lengths ``s0 <= s1`` as a polyline (M >= 2, 2)."""
        inner = self.points[(self.s > s0) & (self.s < s1)]
        return np.vstack([self.point_at(s0), inner, self.point_at(s1)])

    def carrot(self, s: float, lookahead: float) -> np.ndarray:
        """The carrot: the route point ``lookahead`` beyond arc length ``s`` (the goal at the end)."""
        return self.point_at(s + lookahead)


@jit
def _project(points, edges, s, x, y, s_min, s_max):
    """:meth:`Route.project`: per edge within ``[s_min, s_max]``, the foot of ``(x, y)`` clipped to the
    edge and to the interval, then the nearest by ``hypot`` (the first of equals).

    numpy's operations one by one (``np.clip`` is a maximum, then a minimum); the edge's length
    is the difference of the cumulative lengths ``s``, as ``np.diff(s)``.
    """
    best_d, best_s = math.inf, s_min
    for i in range(edges.shape[0]):
        length = s[i + 1] - s[i]
        lo = s[i] if s[i] >= s_min else s_min
        hi = s[i + 1] if s[i + 1] <= s_max else s_max
        if not lo <= hi:
            continue
        t = ((x - points[i, 0]) * edges[i, 0] + (y - points[i, 1]) * edges[i, 1]) / (length * length) \
            if length > 0 else 0.0
        t = t if t > 0.0 else 0.0
        t = t if t < 1.0 else 1.0
        si = s[i] + t * length
        si = si if si > lo else lo
        si = si if si < hi else hi
        frac = (si - s[i]) / length if length > 0 else 0.0
        d = math.hypot(points[i, 0] + frac * edges[i, 0] - x, points[i, 1] + frac * edges[i, 1] - y)
        if d < best_d:
            best_d, best_s = d, si
    return best_s


def _surface_distance(ob, pts: np.ndarray) -> np.ndarray:
    """Distance of points to an obstacle's outline [m] (from inside or outside)."""
    if isinstance(ob, Circle):
        return np.abs(np.hypot(pts[:, 0] - ob.x, pts[:, 1] - ob.y) - ob.radius)
    e = ob.edges()
    return point_segment_distance(pts[:, None, :], e[None, :, 0], (e[:, 1] - e[:, 0])[None]).min(axis=1)


def hit_points(world: World, pose, ranges, lrf: LRF) -> np.ndarray:
    """The world-frame ends (M, 2) [m] of the beams shorter than the sensing range.

    Beam b points along :meth:`fahp.lrf.LRF.directions`' ``(c ux - s uy, s ux + c uy)``, ``c, s``
    the heading's cos and sin; its end is ``pose + ranges[b]`` times that (:func:`_beam_ends`).
    """
    ranges = np.ascontiguousarray(ranges, dtype=float)
    ux, uy = lrf.unit
    if ranges.shape != ux.shape:
        raise ValueError(f"ranges must hold one reading per beam, shape {ux.shape}, got {ranges.shape}")
    heading = pose[2]
    out = np.empty((ranges.size, 2))
    n = _beam_ends(float(pose[0]), float(pose[1]), float(np.cos(heading)), float(np.sin(heading)), ux, uy, ranges,
                   world.robot.sensor_range * (1.0 - 1e-12), out)
    return out[:n]


@jit
def _beam_ends(x, y, c, s, ux, uy, ranges, limit, out):
    """:func:`hit_points`' ends into ``out``, in beam order; returns their number. numpy's
    operations one by one: the rotation as :meth:`fahp.lrf.LRF.directions` does it, then
    ``x + r * direction``."""
    n = 0
    for b in range(ranges.shape[0]):
        r = ranges[b]
        if r < limit:
            out[n, 0] = x + r * (c * ux[b] - s * uy[b])
            out[n, 1] = y + r * (s * ux[b] + c * uy[b])
            n += 1
    return n


def seen_obstacles(world: World, pose, ranges, lrf: LRF, candidates, points=None) -> set[int]:
    """The obstacles among ``candidates`` (indices) whose surface a scan hit point touches.

    A hit point is the end of a beam shorter than the sensing range
    (:func:`hit_points`, or ``points`` if the caller has them already); an
    obstacle is seen if some hit point lies within :data:`TOUCH_TOL` of its
    outline. Only the obstacle the LRF actually hit counts, never one hidden
    behind it.
    """
    pts = hit_points(world, pose, ranges, lrf) if points is None else points
    candidates = list(candidates)
    if not len(pts) or not candidates:
        return set()
    lo, hi = pts.min(axis=0) - TOUCH_TOL, pts.max(axis=0) + TOUCH_TOL
    idx = np.array(candidates, dtype=int)
    box = world.obstacle_boxes[idx]
    near = idx[(box[:, 0] <= hi[0]) & (box[:, 2] >= lo[0]) & (box[:, 1] <= hi[1]) & (box[:, 3] >= lo[1])]
    return {int(i) for i in near if _surface_distance(world.obstacles[i], pts).min() <= TOUCH_TOL}


class RouteFollower:
    """The route, the robot's progress along it and the obstacles seen so far (shared by both local planners).

    Parameters
    ----------
    world : World
        The true world (only its map obstacles and what the LRF sees are used).
    lookahead : float
        [m] carrot distance beyond the projection.

    Attributes
    ----------
    route : Route or None
        None if the map has no route to the goal.
    s : float
        [m] the robot's projection on the route (non-decreasing between re-plans).
    seen : set of int
        Unknown obstacles seen so far; ``planned`` those the current route avoids.
    replans : int
        Re-plans made.
    """

    def __init__(self, world: World, lookahead: float):
        self.world = world
        self.lookahead = float(lookahead)
        self.known, self.unknown = split_obstacles(world)
        self.seen: set[int] = set()
        self.planned: set[int] = set()
        self.replans = 0
        self.s = 0.0
        self._gap_key, self._gap = None, None  # the obstacles last measured by _blocked, and their arrays
        path = plan_route(world, self.known)
        self.route = None if path is None else Route(path)

    def update(self, pose, ranges, lrf: LRF, points=None) -> np.ndarray:
        """Record what the scan saw, re-plan if the route ahead is blocked, and return the carrot.

        ``points``: the scan's :func:`hit_points`, if the caller has them already.
        """
        self.seen |= seen_obstacles(self.world, pose, ranges, lrf, [i for i in self.unknown if i not in self.seen],
                                    points)
        r_s = self.world.robot.sensor_range
        self.s = self.route.project(pose[:2], self.s, self.s + 2 * r_s)
        carrot = self.route.carrot(self.s, self.lookahead)
        new = self.seen - self.planned
        if new and self._blocked(pose, carrot, new):
            path = plan_route(self.world, set(self.known) | self.seen, start=pose[:2])
            self.planned = set(self.seen)
            self.replans += 1
            if path is not None:  # else keep following the old route
                self.route, self.s = Route(path), 0.0
                carrot = self.route.carrot(0.0, self.lookahead)
        return carrot

    def _blocked(self, pose, carrot, obstacles) -> bool:
        """Whether ``obstacles`` come closer than the robot radius to the route ahead or to robot -> carrot."""
        r_s = self.world.robot.sensor_range
        piece = self.route.piece(self.s, self.s + r_s)
        P = np.vstack([piece[:-1], pose[:2]])
        Q = np.vstack([piece[1:], carrot])
        key = frozenset(obstacles)
        if self._gap_key != key:  # the same new obstacles cycle after cycle, until the LRF sees another
            self._gap_key, self._gap = key, _gap_arrays([self.world.obstacles[i] for i in sorted(obstacles)])
        return _clearance(self._gap, P, Q) < self.world.robot.radius


def _gap_arrays(obstacles) -> tuple:
    """What :func:`_clearance` measures against: the rects and polygons, their edges' starts and
    vectors, and the circles' ``(x, y, r)`` rows."""
    outlines = [ob for ob in obstacles if not isinstance(ob, Circle)]
    e = np.concatenate([ob.edges() for ob in outlines]) if outlines else np.empty((0, 2, 2))
    c = np.array([(ob.x, ob.y, ob.radius) for ob in obstacles if isinstance(ob, Circle)], dtype=float).reshape(-1, 3)
    return outlines, np.ascontiguousarray(e[:, 0]), e[:, 1] - e[:, 0], c


def _clearance(arrays, P: np.ndarray, Q: np.ndarray) -> float:
    """Least distance between the segments P[i] -> Q[i] and the obstacles (0 if one enters an obstacle) [m].

    :func:`fahp.geometry.segment_distance` to every outline edge and
    :func:`fahp.geometry.point_segment_distance` from every circle's centre (less
    r, at least 0), as one compiled loop (:func:`fahp.geometry.segments_nearest`); 0 if a start point lies inside a
    rect or polygon. ``arrays``: the obstacles' :func:`_gap_arrays`.
    """
    outlines, a, e, c = arrays
    if any(ob.contains(P).any() for ob in outlines):
        return 0.0
    P = np.ascontiguousarray(P, dtype=float)
    dist, nearest = np.empty(len(P)), np.empty(len(P), dtype=np.int64)
    segments_nearest(P, Q - P, a, e, c, dist, nearest)
    return float(dist.min()) if len(dist) else math.inf


def route_planner(method: str, name: str = "") -> Planner:
    """The local planner of the ``FAHP+route`` / ``AHP+route`` rows: ``RM_dist``, adaptive radius on.

    The model's settings otherwise (:mod:`fahp.model`), not tuned for the route.
    """
    return make_planner(method, "dist", adaptive=True, name=name or f"{method.upper()}+route")


def navigate_route(world: World, planner: Planner, lrf: LRF = LRF(), max_steps: int = 400,
                   lookahead: float | None = None) -> NavigationResult:
    """The AHP-family sub-goal planner following a carrot on the route (``FAHP+route``, ``AHP+route``).

    The loop of :func:`fahp.planner.navigate` (its loop test included), with
    the carrot as the target of O1 and O2 instead of the goal; the robot goes
    straight to the goal once it is within sensing range and the line is clear.

    Parameters
    ----------
    world : World
    planner : Planner
        Its ``adaptive`` option is honoured (on in the benchmark's +route rows).
    lrf : LRF
    max_steps : int
        Maximum number of decisions, >= 1.
    lookahead : float, optional
        [m] carrot distance; default :data:`LOOKAHEAD` sensing ranges.

    Returns
    -------
    NavigationResult
        ``status`` ``"reached"``, ``"blocked"``, ``"looping"`` (as in
        :func:`fahp.planner.navigate`), ``"max_steps"`` or ``"no_route"``
        (the map itself has no route).
    """
    max_steps = validate.integer(max_steps, "max_steps", minimum=1)
    follower = RouteFollower(world, LOOKAHEAD * world.robot.sensor_range if lookahead is None else lookahead)
    if follower.route is None:
        start = np.asarray(world.start, dtype=float)
        return NavigationResult("no_route", start[None].copy(), np.zeros(0), planner.safety.sm_max, planner.name)
    return navigate(world, planner, lrf, max_steps, target=lambda pose, ranges: follower.update(pose, ranges, lrf))


def navigate_dwa_route(world: World, dwa: DWA = DWA(), lrf: LRF = LRF(),
                       lookahead: float | None = None) -> NavigationResult:
    """The DWA with the carrot as its goal (``DWA+route``).

    :func:`fahp.dwa.simulate_dwa`'s loop (same unicycle limits, same sensor
    memory, every executed arc checked against the true world), given two
    hooks: the window is scored towards the carrot, and progress for
    the no-progress test is the route length still ahead of the robot
    (reset at every re-plan), since a route round an obstacle may lead away
    from the goal for a while. ``status`` is ``"reached"`` (within
    ``dwa.goal_tolerance`` of the goal), ``"stalled"``, ``"max_time"`` or
    ``"no_route"``.
    """
    if not isinstance(dwa, DWA):
        raise TypeError(f"dwa must be a DWA, got {type(dwa).__name__}")
    r_s = world.robot.sensor_range
    follower = RouteFollower(world, LOOKAHEAD * r_s if lookahead is None else lookahead)
    if follower.route is None:
        pose = np.asarray(world.start, dtype=float)
        pose[2] = wrap_angle(pose[2])
        return NavigationResult("no_route", pose[None].copy(), np.zeros(0), 1.0, "DWA+route")

    def sense(pose):
        ranges = scan(world, pose, lrf, r_s)
        points = hit_points(world, pose, ranges, lrf)
        return points, follower.update(pose, ranges, lrf, points)

    replans = [0]

    def progress(pose):
        restart, replans[0] = follower.replans != replans[0], follower.replans
        return follower.route.length - follower.route.project(pose[:2], follower.s, follower.s + 2 * r_s), restart

    return simulate_dwa(world, dwa, lrf, sense=sense, progress=progress, planner="DWA+route")
