"""Worlds as data: walled 2-D workspaces with rectangle, circle and polygon obstacles.

A :class:`World` is a frozen value loaded from (and saved to) a small JSON
file. Besides the geometry it answers the exact geometric questions every
planner and simulation in the package needs:

* :func:`clearance` -- distance from points to the nearest obstacle surface or
  wall (negative inside an obstacle or outside the bounds);
* :func:`segments_clearance` -- exact distance from line segments to the
  obstacles (0 when a segment touches, crosses or lies inside one);
* :func:`check_path` -- the guard that a robot of a given radius never passes
  through an obstacle;
* :func:`occupancy_grid` -- a boolean raster for grid-based planners (the
  artificial potential field of Section 6).

JSON schema
-----------
::

    {"name": "factory", "description": "optional free text",
     "bounds": [xmin, ymin, xmax, ymax],
     "obstacles": [{"rect": [x, y, width, height], "kind": "station"},
                   {"circle": [cx, cy, r], "kind": "person"},
                   {"polygon": [[x1, y1], [x2, y2], [x3, y3], ...], "kind": "box"}],
     "start": [x, y, heading_rad], "goal": [x, y],
     "robot": {"radius": 0.3, "sensor_range": 2.0},
     "route": [[x, y], ...]}

``name``, ``bounds``, ``obstacles``, ``start`` and ``goal`` are required;
``description``, ``robot`` (and each of its two keys), ``route`` and each
obstacle's ``kind`` are optional. A ``rect`` is given by its lower-left
corner; a polygon is simple, with >= 3 vertices in either orientation.
Unknown keys are rejected so that a typo cannot silently drop data.

Conventions
-----------
Lengths are in metres [m], angles in radians [rad]. Every edge returned by
:meth:`Rect.edges`, :meth:`Polygon.edges` and :attr:`World.segments` is
oriented so that the *free space lies on its right* (obstacle outlines
counter-clockwise, the four boundary walls clockwise). The laser range finder
(:mod:`fahp.lrf`) relies on this to ignore surfaces seen from behind, which is
what makes a robot standing exactly on an edge scan correctly.
"""

from __future__ import annotations

import json
import math
import os
import stat
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Callable, ClassVar, Union

import numpy as np

from . import validate
from .compiled import inline, jit
from .geometry import (
    check_simple_polygon,
    crossing_parity,
    points_in_polygon,
    points_nearest,
    polygon_edges,
    segments_nearest,
    signed_area,
)

__all__ = [
    "Robot",
    "Rect",
    "Circle",
    "Polygon",
    "Obstacle",
    "World",
    "CollisionError",
    "PathGuard",
    "world_from_dict",
    "world_to_dict",
    "load_world",
    "save_world",
    "obstacle_index",
    "point_obstacle",
    "clearance",
    "segment_clearance",
    "segments_clearance",
    "check_path",
    "occupancy_grid",
    "MIN_WORLD_SIDE",
    "MAX_WORLD_FILE_BYTES",
    "MAX_GRID_CELLS",
    "MAX_OBSTACLES",
    "MAX_POLYGON_VERTICES",
    "MAX_POLYGON_VERTICES_TOTAL",
]


# ---------------------------------------------------------------------------
# Small validation helpers
# ---------------------------------------------------------------------------


def _fmt(value: float) -> str:
    """Format a number compactly for error messages (``-1`` rather than ``-1.0``)."""
    return f"{value:g}"


def _fmt_point(xy) -> str:
    """Format a 2-D point as ``(x, y)`` for error messages."""
    return f"({_fmt(xy[0])}, {_fmt(xy[1])})"


def _kind(value: Any) -> str | None:
    """Validate the free-form drawing label of an obstacle."""
    if value is not None and not isinstance(value, str):
        raise ValueError(f"kind must be a string, got {value!r}")
    return value


# ---------------------------------------------------------------------------
# Robot and obstacles
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Robot:
    """Disc-shaped robot with a range sensor.

    Parameters
    ----------
    radius : float
        Body radius [m]; every path must keep this clearance. Default 0.3.
    sensor_range : float
        Detection range r_s of the laser range finder [m] (Eqs. 12-13).
        Default 2.0.

    Raises
    ------
    ValueError
        If either value is not finite and > 0, or ``sensor_range <= radius``
        (the robot would not see beyond its own body).
    """

    radius: float = 0.3
    sensor_range: float = 2.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", validate.length(self.radius, "robot radius"))
        object.__setattr__(self, "sensor_range", validate.length(self.sensor_range, "robot sensor_range"))
        if self.sensor_range <= self.radius:
            raise ValueError(
                f"robot sensor_range must be > radius, got sensor_range "
                f"{_fmt(self.sensor_range)} <= radius {_fmt(self.radius)}"
            )


class _Shape:
    """What every obstacle offers: its JSON type name and a containment test."""

    #: Obstacle type as written in JSON (``"rect"``, ``"circle"`` or ``"polygon"``).
    type_name: ClassVar[str]

    def contains(self, points) -> np.ndarray:
        """Whether points lie in the closed obstacle.

        Parameters
        ----------
        points : array_like, shape (N, 2)
            Query points [m].

        Returns
        -------
        ndarray of bool, shape (N,)
            A polygon uses the even-odd rule; points exactly on its outline
            may be reported either way (their :func:`clearance` is 0 regardless).
        """
        return self._contains(validate.points(points, "points", allow_empty=True))

    #: Field name -> ``check(value, what)`` applied on construction (``what`` is e.g. ``"rect x"``).
    _checks: ClassVar[dict] = {}

    def __post_init__(self) -> None:
        for name, check in self._checks.items():
            object.__setattr__(self, name, check(getattr(self, name), f"{self.type_name} {name}"))
        object.__setattr__(self, "kind", _kind(self.kind))


@dataclass(frozen=True)
class Rect(_Shape):
    """Axis-aligned rectangular obstacle.

    Parameters
    ----------
    x, y : float
        Lower-left corner [m].
    width, height : float
        Extent along x and y [m], both > 0.
    kind : str or None
        Free-form label kept for drawing (e.g. ``"station"``).

    Raises
    ------
    ValueError
        If a coordinate is not finite or a size is not > 0.
    """

    x: float
    y: float
    width: float
    height: float
    kind: str | None = None
    type_name: ClassVar[str] = "rect"
    _checks: ClassVar[dict] = {"x": validate.coordinate, "y": validate.coordinate,
                               "width": validate.length, "height": validate.length}

    def vertices(self) -> np.ndarray:
        """Corners counter-clockwise from the lower-left one, shape (4, 2) [m]."""
        x0, y0, x1, y1 = self.x, self.y, self.x + self.width, self.y + self.height
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)

    def edges(self) -> np.ndarray:
        """Outline as counter-clockwise segments, shape (4, 2, 2) [m]."""
        return polygon_edges(self.vertices())

    def _contains(self, p: np.ndarray) -> np.ndarray:
        return (
            (p[:, 0] >= self.x)
            & (p[:, 0] <= self.x + self.width)
            & (p[:, 1] >= self.y)
            & (p[:, 1] <= self.y + self.height)
        )


@dataclass(frozen=True)
class Circle(_Shape):
    """Circular obstacle (a person, a pillar).

    Parameters
    ----------
    x, y : float
        Centre [m].
    radius : float
        Radius [m], > 0.
    kind : str or None
        Free-form label kept for drawing (e.g. ``"person"``).

    Raises
    ------
    ValueError
        If the centre is not finite or the radius is not > 0.
    """

    x: float
    y: float
    radius: float
    kind: str | None = None
    type_name: ClassVar[str] = "circle"
    _checks: ClassVar[dict] = {"x": validate.coordinate, "y": validate.coordinate, "radius": validate.length}

    def edges(self) -> np.ndarray:
        """No straight edges: an empty (0, 2, 2) array."""
        return np.empty((0, 2, 2), dtype=float)

    def _contains(self, p: np.ndarray) -> np.ndarray:
        return (p[:, 0] - self.x) ** 2 + (p[:, 1] - self.y) ** 2 <= self.radius**2


