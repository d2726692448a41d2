"""Plane geometry on numpy arrays, shared by the world, the sensor and the planners.

Pure functions with no knowledge of :class:`fahp.sim.shapes.World`: polygon
outlines, signed area and simplicity, the even-odd crossing test, point-segment
and segment-segment distances and proper crossings. They broadcast over leading
axes and do not validate their inputs (the callers do, once); lengths are in
metres. The compiled loops that give many of these distances at once, bit for
bit, are in :mod:`fahp.sim._kernels`.
"""

from __future__ import annotations

import numpy as np

from ._kernels import box_grid, points_nearest, segments_blocked, segments_blocked_grid, segments_nearest

__all__ = [
    "polygon_edges",
    "signed_area",
    "check_simple_polygon",
    "crossing_parity",
    "points_in_polygon",
    "proper_crossings",
    "point_segment_distance",
    "segment_distance",
    "points_nearest",
    "segments_nearest",
    "segments_blocked",
    "box_grid",
    "segments_blocked_grid",
]


def polygon_edges(vertices: np.ndarray) -> np.ndarray:
    """Closed outline of a vertex ring as segments.

    Parameters
    ----------
    vertices : ndarray, shape (V, 2)
        Ring of vertices [m], the first not repeated at the end.

    Returns
    -------
    ndarray, shape (V, 2, 2)
        Edge k runs from ``vertices[k]`` to ``vertices[(k + 1) % V]``.
    """
    return np.stack([vertices, np.roll(vertices, -1, axis=0)], axis=1)


