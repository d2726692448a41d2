"""Exact clearance queries of a world: the simulator's own measure of the truth.

* :func:`clearance` -- signed distance from points to the nearest obstacle
  surface or wall (negative inside an obstacle or outside the bounds);
* :func:`segments_clearance`, :func:`segment_clearance` -- exact distance from
  line segments to the obstacles (0 when a segment touches, crosses or lies in one);
* :func:`obstacle_index`, :func:`point_obstacle` -- which obstacle holds a point.

Planners never call these on the true world (the judge, the scan and the
metrics do); the fast paths are held to the general path bit for bit by tests.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from .. import validate
from . import _kernels
from .geometry import crossing_parity

if TYPE_CHECKING:
    from .shapes import World

__all__ = ["obstacle_index", "point_obstacle", "clearance", "nearest_surface", "segments_clearance",
           "segments_clearance_owner", "segment_clearance", "in_bounds", "blockwise"]


#: Upper bound on the elements of one (rows x columns) temporary; queries on
#: many points (an occupancy grid) are processed in row blocks of this size
#: to bound memory, not to loop over single points.
_BLOCK_ELEMENTS = 1 << 20


def blockwise(func: Callable[..., Any], n_rows: int, n_cols: int, *arrays: np.ndarray):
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
    edges, _, _ = world.polygon_table
    return blockwise(lambda q: _obstacle_index(world, q), len(p), n_obs + len(edges), p)


def _obstacle_index(world: World, p: np.ndarray) -> np.ndarray:
    """Unblocked body of :func:`obstacle_index`: the compiled :func:`fahp.sim._kernels.obstacle_owner`
    (bit for bit :func:`fahp.sim._kernels.obstacle_index_reference`, the containment matrix)."""
    out = np.full(len(p), -1, dtype=int)
    if not world.obstacles or not len(p):
        return out
    edges, starts, owner = world.polygon_table
    _kernels.obstacle_owner(np.ascontiguousarray(p[:, 0], dtype=float), np.ascontiguousarray(p[:, 1], dtype=float),
                            world.rect_rows, world.rect_owner, world.circles, world.circle_owner, edges, starts,
                            owner, out)
    return out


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
    hit = _kernels.rect_or_circle(world.rect_limits, world.rect_owner, world.circles, world.circle_owner, float(x), float(y))
    if hit != -1:
        return hit
    edges, starts, owner = world.polygon_table
    if len(edges):
        crossings = np.add.reduceat(crossing_parity(np.array([[x, y]]), edges)[0].astype(np.int64), starts)
        hit = np.flatnonzero(crossings % 2 == 1)
        if hit.size:
            return int(owner[hit[0]])
    return -1


def in_bounds(world: World, p: np.ndarray) -> np.ndarray:
    """Whether points lie in the closed bounds rectangle, shape (N,)."""
    xmin, ymin, xmax, ymax = world.bounds
    return (p[:, 0] >= xmin) & (p[:, 0] <= xmax) & (p[:, 1] >= ymin) & (p[:, 1] <= ymax)


def nearest_surface(world: World, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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
    _kernels.points_nearest(np.ascontiguousarray(p), a, e, world.circles, dist, k)  # argmin over edges, then circles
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
        dist, _ = nearest_surface(world, q)
        blocked = (_obstacle_index(world, q) >= 0) | ~in_bounds(world, q)
        return np.where(blocked, -dist, dist)

    return blockwise(body, len(p), n_cols, p)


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
    _kernels.segments_nearest(P, Q - P, a, e, c, dist, k)
    owner = np.append(owners, -1)[k]  # k = -1 (nothing left): owner -1
    # Endpoints inside an obstacle cover segments lying wholly inside one
    # (both ends tested in one call; a fan's common start once).
    n = len(P)
    fan = n > 1 and bool((P == P[0]).all())
    ends = np.concatenate([P[:1] if fan else P, Q])
    idx_all, out_all = _obstacle_index(world, ends), ~in_bounds(world, ends)
    m = len(ends) - n
    for idx, out in ((idx_all[:m], out_all[:m]), (idx_all[m:], out_all[m:])):
        owner = np.where(idx >= 0, idx, np.where(out, -1, owner))
        dist = np.where((idx >= 0) | out, 0.0, dist)
    return dist, owner


#: [m] a fan segment farther than this from every obstacle surface touches none,
#: so its end lies outside every obstacle and inside the bounds, as its start does.
_TOUCH = 1e-6


#: Relative margin of the culling bounds of :func:`_fan_clearance` (round-off is ~1e-15).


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
    reach = (math.sqrt(float(ee_d.max())) + cap) * (1 + _kernels.CULL) + _kernels.CULL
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
    _kernels.fan_pairs(px, py, np.ascontiguousarray(Q, dtype=float), ax, ay, ex, ey, ee_e[near],
               float(f[near].min()) if m else math.inf, c[:, 0].copy(), c[:, 1].copy(), c[:, 2].copy(), cap, dist)
    touch = np.flatnonzero(dist <= _TOUCH)
    if touch.size:
        q = Q[touch]
        dist[touch[(_obstacle_index(world, q) >= 0) | ~in_bounds(world, q)]] = 0.0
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
            return blockwise(lambda p, q: _fan_clearance(world, p[0], q, float(cap), keep), len(P), n_cols, P, Q)
    dist, _ = blockwise(lambda p, q: _segments_clearance(world, p, q, keep), len(P), n_cols, P, Q)
    return dist if cap is None else np.minimum(dist, cap)


def segments_clearance_owner(world: World, P: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`segments_clearance` of checked (N, 2) arrays without a cap, and the obstacle index of each
    segment's nearest surface (-1 for a wall): what the judge reports."""
    n_cols = 4 * world.edge_count + len(world.circles) + len(world.obstacles)
    return blockwise(lambda p, q: _segments_clearance(world, p, q), len(P), n_cols, P, Q)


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