@dataclass(frozen=True)
class Polygon(_Shape):
    """Simple-polygon obstacle given by its vertices in either orientation.

    Parameters
    ----------
    vertices : sequence of (float, float)
        At least three vertices [m]; the ring closes itself (do not repeat
        the first vertex). Stored as given; :meth:`edges` reorders to
        counter-clockwise.
    kind : str or None
        Free-form label kept for drawing (e.g. ``"box"``).

    Raises
    ------
    ValueError
        If there are fewer than 3 vertices, a vertex is not a finite pair,
        two consecutive vertices coincide, the area is zero or two edges
        intersect (the polygon is not simple).
    """

    vertices: tuple[tuple[float, float], ...]
    kind: str | None = None
    type_name: ClassVar[str] = "polygon"

    def __post_init__(self) -> None:
        verts = self.vertices
        if isinstance(verts, (str, bytes)) or not hasattr(verts, "__len__"):
            raise ValueError(f"polygon must be a list of [x, y] vertices, got {verts!r}")
        if len(verts) < 3:
            raise ValueError(f"polygon needs >= 3 vertices, got {len(verts)}")
        if len(verts) > MAX_POLYGON_VERTICES:
            raise ValueError(f"polygon must have at most {MAX_POLYGON_VERTICES} vertices, got {len(verts)}")
        verts = tuple(
            validate.numbers(v, f"polygon vertex {i}", 2, "[x, y]", validate.coordinate) for i, v in enumerate(verts)
        )
        object.__setattr__(self, "vertices", verts)
        object.__setattr__(self, "kind", _kind(self.kind))
        ring = np.array(verts, dtype=float)
        check_simple_polygon(ring)


    def ccw_vertices(self) -> np.ndarray:
        """Vertices in counter-clockwise order, shape (V, 2) [m]."""
        ring = np.array(self.vertices, dtype=float)
        return ring if signed_area(ring) > 0 else ring[::-1].copy()

    def edges(self) -> np.ndarray:
        """Outline as counter-clockwise segments, shape (V, 2, 2) [m]."""
        return polygon_edges(self.ccw_vertices())

    def _contains(self, p: np.ndarray) -> np.ndarray:
        return points_in_polygon(p, self.edges())


Obstacle = Union[Rect, Circle, Polygon]


# ---------------------------------------------------------------------------
# World
# ---------------------------------------------------------------------------


def _readonly(arr: np.ndarray) -> np.ndarray:
    """Mark a cached array read-only so a caller cannot corrupt the cache."""
    arr.setflags(write=False)
    return arr


def _outside(ob, bounds) -> bool:
    """Whether obstacle ``ob`` lies entirely outside ``bounds``: a circle's disc exactly, a rect or polygon by its box."""
    xmin, ymin, xmax, ymax = bounds
    if isinstance(ob, Circle):  # the centre's distance to the bounds rectangle
        return math.hypot(max(xmin - ob.x, 0.0, ob.x - xmax), max(ymin - ob.y, 0.0, ob.y - ymax)) > ob.radius
    if isinstance(ob, Rect):
        lo, hi = (ob.x, ob.y), (ob.x + ob.width, ob.y + ob.height)
    else:
        xs, ys = zip(*ob.vertices)
        lo, hi = (min(xs), min(ys)), (max(xs), max(ys))
    return lo[0] > xmax or lo[1] > ymax or hi[0] < xmin or hi[1] < ymin