def signed_area(vertices: np.ndarray) -> float:
    """Shoelace signed area of a vertex ring [m^2]; positive when counter-clockwise.

    Examples
    --------
    >>> signed_area(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]))
    2.0
    """
    x, y = vertices[:, 0], vertices[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def check_simple_polygon(ring: np.ndarray) -> None:
    """Raise ``ValueError`` unless a vertex ring is a simple polygon of non-zero area.

    Parameters
    ----------
    ring : ndarray, shape (V, 2)
        Vertices [m] in either orientation, V >= 3.

    Raises
    ------
    ValueError
        ``"polygon vertices i and j coincide"``, ``"polygon edges i and j
        intersect (polygon must be simple)"`` (non-adjacent edges crossing or
        touching) or ``"polygon has zero area"``; lengths below 1e-12 of the
        ring's extent count as zero.
    """
    n = len(ring)
    seg = np.roll(ring, -1, axis=0) - ring
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    scale = float(np.max(np.abs(ring - ring.mean(axis=0)))) or 1.0
    tiny = 1e-12 * scale
    dup = np.flatnonzero(lengths <= tiny)
    if dup.size:
        i = int(dup[0])
        raise ValueError(f"polygon vertices {i} and {(i + 1) % n} coincide")
    # Non-adjacent edges must not meet; adjacent ones share exactly a vertex.
    # Checked before the area, whose shoelace sum is 0 for a symmetric bow tie.
    i, j = np.triu_indices(n, k=2)
    keep = ~((i == 0) & (j == n - 1))
    i, j = i[keep], j[keep]
    if i.size:
        bad = np.flatnonzero(segment_distance(ring[i], seg[i], ring[j], seg[j]) <= tiny)
        if bad.size:
            k = int(bad[0])
            raise ValueError(f"polygon edges {int(i[k])} and {int(j[k])} intersect (polygon must be simple)")
    if abs(signed_area(ring)) <= tiny * scale:
        raise ValueError("polygon has zero area")


def _cross(ax, ay, bx, by):
    """z-component of the 2-D cross product a x b (broadcasting)."""
    return ax * by - ay * bx


def crossing_parity(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Even-odd ray-crossing test of points against polygon edges.

    Parameters
    ----------
    points : ndarray, shape (N, 2)
        Query points [m].
    edges : ndarray, shape (E, 2, 2)
        Polygon edges [m].

    Returns
    -------
    ndarray of bool, shape (N, E)
        True where a horizontal ray from the point towards +x crosses the edge.
        Summing a row over one polygon's edges and taking the parity gives
        point-in-polygon (:func:`points_in_polygon`).
    """
    px, py = points[:, 0:1], points[:, 1:2]
    x0, y0 = edges[None, :, 0, 0], edges[None, :, 0, 1]
    x1, y1 = edges[None, :, 1, 0], edges[None, :, 1, 1]
    # Half-open rule (y0 <= py < y1 or vice versa) counts a vertex exactly
    # once and never divides by zero on horizontal edges.
    straddles = (y0 <= py) != (y1 <= py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
    return straddles & (px < x_at)


def points_in_polygon(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Whether points lie inside the closed outline ``edges`` (even-odd rule).

    Parameters
    ----------
    points : ndarray, shape (N, 2)
        Query points [m].
    edges : ndarray, shape (E, 2, 2)
        The outline of one polygon [m], e.g. from :func:`polygon_edges`.

    Returns
    -------
    ndarray of bool, shape (N,)
        Points exactly on the outline may be reported either way.

    Examples
    --------
    >>> square = polygon_edges(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]))
    >>> points_in_polygon(np.array([[0.5, 0.5], [1.5, 0.5]]), square).tolist()
    [True, False]
    """
    return np.count_nonzero(crossing_parity(points, edges), axis=1) % 2 == 1


def proper_crossings(p, d, a, e):
    """Whether segments p->p+d and a->a+e cross at a single interior point (broadcasting).

    Touching configurations (an endpoint on the other segment, collinear
    overlap) are *not* proper crossings; :func:`segment_distance` reports
    them through the endpoint distances, which are then 0.

    Examples
    --------
    >>> o, x, y = np.zeros(2), np.array([2.0, 0.0]), np.array([0.0, 2.0])
    >>> bool(proper_crossings(o, np.array([2.0, 2.0]), x, np.array([-2.0, 2.0])))
    True
    >>> bool(proper_crossings(o, x, x, y))  # they share the point (2, 0)
    False
    """
    o1 = _cross(e[..., 0], e[..., 1], p[..., 0] - a[..., 0], p[..., 1] - a[..., 1])
    o2 = _cross(e[..., 0], e[..., 1], p[..., 0] + d[..., 0] - a[..., 0], p[..., 1] + d[..., 1] - a[..., 1])
    o3 = _cross(d[..., 0], d[..., 1], a[..., 0] - p[..., 0], a[..., 1] - p[..., 1])
    o4 = _cross(d[..., 0], d[..., 1], a[..., 0] + e[..., 0] - p[..., 0], a[..., 1] + e[..., 1] - p[..., 1])
    return (o1 * o2 < 0) & (o3 * o4 < 0)


def point_segment_distance(p, a, e):
    """Euclidean distance from points p to segments a->a+e (broadcasting over leading axes).

    Degenerate segments (e = 0) are treated as the point a.

    Examples
    --------
    >>> float(point_segment_distance(np.array([1.0, 2.0]), np.zeros(2), np.array([3.0, 0.0])))
    2.0
    >>> float(point_segment_distance(np.array([6.0, 4.0]), np.zeros(2), np.array([3.0, 0.0])))
    5.0
    """
    wx, wy = p[..., 0] - a[..., 0], p[..., 1] - a[..., 1]
    ex, ey = e[..., 0], e[..., 1]
    ee = ex * ex + ey * ey
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(ee > 0, (wx * ex + wy * ey) / ee, 0.0)
    t = np.clip(t, 0.0, 1.0)
    return np.hypot(wx - t * ex, wy - t * ey)


def segment_distance(p, d, a, e):
    """Distance between segments p->p+d and a->a+e (broadcasting), 0 where they meet.

    Two segments that do not cross are closest at an endpoint of one of them,
    so the distance is the least of four point-segment distances, or 0 for a
    :func:`proper_crossings` pair.

    Examples
    --------
    >>> float(segment_distance(np.zeros(2), np.array([2.0, 0.0]), np.array([1.0, 1.0]), np.array([0.0, 3.0])))
    1.0
    """
    p, d, a, e = (np.asarray(x, dtype=float) for x in (p, d, a, e))
    # The four distances in one call on stacked operands: the same values as
    # four calls with a quarter of the numpy calls (small arrays are call-bound).
    # A fan of segments from one point (the navigation loop's feasibility
    # check) needs the distance from that point to the other segments once.
    fan = p.ndim > 1 and p.shape[0] > 1 and bool((p == p[:1]).all())
    terms = [(p + d, a, e), (a, p, d), (a + e, p, d)]
    if not fan:
        terms.insert(0, (p, a, e))
    shape = np.broadcast_shapes(p.shape, d.shape, a.shape, e.shape)
    pts, starts, vecs = (np.stack([np.broadcast_to(t[i], shape) for t in terms]) for i in range(3))
    dist = np.minimum.reduce(point_segment_distance(pts, starts, vecs))
    if fan:
        dist = np.minimum(point_segment_distance(p[:1], a, e), dist)
    return np.where(proper_crossings(p, d, a, e), 0.0, dist)