@dataclass(frozen=True)
class World:
    """A walled rectangular workspace with obstacles, a start pose and a goal.

    Parameters
    ----------
    name : str
        Short identifier (e.g. ``"factory"``).
    bounds : tuple of float
        ``(xmin, ymin, xmax, ymax)`` [m]; the four sides are walls.
    obstacles : tuple of Rect, Circle, Polygon
        Obstacles; they may overlap each other and the walls.
    start : tuple of float
        Start pose ``(x, y, heading)`` [m, m, rad].
    goal : tuple of float
        Goal position ``(x, y)`` [m].
    robot : Robot
        Robot body and sensor. Default ``Robot()``.
    route : tuple of (float, float)
        Optional manufacturing route (drawn dashed; not used for planning) [m].
    description : str
        Optional free text.

    Raises
    ------
    ValueError
        If the bounds are degenerate or a side is shorter than
        :data:`MIN_WORLD_SIDE` or 4 robot radii, any value is not finite or
        a coordinate exceeds ``fahp.validate.MAX_COORD`` (1e6 m), an obstacle
        lies entirely outside the bounds (a circle's disc, a rect's or
        polygon's bounding box: it could never matter, most likely a unit or
        coordinate mistake), or the start or goal lies outside the
        bounds, inside an obstacle, or closer than ``robot.radius`` to an
        obstacle or wall. A start heading outside
        [-pi, pi) is wrapped.

    Notes
    -----
    Derived geometry (:attr:`segments`, :attr:`circles`, ...) is computed
    once and cached; the cached arrays are read-only.
    """

    name: str
    bounds: tuple[float, float, float, float]
    obstacles: tuple[Obstacle, ...]
    start: tuple[float, float, float]
    goal: tuple[float, float]
    robot: Robot = field(default_factory=Robot)
    route: tuple[tuple[float, float], ...] = ()
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a string, got {self.name!r}")
        if not isinstance(self.description, str):
            raise ValueError(f"description must be a string, got {self.description!r}")
        bounds = validate.numbers(self.bounds, "bounds", 4, "[xmin, ymin, xmax, ymax]", validate.coordinate)
        if bounds[2] <= bounds[0]:
            raise ValueError(f"bounds are degenerate: xmax {_fmt(bounds[2])} <= xmin {_fmt(bounds[0])}")
        if bounds[3] <= bounds[1]:
            raise ValueError(f"bounds are degenerate: ymax {_fmt(bounds[3])} <= ymin {_fmt(bounds[1])}")
        object.__setattr__(self, "bounds", bounds)
        if not isinstance(self.robot, Robot):
            raise ValueError(f"robot must be a Robot, got {type(self.robot).__name__}")
        side = min(bounds[2] - bounds[0], bounds[3] - bounds[1])
        need = max(MIN_WORLD_SIDE, 4 * self.robot.radius)
        if side < need:
            raise ValueError(
                f"bounds must be at least {_fmt(need)} m on each side (1 m and 4 robot radii: the planners' "
                f"goal tolerances are absolute), got {_fmt(side)} m"
            )
        obstacles = tuple(self.obstacles)
        if len(obstacles) > MAX_OBSTACLES:
            raise ValueError(f"a world must have at most {MAX_OBSTACLES} obstacles, got {len(obstacles)}")
        for i, ob in enumerate(obstacles):
            if not isinstance(ob, (Rect, Circle, Polygon)):
                raise ValueError(f"obstacle {i}: expected Rect, Circle or Polygon, got {type(ob).__name__}")
        object.__setattr__(self, "obstacles", obstacles)
        for i, ob in enumerate(obstacles):
            if _outside(ob, bounds):
                # Outside the walls it could never matter: most likely a unit or coordinate mistake.
                raise ValueError(
                    f"obstacle {i} ({ob.type_name}) lies entirely outside the bounds "
                    f"[{_fmt(bounds[0])}, {_fmt(bounds[1])}, {_fmt(bounds[2])}, {_fmt(bounds[3])}]"
                )
        x, y, heading = validate.numbers(self.start, "start", 3, "[x, y, heading]")
        start = (validate.coordinate(x, "start[0]"), validate.coordinate(y, "start[1]"), heading)
        # A huge heading (1e18) would swallow the beam offsets added to it: wrap it on load.
        object.__setattr__(self, "start", tuple(float(c) for c in validate.pose(start, "start")))
        object.__setattr__(self, "goal", validate.numbers(self.goal, "goal", 2, "[x, y]", validate.coordinate))
        route = tuple(validate.numbers(p, f"route point {i}", 2, "[x, y]", validate.coordinate) for i, p in enumerate(self.route))
        object.__setattr__(self, "route", route)
        self._check_placement("start", self.start[:2])
        self._check_placement("goal", self.goal)

    def _check_placement(self, what: str, xy: tuple[float, float]) -> None:
        """Raise ``ValueError`` unless ``xy`` is free with at least ``robot.radius`` clearance."""
        xmin, ymin, xmax, ymax = self.bounds
        if not (xmin <= xy[0] <= xmax and ymin <= xy[1] <= ymax):
            raise ValueError(
                f"{what} {_fmt_point(xy)} is outside the bounds "
                f"[{_fmt(xmin)}, {_fmt(ymin)}, {_fmt(xmax)}, {_fmt(ymax)}]"
            )
        p = np.array([xy], dtype=float)
        inside = int(obstacle_index(self, p)[0])
        if inside >= 0:
            raise ValueError(f"{what} {_fmt_point(xy)} is inside {self.describe(inside)}")
        dist, owner = _nearest_surface(self, p)
        if dist[0] < self.robot.radius:
            raise ValueError(
                f"{what} {_fmt_point(xy)} is {dist[0]:.3g} m from {self.describe(int(owner[0]))}, "
                f"closer than the robot radius {_fmt(self.robot.radius)} m"
            )

    def describe(self, index: int) -> str:
        """Human label of obstacle ``index`` for messages, or of the walls for ``-1``.

        Parameters
        ----------
        index : int
            Obstacle index into :attr:`obstacles`, or -1 for the boundary wall.

        Returns
        -------
        str
            E.g. ``"obstacle 2 (rect)"`` or ``"the boundary wall"``.
        """
        if index < 0:
            return "the boundary wall"
        return f"obstacle {index} ({self.obstacles[index].type_name})"

    # -- derived geometry -------------------------------------------------

    @cached_property
    def wall_segments(self) -> np.ndarray:
        """The four boundary walls, shape (4, 2, 2) [m], clockwise (free space on the right)."""
        xmin, ymin, xmax, ymax = self.bounds
        ring = np.array([[xmin, ymin], [xmin, ymax], [xmax, ymax], [xmax, ymin]], dtype=float)
        return _readonly(polygon_edges(ring))

    @cached_property
    def segments(self) -> np.ndarray:
        """All straight edges, shape (M, 2, 2) [m]: rect and polygon outlines, then the 4 walls.

        Obstacle outlines are counter-clockwise and walls clockwise, so the
        free space is always on the right of a segment. The walls are the
        last four rows; :attr:`segment_owner` maps each row to its obstacle.
        """
        parts = [ob.edges() for ob in self.obstacles] + [self.wall_segments]
        return _readonly(np.concatenate(parts, axis=0))

    @cached_property
    def segment_owner(self) -> np.ndarray:
        """Obstacle index of each row of :attr:`segments`, shape (M,); -1 for walls."""
        owner = [np.full(len(ob.edges()), i) for i, ob in enumerate(self.obstacles)]
        return _readonly(np.concatenate(owner + [np.full(4, -1)]).astype(int))

    @cached_property
    def surface_owner(self) -> np.ndarray:
        """:attr:`segment_owner` then :attr:`circle_owner`: the obstacle of each surface the clearance
        queries measure, edges first, shape (M + K,); -1 for walls."""
        return _readonly(np.concatenate([self.segment_owner, self.circle_owner]))

    @cached_property
    def circles(self) -> np.ndarray:
        """Circular obstacles as rows ``[cx, cy, r]``, shape (K, 3) [m]."""
        rows = [(ob.x, ob.y, ob.radius) for ob in self.obstacles if isinstance(ob, Circle)]
        return _readonly(np.array(rows, dtype=float).reshape(-1, 3))

    @cached_property
    def circle_owner(self) -> np.ndarray:
        """Obstacle index of each row of :attr:`circles`, shape (K,)."""
        idx = [i for i, ob in enumerate(self.obstacles) if isinstance(ob, Circle)]
        return _readonly(np.array(idx, dtype=int))

    @property
    def edge_count(self) -> int:
        """Number of straight segments, *including* the 4 walls (``len(segments)``)."""
        return int(self.segments.shape[0])

    @cached_property
    def _rects(self) -> np.ndarray:
        """Rect obstacles as rows ``[x0, y0, x1, y1]``, shape (R, 4) [m]."""
        rows = [
            (ob.x, ob.y, ob.x + ob.width, ob.y + ob.height) for ob in self.obstacles if isinstance(ob, Rect)
        ]
        return _readonly(np.array(rows, dtype=float).reshape(-1, 4))

    @cached_property
    def _rect_limits(self) -> np.ndarray:
        """Rect rows ``[x0, y0, -x1, -y1]``: a point p is inside iff ``row <= (px, py, -px, -py)``."""
        r = self._rects
        return _readonly(np.column_stack([r[:, 0], r[:, 1], -r[:, 2], -r[:, 3]]))

    @cached_property
    def _rect_owner(self) -> np.ndarray:
        return _readonly(np.array([i for i, ob in enumerate(self.obstacles) if isinstance(ob, Rect)], dtype=int))

    @cached_property
    def obstacle_boxes(self) -> np.ndarray:
        """Each obstacle's bounding box, rows ``[x0, y0, x1, y1]`` (N, 4) [m]: a circle's ``x -+ r``,
        ``y -+ r``; a rect's or polygon's least and greatest vertex coordinates."""
        rows = [(ob.x - ob.radius, ob.y - ob.radius, ob.x + ob.radius, ob.y + ob.radius) if isinstance(ob, Circle)
                else (*ob.edges()[:, 0].min(axis=0), *ob.edges()[:, 0].max(axis=0)) for ob in self.obstacles]
        return _readonly(np.array(rows, dtype=float).reshape(-1, 4))

    @cached_property
    def segment_geometry(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Rows of :attr:`segments` as start a (M, 2), vector e (M, 2), length |e| (M,) and box lo/hi (M, 2) [m]."""
        seg = self.segments
        a = np.ascontiguousarray(seg[:, 0])
        e = seg[:, 1] - a
        length = np.hypot(e[:, 0], e[:, 1])
        lo, hi = seg.min(axis=1), seg.max(axis=1)
        return tuple(_readonly(v) for v in (a, e, length, lo, hi))

    @cached_property
    def _poly_edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """All polygon edges (E, 2, 2), the start row of each polygon, and polygon owners."""
        polys = [(i, ob.edges()) for i, ob in enumerate(self.obstacles) if isinstance(ob, Polygon)]
        if not polys:
            return tuple(_readonly(v) for v in (np.empty((0, 2, 2)), np.empty(0, dtype=int), np.empty(0, dtype=int)))
        counts = np.array([len(e) for _, e in polys])
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        edges = np.concatenate([e for _, e in polys], axis=0)
        owner = np.array([i for i, _ in polys], dtype=int)
        return _readonly(edges), _readonly(starts), _readonly(owner)


# ---------------------------------------------------------------------------
# JSON
# ---------------------------------------------------------------------------

#: [m] smallest side of a world's bounds (also at least 4 robot radii). The goal
#: tolerances (0.1 m DWA, 0.05 m unicycle) and the geometric tolerances
#: (1e-9 m) are absolute, so a millimetre world would be "reached" at the start.
MIN_WORLD_SIDE = 1.0

#: [bytes] largest world file :func:`load_world` reads (the factory is 2 kB).
MAX_WORLD_FILE_BYTES = 10_000_000

#: Largest occupancy grid (cells) :func:`occupancy_grid` builds: the APF
#: planner keeps about ten float arrays of this size (~0.4 GB at the cap).
MAX_GRID_CELLS = 5_000_000

#: Most obstacles in a world, vertices of one polygon, and polygon vertices in
#: all: the simplicity check of a polygon costs O(vertices^2).
MAX_OBSTACLES = 10_000
MAX_POLYGON_VERTICES = 256
MAX_POLYGON_VERTICES_TOTAL = 20_000

#: Longest integer literal accepted in a world file (digits).
_MAX_INT_DIGITS = 30

_REQUIRED_KEYS = ("name", "bounds", "obstacles", "start", "goal")
_OPTIONAL_KEYS = ("robot", "route", "description")
_OBSTACLE_TYPES = ("rect", "circle", "polygon")


def _obstacle_from_dict(d: Any) -> Obstacle:
    """Build one obstacle from its JSON object (errors are prefixed by the caller)."""
    if not isinstance(d, dict):
        raise ValueError(f"must be an object like {{\"rect\": [x, y, w, h]}}, got {d!r}")
    types = sorted(k for k in d if k in _OBSTACLE_TYPES)
    unknown = sorted(k for k in d if k not in _OBSTACLE_TYPES and k != "kind")
    if unknown:
        raise ValueError(
            f"unknown obstacle type {unknown[0]!r} (expected one of 'circle', 'polygon', 'rect', plus optional 'kind')"
        )
    if len(types) != 1:
        raise ValueError(f"exactly one of 'rect', 'circle', 'polygon' expected, got {types}")
    kind = d.get("kind")
    if types[0] == "rect":
        return Rect(*validate.numbers(d["rect"], "rect", 4, "[x, y, width, height]"), kind=kind)
    if types[0] == "circle":
        return Circle(*validate.numbers(d["circle"], "circle", 3, "[cx, cy, r]"), kind=kind)
    return Polygon(d["polygon"], kind=kind)


def world_from_dict(d: dict) -> World:
    """Build a :class:`World` from its JSON-compatible dictionary.

    Parameters
    ----------
    d : dict
        Keys ``name``, ``bounds``, ``obstacles``, ``start``, ``goal``
        (required) and ``robot``, ``route``, ``description`` (optional);
        see the schema in the docstring of :mod:`fahp.world`.

    Returns
    -------
    World

    Raises
    ------
    ValueError
        On a missing or unknown key, unknown obstacle type, wrong list
        length, non-finite number, non-positive size, degenerate bounds,
        invalid polygon, or a start/goal that is out of bounds or not clear
        of obstacles by ``robot.radius``. The message names the problem, e.g.
        ``"obstacle 3: rect width must be > 0, got -1"``.
    """
    if not isinstance(d, dict):
        raise ValueError(f"world must be a JSON object, got {type(d).__name__}")
    missing = [k for k in _REQUIRED_KEYS if k not in d]
    if missing:
        raise ValueError(f"missing required key(s): {', '.join(repr(k) for k in missing)}")
    unknown = sorted(k for k in d if k not in _REQUIRED_KEYS + _OPTIONAL_KEYS)
    if unknown:
        raise ValueError(
            f"unknown key(s): {', '.join(repr(k) for k in unknown)} "
            f"(allowed: {', '.join(_REQUIRED_KEYS + _OPTIONAL_KEYS)})"
        )
    raw_obstacles = d["obstacles"]
    if not isinstance(raw_obstacles, list):
        raise ValueError(f"obstacles must be a list, got {type(raw_obstacles).__name__}")
    if len(raw_obstacles) > MAX_OBSTACLES:
        raise ValueError(f"a world must have at most {MAX_OBSTACLES} obstacles, got {len(raw_obstacles)}")
    n_vertices = sum(len(r["polygon"]) for r in raw_obstacles
                     if isinstance(r, dict) and isinstance(r.get("polygon"), list))
    if n_vertices > MAX_POLYGON_VERTICES_TOTAL:
        raise ValueError(f"a world's polygons must have at most {MAX_POLYGON_VERTICES_TOTAL} vertices in all, "
                         f"got {n_vertices}")
    obstacles = []
    for i, raw in enumerate(raw_obstacles):
        try:
            obstacles.append(_obstacle_from_dict(raw))
        except ValueError as exc:
            raise ValueError(f"obstacle {i}: {exc}") from None
    robot_d = d.get("robot", {})
    if not isinstance(robot_d, dict):
        raise ValueError(f"robot must be an object, got {robot_d!r}")
    bad = sorted(set(robot_d) - {"radius", "sensor_range"})
    if bad:
        raise ValueError(f"robot: unknown key(s) {bad} (allowed: radius, sensor_range)")
    route = d.get("route", [])
    if not isinstance(route, list):
        raise ValueError(f"route must be a list of [x, y] points, got {route!r}")
    return World(
        name=d["name"],
        bounds=d["bounds"],
        obstacles=tuple(obstacles),
        start=d["start"],
        goal=d["goal"],
        robot=Robot(**robot_d),
        route=tuple(route),
        description=d.get("description", ""),
    )


def _json_numbers(values) -> list:
    """Floats for JSON, integral ones as ints so files read ``10`` rather than ``10.0``."""
    return [int(v) if v.is_integer() and abs(v) < 2**53 else v for v in values]


def _obstacle_to_dict(ob: Obstacle) -> dict:
    """JSON object of one obstacle (``kind`` only when set)."""
    if isinstance(ob, Rect):
        out: dict = {"rect": _json_numbers((ob.x, ob.y, ob.width, ob.height))}
    elif isinstance(ob, Circle):
        out = {"circle": _json_numbers((ob.x, ob.y, ob.radius))}
    else:
        out = {"polygon": [_json_numbers(v) for v in ob.vertices]}
    if ob.kind is not None:
        out["kind"] = ob.kind
    return out


def world_to_dict(world: World) -> dict:
    """Convert a :class:`World` to its JSON-compatible dictionary.

    Parameters
    ----------
    world : World
        World to convert.

    Returns
    -------
    dict
        Keys in the stable order ``name, description, bounds, obstacles,
        start, goal, robot, route``; ``description`` and ``route`` are
        omitted when empty. ``world_from_dict(world_to_dict(w)) == w``.
    """
    out: dict = {"name": world.name}
    if world.description:
        out["description"] = world.description
    out["bounds"] = _json_numbers(world.bounds)
    out["obstacles"] = [_obstacle_to_dict(ob) for ob in world.obstacles]
    out["start"] = _json_numbers(world.start)
    out["goal"] = _json_numbers(world.goal)
    radius, sensor_range = _json_numbers((world.robot.radius, world.robot.sensor_range))
    out["robot"] = {"radius": radius, "sensor_range": sensor_range}
    if world.route:
        out["route"] = [_json_numbers(p) for p in world.route]
    return out


def _dumps(d: dict) -> str:
    """Pretty JSON with one obstacle per line, so diffs of world files stay readable."""
    compact = {"separators": (", ", ": ")}
    lines = ["{"]
    items = list(d.items())
    for n, (key, value) in enumerate(items):
        comma = "," if n < len(items) - 1 else ""
        if key == "obstacles" and value:
            lines.append('  "obstacles": [')
            lines.extend(
                f"    {json.dumps(ob, **compact)}{',' if m < len(value) - 1 else ''}" for m, ob in enumerate(value)
            )
            lines.append(f"  ]{comma}")
        else:
            lines.append(f"  {json.dumps(key)}: {json.dumps(value, **compact)}{comma}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def load_world(path: Union[str, os.PathLike]) -> World:
    """Load a world from a JSON file.

    Parameters
    ----------
    path : str or path-like
        JSON file in the schema of :func:`world_from_dict`.

    Returns
    -------
    World

    Raises
    ------
    ValueError
        If the path is not a regular file (a device, FIFO or directory is
        refused without being opened for reading), is larger than
        :data:`MAX_WORLD_FILE_BYTES`, is not UTF-8, is not valid JSON (the
        message names the file, line and column; also for nesting too deep,
        a duplicate key or an integer of more than 30 digits) or fails
        validation (the message names the file and problem).
    FileNotFoundError
        If the file does not exist.
    """
    text = _read_world_file(path)
    try:
        d = json.loads(text, object_pairs_hook=_unique_keys, parse_int=_bounded_int)
    except json.JSONDecodeError as exc:
        raise ValueError(
            f"{os.fspath(path)}: invalid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}"
        ) from None
    except RecursionError:
        raise ValueError(f"{os.fspath(path)}: invalid JSON: nested too deeply") from None
    except ValueError as exc:
        raise ValueError(f"{os.fspath(path)}: {exc}") from None
    try:
        return world_from_dict(d)
    except ValueError as exc:
        raise ValueError(f"{os.fspath(path)}: {exc}") from None


def _read_world_file(path) -> str:
    """The text of a regular file of at most MAX_WORLD_FILE_BYTES, never blocking on a FIFO or device."""
    name = os.fspath(path)
    st = os.stat(name)  # FileNotFoundError as before
    if not stat.S_ISREG(st.st_mode):
        raise ValueError(f"{name}: a world must be a regular file, not a {_file_kind(st.st_mode)}")
    if st.st_size > MAX_WORLD_FILE_BYTES:
        raise ValueError(f"{name}: a world file must be at most {MAX_WORLD_FILE_BYTES} bytes, got {st.st_size}")
    fd = os.open(name, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):  # replaced between stat and open
            raise ValueError(f"{name}: a world must be a regular file")
        data = fh.read(MAX_WORLD_FILE_BYTES + 1)
    if len(data) > MAX_WORLD_FILE_BYTES:
        raise ValueError(f"{name}: a world file must be at most {MAX_WORLD_FILE_BYTES} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{name}: not UTF-8 text (byte {exc.start})") from None


def _file_kind(mode: int) -> str:
    for test, kind in ((stat.S_ISDIR, "directory"), (stat.S_ISFIFO, "FIFO"), (stat.S_ISCHR, "character device"),
                       (stat.S_ISBLK, "block device"), (stat.S_ISSOCK, "socket")):
        if test(mode):
            return kind
    return "special file"


def _unique_keys(pairs: list) -> dict:
    """JSON object hook: a key given twice is an error, not 'the last one wins'."""
    out: dict = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"duplicate key {key!r} in a JSON object")
        out[key] = value
    return out


def _bounded_int(text: str) -> int:
    """JSON integer hook: refuse a literal longer than _MAX_INT_DIGITS digits before converting it."""
    if len(text.lstrip("-")) > _MAX_INT_DIGITS:
        raise ValueError(f"integer literal of {len(text.lstrip('-'))} digits (at most {_MAX_INT_DIGITS})")
    return int(text)


def save_world(world: World, path: Union[str, os.PathLike]) -> None:
    """Write a world to a JSON file (stable key order; round-trips through :func:`load_world`).

    Parameters
    ----------
    world : World
        World to write.
    path : str or path-like
        Destination file; overwritten.
    """
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(_dumps(world_to_dict(world)))


# ---------------------------------------------------------------------------
# Geometry queries
# ---------------------------------------------------------------------------

#: Upper bound on the elements of one (rows x columns) temporary; queries on
#: many points (an occupancy grid) are processed in row blocks of this size
#: to bound memory, not to loop over single points.
_BLOCK_ELEMENTS = 1 << 20


def _blockwise(func: Callable[..., Any], n_rows: int, n_cols: int, *arrays: np.ndarray):
    """Apply ``func`` to row blocks of ``arrays`` and concatenate the results.

    Parameters
    ----------
    func : callable
        Vectorised function of row-aligned arrays, returning an array or a
        tuple of arrays with one row per input row.
    n_rows, n_cols : int
        Size of the (rows x columns) temporaries ``func`` builds.
    *arrays : ndarray
        Row-aligned inputs.
    """
    step = max(1, _BLOCK_ELEMENTS // max(1, n_cols))
    if n_rows <= step:
        return func(*arrays)
    parts = [func(*(a[i : i + step] for a in arrays)) for i in range(0, n_rows, step)]
    if isinstance(parts[0], tuple):
        return tuple(np.concatenate(p) for p in zip(*parts))
    return np.concatenate(parts)


def obstacle_index(world: World, points) -> np.ndarray:
    """Index of the (lowest-numbered) obstacle containing each point.

    Parameters
    ----------
    world : World
        World to query.
    points : array_like, shape (N, 2)
        Query points [m].

    Returns
    -------
    ndarray of int, shape (N,)
        Obstacle index into ``world.obstacles``, or -1 where the point is in
        no obstacle. The bounds are not considered here.
    """
    p = validate.points(points, "points", allow_empty=True)
    n_obs = len(world.obstacles)
    if n_obs == 0:
        return np.full(len(p), -1, dtype=int)
    edges, _, _ = world._poly_edges
    return _blockwise(lambda q: _obstacle_index(world, q), len(p), n_obs + len(edges), p)


def _obstacle_index(world: World, p: np.ndarray) -> np.ndarray:
    """Unblocked body of :func:`obstacle_index`."""
    if not world.obstacles:
        return np.full(len(p), -1, dtype=int)
    inside = np.zeros((len(p), len(world.obstacles)), dtype=bool)
    px, py = p[:, 0:1], p[:, 1:2]
    r = world._rects
    if len(r):
        inside[:, world._rect_owner] = (px >= r[:, 0]) & (px <= r[:, 2]) & (py >= r[:, 1]) & (py <= r[:, 3])
    c = world.circles
    if len(c):
        inside[:, world.circle_owner] = (px - c[:, 0]) ** 2 + (py - c[:, 1]) ** 2 <= c[:, 2] ** 2
    edges, starts, owner = world._poly_edges
    if len(edges):
        crossings = np.add.reduceat(crossing_parity(p, edges).astype(np.int64), starts, axis=1)
        inside[:, owner] = crossings % 2 == 1
    return np.where(inside.any(axis=1), np.argmax(inside, axis=1), -1)


@jit
def _rect_or_circle(rect_limits, rect_owner, circles, circle_owner, x, y):
    """:func:`point_obstacle`'s first two tests: the owner of the first rect, else of the first
    circle, containing (x, y); -1 if none. A rect row ``[x0, y0, -x1, -y1]`` contains the point iff
    it is ``<= (x, y, -x, -y)``; a circle iff ``(cx - x)^2 + (cy - y)^2 <= r^2``."""
    for k in range(rect_limits.shape[0]):
        if rect_limits[k, 0] <= x and rect_limits[k, 1] <= y and rect_limits[k, 2] <= -x and rect_limits[k, 3] <= -y:
            return rect_owner[k]
    for k in range(circles.shape[0]):
        dx, dy = circles[k, 0] - x, circles[k, 1] - y
        if dx * dx + dy * dy <= circles[k, 2] * circles[k, 2]:
            return circle_owner[k]
    return -1


def point_obstacle(world: World, x: float, y: float) -> int:
    """Index of an obstacle containing the point (x, y), -1 if none, -2 if outside the bounds.

    Single-point fast path for a caller that asks once per step (the laser
    range finder, once per scan): it avoids the (points x obstacles) matrix
    that :func:`obstacle_index` builds, and with overlapping obstacles it may
    return any of them, not necessarily the lowest index.

    Parameters
    ----------
    world : World
        World to query.
    x, y : float
        The point [m] (not validated).

    Returns
    -------
    int
    """
    xmin, ymin, xmax, ymax = world.bounds
    if not (xmin <= x <= xmax and ymin <= y <= ymax):
        return -2
    if not world.obstacles:
        return -1
    hit = _rect_or_circle(world._rect_limits, world._rect_owner, world.circles, world.circle_owner, float(x), float(y))
    if hit != -1:
        return hit
    edges, starts, owner = world._poly_edges
    if len(edges):
        crossings = np.add.reduceat(crossing_parity(np.array([[x, y]]), edges)[0].astype(np.int64), starts)
        hit = np.flatnonzero(crossings % 2 == 1)
        if hit.size:
            return int(owner[hit[0]])
    return -1


def _in_bounds(world: World, p: np.ndarray) -> np.ndarray:
    """Whether points lie in the closed bounds rectangle, shape (N,)."""
    xmin, ymin, xmax, ymax = world.bounds
    return (p[:, 0] >= xmin) & (p[:, 0] <= xmax) & (p[:, 1] >= ymin) & (p[:, 1] <= ymax)


def _nearest_surface(world: World, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unsigned distance to the nearest segment or circle outline, and its owner.

    Returns
    -------
    dist : ndarray, shape (N,)
        Distance [m].
    owner : ndarray of int, shape (N,)
        Obstacle index of the nearest surface, -1 for a wall.
    """
    a, e, _, _, _ = world.segment_geometry
    dist, k = np.empty(len(p)), np.empty(len(p), dtype=np.int64)
    points_nearest(np.ascontiguousarray(p), a, e, world.circles, dist, k)  # argmin over edges, then circles
    return dist, world.surface_owner[k]


def clearance(world: World, points) -> np.ndarray:
    """Signed distance from points to the nearest obstacle surface or wall.

    Parameters
    ----------
    world : World
        World to query.
    points : array_like, shape (N, 2) or (2,)
        Query points [m].

    Returns
    -------
    ndarray, shape (N,)
        Exact Euclidean distance [m] to the nearest rect/polygon edge, circle
        outline or boundary wall. It is negated when the point lies inside an
        obstacle or outside the bounds; its magnitude is then the distance to
        the nearest surface, which is the penetration depth for an obstacle
        that overlaps no other one (inside overlapping obstacles it can be
        smaller). Points on a surface give 0.
    """
    p = validate.points(points, "points", allow_empty=True)
    n_cols = world.edge_count + len(world.circles) + len(world.obstacles)

    def body(q):
        dist, _ = _nearest_surface(world, q)
        blocked = (_obstacle_index(world, q) >= 0) | ~_in_bounds(world, q)
        return np.where(blocked, -dist, dist)

    return _blockwise(body, len(p), n_cols, p)


def _segments_clearance(world: World, P: np.ndarray, Q: np.ndarray, keep=None) -> tuple[np.ndarray, np.ndarray]:
    """Distance from segments P->Q to the obstacles, and the owner of the nearest one.

    A segment with an endpoint inside an obstacle or outside the bounds, or
    properly crossing an edge, gets distance 0 (touching gives 0 through the
    endpoint distances). ``keep`` = (segment mask, circle mask) restricts the
    edges and circles considered (see ``cap`` in :func:`segments_clearance`).
    """
    P = np.ascontiguousarray(P)
    a, e, _, _, _ = world.segment_geometry
    c, owners = world.circles, world.surface_owner
    if keep is not None:
        a, e, c, owners = a[keep[0]], e[keep[0]], c[keep[1]], owners[np.concatenate(keep)]
    # Per segment the least segment_distance to the edges and distance to the solid discs (from the
    # centre to the segment, less r, at least 0), and its argmin; inf and -1 if everything was culled
    # (only the endpoint tests below remain).
    dist, k = np.empty(len(P)), np.empty(len(P), dtype=np.int64)
    segments_nearest(P, Q - P, a, e, c, dist, k)
    owner = np.append(owners, -1)[k]  # k = -1 (nothing left): owner -1
    # Endpoints inside an obstacle cover segments lying wholly inside one
    # (both ends tested in one call; a fan's common start once).
    n = len(P)
    fan = n > 1 and bool((P == P[0]).all())
    ends = np.concatenate([P[:1] if fan else P, Q])
    idx_all, out_all = _obstacle_index(world, ends), ~_in_bounds(world, ends)
    m = len(ends) - n
    for idx, out in ((idx_all[:m], out_all[:m]), (idx_all[m:], out_all[m:])):
        owner = np.where(idx >= 0, idx, np.where(out, -1, owner))
        dist = np.where((idx >= 0) | out, 0.0, dist)
    return dist, owner


#: [m] a fan segment farther than this from every obstacle surface touches none,
#: so its end lies outside every obstacle and inside the bounds, as its start does.
_TOUCH = 1e-6
#: Relative margin of the culling bounds of :func:`_fan_clearance` (round-off is ~1e-15).
_CULL = 1e-9


@inline
def _clip01(t):
    """``np.clip(t, 0.0, 1.0)`` of a finite float: numpy's maximum, then minimum."""
    t = t if t > 0.0 else 0.0
    return t if t < 1.0 else 1.0


@jit
def _fan_pairs(px, py, Q, ax, ay, ex, ey, ee_e, f_min, cx, cy, cr, cap, out):
    """``out[i]``: distance of the segment (px, py) -> Q[i] to the edges and circles given, as
    :func:`_fan_clearance` computes it (values above ``cap`` may be inf).

    Per edge: from the segment's end to the edge, and from the edge's two ends to the segment;
    per circle: from its centre to the segment less r (>= 0); then at least ``f_min`` (the start
    to the nearest edge), and 0 where the segment properly crosses an edge. ``hypot`` is taken
    only where the squared distance is within ``((r + cap)(1 + _CULL))**2``. The operations are
    numpy's, one by one (``np.clip`` as :func:`_clip01`).
    """
    grow = 1.0 + _CULL
    lim = cap * grow
    lim2 = lim * lim
    m = ax.shape[0]
    for i in range(Q.shape[0]):
        dx = Q[i, 0] - px
        dy = Q[i, 1] - py
        ee_d = dx * dx + dy * dy
        qx = px + dx
        qy = py + dy
        best = math.inf
        cross = False
        # An edge or circle whose box is farther than its limit from the segment's box gives no
        # distance within the limit and no crossing: skipped (the slack covers round-off).
        lo_x, hi_x = min(px, qx), max(px, qx)
        lo_y, hi_y = min(py, qy), max(py, qy)
        slack = _CULL * (1.0 + abs(px) + abs(py) + abs(dx) + abs(dy) + lim)
        for e in range(m):
            gap = max(min(ax[e], ax[e] + ex[e]) - hi_x, lo_x - max(ax[e], ax[e] + ex[e]),
                      min(ay[e], ay[e] + ey[e]) - hi_y, lo_y - max(ay[e], ay[e] + ey[e]))
            if gap > lim + slack:
                continue
            wax = qx - ax[e]
            way = qy - ay[e]
            t = _clip01((wax * ex[e] + way * ey[e]) / ee_e[e])
            ux = wax - t * ex[e]
            uy = way - t * ey[e]
            if ux * ux + uy * uy <= lim2:
                best = min(best, math.hypot(ux, uy))
            wx0 = ax[e] - px
            wy0 = ay[e] - py
            wx1 = (ax[e] + ex[e]) - px
            wy1 = (ay[e] + ey[e]) - py
            for wx, wy in ((wx0, wy0), (wx1, wy1)):
                s = _clip01((wx * dx + wy * dy) / ee_d)
                ux = wx - s * dx
                uy = wy - s * dy
                if ux * ux + uy * uy <= lim2:
                    best = min(best, math.hypot(ux, uy))
            if not cross:
                o1 = ex[e] * (py - ay[e]) - ey[e] * (px - ax[e])
                o2 = ex[e] * way - ey[e] * wax
                o3 = dx * wy0 - dy * wx0
                o4 = dx * wy1 - dy * wx1
                cross = o1 * o2 < 0 and o3 * o4 < 0
        for c in range(cx.shape[0]):
            gap = max(cx[c] - hi_x, lo_x - cx[c], cy[c] - hi_y, lo_y - cy[c])
            if gap > (cr[c] + cap) * grow + slack:
                continue
            wx = cx[c] - px
            wy = cy[c] - py
            s = _clip01((wx * dx + wy * dy) / ee_d)
            ux = wx - s * dx
            uy = wy - s * dy
            lc = (cr[c] + cap) * grow
            if ux * ux + uy * uy <= lc * lc:
                h = math.hypot(ux, uy) - cr[c]
                best = min(best, h if h > 0.0 else 0.0)
        if m:
            best = min(best, f_min)
        out[i] = 0.0 if cross else best


def _fan_clearance(world: World, p: np.ndarray, Q: np.ndarray, cap: float, keep) -> np.ndarray:
    """``min(distance, cap)`` of segments p->Q[i] with one start ``p``: :func:`_segments_clearance`, bit for bit.

    The same pairwise values (the same arithmetic on the same operands as
    ``geometry.segment_distance``), on fewer pairs and in one compiled loop
    (:func:`_fan_pairs`): an edge or circle farther from ``p`` than the
    longest segment plus ``cap`` is skipped, and ``hypot`` (the costly call)
    is taken only where the squared distance can be below ``cap``. A skipped value exceeds
    ``cap``, so ``min(distance, cap)`` is unchanged. The endpoint tests run
    only where a segment comes within :data:`_TOUCH` of a surface: otherwise
    its end lies outside every obstacle, as ``p`` does.
    """
    n = len(Q)
    px, py = float(p[0]), float(p[1])
    if point_obstacle(world, px, py) != -1:  # start inside an obstacle or outside the bounds
        return np.zeros(n)
    D = Q - p
    dx, dy = D[:, 0:1], D[:, 1:2]
    ee_d = dx * dx + dy * dy
    a, e, _, _, _ = world.segment_geometry
    a, e = a[keep[0]], e[keep[0]]
    ax, ay, ex, ey = a[:, 0], a[:, 1], e[:, 0], e[:, 1]
    ee_e = ex * ex + ey * ey
    if not (ee_d.min() > 0 and (ee_e.size == 0 or ee_e.min() > 0)):  # a zero-length segment: the general path
        return np.minimum(_segments_clearance(world, np.broadcast_to(p, Q.shape), Q, keep)[0], cap)
    reach = (math.sqrt(float(ee_d.max())) + cap) * (1 + _CULL) + _CULL
    # point_segment_distance(p, a, e): from the fan's start to each edge (its term of segment_distance).
    wx, wy = px - ax, py - ay
    t = np.clip((wx * ex + wy * ey) / ee_e, 0.0, 1.0)
    f = np.hypot(wx - t * ex, wy - t * ey)
    near = f <= reach
    ax, ay, ex, ey, m = ax[near], ay[near], ex[near], ey[near], int(near.sum())
    c = world.circles[keep[1]]
    if len(c):
        c = c[(c[:, 0] - px) ** 2 + (c[:, 1] - py) ** 2 <= (reach + c[:, 2]) ** 2]
    if m + len(c) == 0:
        return np.full(n, cap)
    dist = np.empty(n)
    _fan_pairs(px, py, np.ascontiguousarray(Q, dtype=float), ax, ay, ex, ey, ee_e[near],
               float(f[near].min()) if m else math.inf, c[:, 0].copy(), c[:, 1].copy(), c[:, 2].copy(), cap, dist)
    touch = np.flatnonzero(dist <= _TOUCH)
    if touch.size:
        q = Q[touch]
        dist[touch[(_obstacle_index(world, q) >= 0) | ~_in_bounds(world, q)]] = 0.0
    return np.minimum(dist, cap)


def segments_clearance(world: World, P, Q, cap: float | None = None) -> np.ndarray:
    """Exact minimum distance between each segment P[i]->Q[i] and all obstacles and walls.

    Parameters
    ----------
    world : World
        World to query.
    P, Q : array_like, shape (N, 2)
        Segment start and end points [m].
    cap : float, optional
        [m] report every distance above ``cap`` as ``cap``. Edges and circles
        farther than ``cap`` from the bounding box of all the segments are
        then skipped, which makes a many-segment query near the robot (the
        navigation loop's feasibility check of 500 beams) cheap in a large world.

    Returns
    -------
    ndarray, shape (N,)
        Distance [m]; 0 when the segment touches or crosses an obstacle or
        wall, or lies (partly) inside an obstacle or outside the bounds.

    Raises
    ------
    ValueError
        If P and Q do not have the same (N, 2) shape or are not finite.
    """
    P, Q = validate.points(P, "P", allow_empty=True), validate.points(Q, "Q", allow_empty=True)
    if P.shape != Q.shape:
        raise ValueError(f"P and Q must have the same shape, got {P.shape} and {Q.shape}")
    keep = None
    n_cols = 4 * world.edge_count + len(world.circles) + len(world.obstacles)
    if cap is not None:
        if not (np.isfinite(cap) and cap >= 0):
            raise ValueError(f"cap must be a finite distance >= 0, got {cap}")
        fan = len(P) > 1 and bool((P == P[0]).all())  # the feasibility check of the free beams
        lo = (np.minimum(P[0], Q.min(axis=0)) if fan else np.minimum(P.min(axis=0), Q.min(axis=0))) - cap
        hi = (np.maximum(P[0], Q.max(axis=0)) if fan else np.maximum(P.max(axis=0), Q.max(axis=0))) + cap
        _, _, _, seg_lo, seg_hi = world.segment_geometry  # each edge's bounding box
        keep_seg = ((seg_hi >= lo) & (seg_lo <= hi)).all(axis=1)
        c = world.circles
        keep_circ = ((c[:, :2] + c[:, 2:3] >= lo) & (c[:, :2] - c[:, 2:3] <= hi)).all(axis=1)
        keep = (keep_seg, keep_circ)
        if fan:
            return _blockwise(lambda p, q: _fan_clearance(world, p[0], q, float(cap), keep), len(P), n_cols, P, Q)
    dist, _ = _blockwise(lambda p, q: _segments_clearance(world, p, q, keep), len(P), n_cols, P, Q)
    return dist if cap is None else np.minimum(dist, cap)


def segment_clearance(world: World, p, q) -> float:
    """Exact minimum distance between the segment p->q and all obstacles and walls.

    Parameters
    ----------
    world : World
        World to query.
    p, q : array_like, shape (2,)
        Segment end points [m].

    Returns
    -------
    float
        Distance [m]; 0 if the segment touches, crosses or enters an obstacle
        or wall. See :func:`segments_clearance`.
    """
    P = np.reshape(np.asarray(p, dtype=float), (1, 2))
    Q = np.reshape(np.asarray(q, dtype=float), (1, 2))
    return float(segments_clearance(world, P, Q)[0])


class CollisionError(RuntimeError):
    """A path comes closer to an obstacle or wall than the robot radius allows."""


#: Absolute tolerance of :func:`check_path` [m]: forgives rounding, not contact.
_PATH_TOL = 1e-9


def check_path(world: World, xy, radius: float) -> float:
    """Verify that a polyline keeps at least ``radius`` from every obstacle and wall.

    This is the guard every simulation calls: a robot never passes through
    an obstacle.

    Parameters
    ----------
    world : World
        World the path runs in.
    xy : array_like, shape (N, 2)
        Polyline vertices [m], N >= 1 (a single point is checked as a point).
    radius : float
        Required clearance [m], >= 0 (normally ``world.robot.radius``).

    Returns
    -------
    float
        Minimum clearance of the polyline [m].

    Raises
    ------
    CollisionError
        If some segment i (from ``xy[i]`` to ``xy[i+1]``) has clearance below
        ``radius - 1e-9``, or touches/crosses an obstacle (clearance
        <= 1e-9, which collides even with ``radius`` 0). The message names
        the first such segment, its clearance and the obstacle.
    ValueError
        If ``xy`` is not a finite (N, 2) array with N >= 1 or ``radius`` < 0.
    """
    pts = validate.points(xy, "xy", allow_empty=True)
    if len(pts) == 0:
        raise ValueError("xy must contain at least one point")
    radius = validate.non_negative(radius, "radius")
    P, Q = (pts[:-1], pts[1:]) if len(pts) > 1 else (pts, pts)
    n_cols = 4 * world.edge_count + len(world.circles) + len(world.obstacles)
    dist, owner = _blockwise(lambda p, q: _segments_clearance(world, p, q), len(P), n_cols, P, Q)
    bad = np.flatnonzero((dist < radius - _PATH_TOL) | (dist <= _PATH_TOL))
    if bad.size:
        i = int(bad[0])
        what = "touches or crosses" if dist[i] <= _PATH_TOL else f"comes within {dist[i]:.6g} m of"
        raise CollisionError(
            f"segment {i} {_fmt_point(P[i])} -> {_fmt_point(Q[i])} {what} "
            f"{world.describe(int(owner[i]))} (clearance {dist[i]:.6g} m < radius {_fmt(radius)} m)"
        )
    return float(dist.min())


class PathGuard:
    """:func:`check_path` for a run made of many short moves, skipping the moves it has already certified.

    The clearance is 1-Lipschitz: a point within ``c - radius`` of a point of
    clearance ``c`` has clearance at least ``radius``. After each exact check
    the guard keeps the ball round the checked polyline's last vertex whose
    radius is the polyline's clearance minus ``radius`` (less 2e-9 for
    rounding); a later polyline lying entirely inside that ball is certified
    without a query, and any other goes through :func:`check_path` (which
    raises :class:`CollisionError` as usual). Exactly the moves
    :func:`check_path` accepts pass.

    Parameters
    ----------
    world : World
    radius : float
        Required clearance [m], >= 0.
    """

    def __init__(self, world: World, radius: float):
        self.world = world
        self.radius = validate.non_negative(radius, "radius")
        self._centre = np.zeros(2)
        self._reach = -math.inf

    def check(self, xy) -> None:
        """Verify one polyline (N, 2), N >= 1, as :func:`check_path` does; its errors, no return value."""
        pts = validate.points(xy, "xy", allow_empty=True)
        if len(pts) and self._reach > 0:
            d = np.hypot(pts[:, 0] - self._centre[0], pts[:, 1] - self._centre[1])
            if d.max() <= self._reach:
                return
        m = check_path(self.world, pts, self.radius)
        self._centre = pts[-1].copy()
        self._reach = m - self.radius - 2.0 * _PATH_TOL


def occupancy_grid(
    world: World, resolution: float, pad: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rasterise the world into square cells.

    Parameters
    ----------
    world : World
        World to rasterise.
    resolution : float
        Cell side [m], > 0.
    pad : int
        Extra rings of cells added outside the bounds, >= 0. They are
        occupied (their centres lie outside the bounds), so ``pad=1`` lets
        :func:`scipy.ndimage.distance_transform_edt` see the walls, which
        otherwise coincide with the edge of the array. Default 0.

    Returns
    -------
    occ : ndarray of bool, shape (ny, nx)
        True where the cell centre lies inside an obstacle or outside the
        bounds; row j is ``ys[j]``, column i is ``xs[i]``.
    xs : ndarray, shape (nx,)
        Cell-centre x coordinates [m], ``xmin + resolution * (i - pad + 1/2)``.
    ys : ndarray, shape (ny,)
        Cell-centre y coordinates [m].

    Raises
    ------
    ValueError
        If ``resolution`` is not finite and > 0, or ``pad`` is not an
        integer >= 0.

    Notes
    -----
    Without padding ``nx = ceil((xmax - xmin) / resolution)``; when the
    width is not a multiple of the resolution the last column's centre may
    fall outside the bounds and is then occupied.
    """
    res = validate.positive(resolution, "resolution")
    pad = validate.integer(pad, "pad", minimum=0)
    xmin, ymin, xmax, ymax = world.bounds
    # The small slack stops 10 / 0.1 = 100.00000000000001 adding a column.
    nx = max(1, math.ceil((xmax - xmin) / res - 1e-9)) + 2 * pad
    ny = max(1, math.ceil((ymax - ymin) / res - 1e-9)) + 2 * pad
    if nx * ny > MAX_GRID_CELLS:
        raise ValueError(
            f"an occupancy grid of {nx} x {ny} cells at resolution {_fmt(res)} m exceeds the cap of "
            f"{MAX_GRID_CELLS:,} cells (e.g. {math.sqrt(MAX_GRID_CELLS) * res:.0f} m square); use a coarser resolution"
        )
    xs = xmin + res * (np.arange(nx) - pad + 0.5)
    ys = ymin + res * (np.arange(ny) - pad + 0.5)
    occ = ~(((ys >= ymin) & (ys <= ymax))[:, None] & ((xs >= xmin) & (xs <= xmax))[None, :])
    # Each obstacle is rasterised over the cells of its bounding box (plus one
    # cell), with the same point tests as obstacle_index: cost ~ covered cells,
    # not cells x obstacles.
    for ob in world.obstacles:
        if isinstance(ob, Rect):
            x1, y1 = ob.x + ob.width, ob.y + ob.height
            occ[np.ix_((ys >= ob.y) & (ys <= y1), (xs >= ob.x) & (xs <= x1))] = True
            continue
        lo, hi = ((ob.x - ob.radius, ob.y - ob.radius), (ob.x + ob.radius, ob.y + ob.radius)) if isinstance(
            ob, Circle) else (np.min(ob.vertices, axis=0), np.max(ob.vertices, axis=0))
        i0, i1 = max(0, int(np.searchsorted(xs, lo[0])) - 1), int(np.searchsorted(xs, hi[0])) + 1
        j0, j1 = max(0, int(np.searchsorted(ys, lo[1])) - 1), int(np.searchsorted(ys, hi[1])) + 1
        px, py = xs[i0:i1][None, :], ys[j0:j1][:, None]
        if not (px.size and py.size):
            continue
        if isinstance(ob, Circle):
            inside = (px - ob.x) ** 2 + (py - ob.y) ** 2 <= ob.radius**2
        else:
            gx, gy = np.meshgrid(px[0], py[:, 0])
            centres = np.column_stack([gx.ravel(), gy.ravel()])
            edges = ob.edges()
            parity = _blockwise(lambda q: points_in_polygon(q, edges),
                                len(centres), len(edges), centres)
            inside = parity.reshape(py.size, px.size)
        occ[j0:j1, i0:i1] |= inside
    return occ, xs, ys
