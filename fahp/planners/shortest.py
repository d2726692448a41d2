"""The limit: the shortest collision-free path a disc robot can take through a world.

:func:`shortest_path` gives the length of the shortest path from
``world.start`` to ``world.goal`` that keeps a clearance ``radius`` from every
obstacle and wall: no planner can do better, so it is the yardstick for
planned paths. Inflating the obstacles by ``radius`` makes the robot a point
and the problem "shortest path among circles" (corner arcs and inflated
circles), solved exactly on the tangent visibility graph with Dijkstra; arcs
are returned as circumscribed polylines of at most :data:`ARC_STEP` (5 deg)
per piece, so ``length`` is the length of a realised collision-free path and
``length / (1 + ARC_EXCESS)`` a rigorous lower bound on the true one
(:attr:`ShortestPath.lower_bound`). The returned path always passes
:func:`fahp.sim.judge.check_path` with ``radius``. Method, assumptions and error
bound: ``docs/shortest.md``.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from .. import validate
from ..sim.clearance import obstacle_index, segments_clearance
from ..sim.geometry import box_grid, segments_blocked, segments_blocked_grid
from ..sim.judge import check_path
from ..sim.shapes import World
from . import _kernels

__all__ = ["ShortestPath", "shortest_path", "remember", "ARC_STEP", "ARC_EXCESS"]

#: Largest angle [rad] spanned by one piece of the circumscribed polyline of an arc.
ARC_STEP = math.radians(5.0)

#: Relative excess of a circumscribed arc polyline over the arc itself (upper bound).
ARC_EXCESS = math.tan(ARC_STEP / 2) / (ARC_STEP / 2) - 1.0

#: Clearance tolerance [m], the same as :func:`fahp.sim.judge.check_path`'s.
_TOL = 1e-9

#: Angular tolerance [rad] for a tangent point on the boundary of a corner wedge.
_ANG_TOL = 1e-9

_TWO_PI = 2.0 * math.pi

#: Rounds of lazy arc checking before all remaining arcs are checked at once.
_LAZY_ROUNDS = 8

#: Bitangents per circle the first arrays of :func:`_bitangents` hold (a dense hall keeps about 115).
_BITANGENT_ROOM = 128


@dataclass(frozen=True)
class ShortestPath:
    """Result of :func:`shortest_path`.

    Attributes
    ----------
    length : float
        Length of ``path`` [m]; ``inf`` when unreachable.
    path : ndarray, shape (N, 2)
        Collision-free polyline from the start to the goal [m]; shape (0, 2)
        when unreachable.
    status : str
        ``"ok"`` or ``"unreachable"``.
    """

    length: float
    path: np.ndarray
    status: str

    @property
    def lower_bound(self) -> float:
        """Rigorous lower bound on the true shortest length, ``length / (1 + ARC_EXCESS)`` [m]."""
        return self.length / (1.0 + ARC_EXCESS)


# ---------------------------------------------------------------------------
# Geometry helpers
# ---------------------------------------------------------------------------


class _Checker:
    """Vectorised clearance test of many segments, culled by obstacle boxes.

    Exact for segments whose end points are outside every obstacle: such a
    segment keeps ``radius`` iff its distance to every rect/polygon edge and
    circle is >= ``radius`` (minus the tolerance) and both end points lie in
    the bounds shrunk by ``radius`` (the shrunk box is convex). Containment of
    the end points is checked separately, once per node.
    """

    def __init__(self, world: World, radius: float) -> None:
        self.radius = radius
        xmin, ymin, xmax, ymax = world.bounds
        self.inner = (xmin + radius - _TOL, ymin + radius - _TOL, xmax - radius + _TOL, ymax - radius + _TOL)
        n_obs = len(world.obstacles)
        lo = np.zeros((n_obs, 2))
        hi = np.zeros((n_obs, 2))
        circ_row = np.full(n_obs, -1)
        circ_row[world.circle_owner] = np.arange(len(world.circle_owner))
        c = world.circles
        lo[world.circle_owner] = c[:, :2] - c[:, 2:3]
        hi[world.circle_owner] = c[:, :2] + c[:, 2:3]
        starts, _, _ = _outline_groups(world)
        if len(starts):
            v = world.segments[:-4, 0]
            owners = world.segment_owner[:-4][starts]
            lo[owners] = np.minimum.reduceat(v, starts, axis=0)
            hi[owners] = np.maximum.reduceat(v, starts, axis=0)
        self.centre = 0.5 * (lo + hi)
        self.half = 0.5 * (hi - lo) + radius
        self.circ_row = circ_row
        owner = world.segment_owner[:-4]
        self.edges = np.asarray(world.segments[:-4])
        self.edge_count = np.bincount(owner, minlength=n_obs) if len(owner) else np.zeros(n_obs, dtype=int)
        self.edge_start = np.cumsum(self.edge_count) - self.edge_count
        self.circles = np.asarray(world.circles)
        self.lo, self.hi = self.centre - self.half, self.centre + self.half
        # The boxes filed on a grid of about 4 cells per obstacle (at most 256 a side), so that a segment
        # asks only the obstacles in the cells it crosses (segments_blocked_grid).
        if n_obs:
            origin, extent = self.lo.min(axis=0), self.hi.max(axis=0) - self.lo.min(axis=0)
            side = min(256, max(1, math.ceil(2.0 * math.sqrt(n_obs))))
            size = max(float(extent.max()) / side, 1e-6)
            gx, gy = (min(256, max(1, math.ceil(float(e) / size))) for e in extent)
            start, items = box_grid(self.lo, self.hi, float(origin[0]), float(origin[1]), size, gx, gy)
            self.grid = (float(origin[0]), float(origin[1]), size, gx, gy, start, items)

    def in_inner(self, p: np.ndarray) -> np.ndarray:
        """Whether points lie in the bounds shrunk by the radius."""
        x0, y0, x1, y1 = self.inner
        return (p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 1] >= y0) & (p[:, 1] <= y1)

    def blocked(self, P: np.ndarray, Q: np.ndarray) -> np.ndarray:
        """Whether each segment P[i]->Q[i] comes closer than the radius to an obstacle or wall."""
        bad = ~(self.in_inner(P) & self.in_inner(Q))
        n_obs = len(self.centre)
        if n_obs == 0 or len(P) == 0:
            return bad
        P, Q = np.ascontiguousarray(P, dtype=float), np.ascontiguousarray(Q, dtype=float)
        segments_blocked_grid(P, Q, self.lo, self.hi, self.centre, self.half, self.circ_row, self.circles,
                              self.edge_start, self.edge_count, self.edges, self.radius - _TOL, bad, *self.grid,
                              np.full(n_obs, -1, dtype=np.int64))
        return bad

    def blocked_reference(self, P: np.ndarray, Q: np.ndarray) -> np.ndarray:
        """:meth:`blocked` asking every obstacle (:func:`fahp.sim.geometry.segments_blocked`): the same verdicts."""
        bad = ~(self.in_inner(P) & self.in_inner(Q))
        if len(self.centre) == 0 or len(P) == 0:
            return bad
        P, Q = np.ascontiguousarray(P, dtype=float), np.ascontiguousarray(Q, dtype=float)
        segments_blocked(P, Q, self.lo, self.hi, self.centre, self.half, self.circ_row, self.circles,
                         self.edge_start, self.edge_count, self.edges, self.radius - _TOL, bad)
        return bad


def _arc_circles(world: World, radius: float):
    """Circles of the inflated outlines: centres (K, 2), radii, wedge start angle and span.

    Rows 0 and 1 are the start and the goal (radius 0, full circle); then one
    row per convex corner of every rect/polygon (radius ``radius``, the wedge
    between the normals of its two edges) and one per circle (``R + radius``,
    full circle).
    """
    seg = world.segments[:-4]
    _, prev, _ = _outline_groups(world)
    v = seg[:, 0]  # each outline counter-clockwise
    e_out = seg[:, 1] - seg[:, 0]
    e_in = e_out[prev]
    cr = e_in[:, 0] * e_out[:, 1] - e_in[:, 1] * e_out[:, 0]
    dt = np.sum(e_in * e_out, axis=1)
    scale = np.hypot(e_in[:, 0], e_in[:, 1]) * np.hypot(e_out[:, 0], e_out[:, 1])
    convex = cr > 1e-12 * scale
    c = world.circles
    n_c, n_v = len(c), int(convex.sum())
    centres = np.concatenate([[world.start[:2], world.goal], v[convex], c[:, :2]], axis=0)
    rho = np.concatenate([np.zeros(2), np.full(n_v, radius), c[:, 2] + radius])
    # Outward normal of a counter-clockwise edge (ex, ey) is (ey, -ex).
    lo = np.concatenate([np.zeros(2), np.arctan2(-e_in[convex, 0], e_in[convex, 1]), np.zeros(n_c)])
    span = np.concatenate([np.full(2, _TWO_PI), np.arctan2(cr[convex], dt[convex]), np.full(n_c, _TWO_PI)])
    return centres, rho, np.mod(lo, _TWO_PI), span


def _outline_groups(world: World):
    """Rows of ``world.segments`` (walls excluded) grouped by obstacle outline.

    Returns the first row of each outline, the previous row of every row
    along its outline (cyclically), and the last row of each outline.
    """
    owner = world.segment_owner[:-4]
    n = len(owner)
    if n == 0:
        empty = np.zeros(0, dtype=int)
        return empty, empty, empty
    starts = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
    ends = np.r_[starts[1:] - 1, n - 1]
    prev = np.arange(n) - 1
    prev[starts] = ends
    return starts, prev, ends


def _wedge_offset(theta: np.ndarray, lo: np.ndarray, span: np.ndarray) -> np.ndarray:
    """Angle of directions theta past their wedge's start, clamped to [0, span] [rad]."""
    t = np.mod(theta - lo, _TWO_PI)
    full = span >= _TWO_PI
    # A corner's tangent point may sit a rounding error before its wedge's start.
    t = np.where(~full & (t > _TWO_PI - 1e-6), 0.0, t)
    return np.where(full, t, np.minimum(t, span))


def _on_wedge(n: np.ndarray, lo: np.ndarray, span: np.ndarray) -> np.ndarray:
    """Whether unit directions n lie on the wedges [lo, lo + span] (spans < pi, or full circles)."""
    full = span >= _TWO_PI
    hi = lo + span
    c_lo = np.cos(lo) * n[:, 1] - np.sin(lo) * n[:, 0]  # sin of the angle from lo to n
    c_hi = n[:, 0] * np.sin(hi) - n[:, 1] * np.cos(hi)  # sin of the angle from n to hi
    return full | ((c_lo >= -_ANG_TOL) & (c_hi >= -_ANG_TOL))


def _bitangents(centres, rho, lo, span):
    """:func:`_bitangents_reference` by the compiled :func:`fahp.planners._kernels.bitangents`: the same
    arrays, bit for bit, without the (pairs x 4) temporaries."""
    K = len(centres)
    most = 2 * K * (K - 1)  # four tangents per pair at most; the wedges keep far fewer
    cap = min(most, _BITANGENT_ROOM * K + 1024)
    hi = lo + span
    args = (np.ascontiguousarray(centres, dtype=float), np.ascontiguousarray(rho, dtype=float), span >= _TWO_PI,
            np.cos(lo), np.sin(lo), np.sin(hi), np.cos(hi))
    while True:
        ii, jj = np.empty(cap, dtype=np.int64), np.empty(cap, dtype=np.int64)
        pts, nrm = np.empty((cap, 4)), np.empty((cap, 4))
        t = _kernels.bitangents(*args, ii, jj, pts, nrm)
        if t >= 0:
            return ii[:t], jj[:t], pts[:t, :2], pts[:t, 2:], nrm[:t, :2], nrm[:t, 2:]
        cap = min(most, 4 * cap)  # too many for the arrays: again, with room for four times as many


def _bitangents_reference(centres, rho, lo, span):
    """All bitangents between pairs of circles whose tangent points lie on the wedges.

    The numpy reference of :func:`_bitangents` (which gives the same arrays, bit for bit, from
    :func:`fahp.planners._kernels.bitangents`).

    Returns
    -------
    ci, cj : ndarray of int
        Circle of each end.
    pi, pj : ndarray, shape (T, 2)
        Tangent points [m].
    ni, nj : ndarray, shape (T, 2)
        Outward unit directions of the tangent points from their circle's centre.
    """
    K = len(centres)
    I, J = np.triu_indices(K, k=1)
    d = centres[J] - centres[I]
    D = np.hypot(d[:, 0], d[:, 1])
    ok = D > 1e-12
    I, J, d, D = I[ok], J[ok], d[ok], D[ok]
    u = d / D[:, None]
    v = np.column_stack([-u[:, 1], u[:, 0]])
    out = []
    point_i, point_j = rho[I] == 0, rho[J] == 0
    for s in (1.0, -1.0):
        a = (rho[I] - s * rho[J]) / D
        feasible = np.abs(a) <= 1.0
        if s < 0:  # with a point end the inner tangents repeat the outer ones
            feasible &= ~(point_i | point_j)
        b = np.sqrt(np.clip(1.0 - a * a, 0.0, None))
        for sigma in (1.0, -1.0):
            sel = feasible.copy()
            if sigma < 0:  # two points: one segment, not two
                sel &= ~(point_i & point_j)
            n = a[sel, None] * u[sel] + sigma * b[sel, None] * v[sel]
            ii, jj = I[sel], J[sel]
            ni, nj = n, s * n
            keep = _on_wedge(ni, lo[ii], span[ii]) & _on_wedge(nj, lo[jj], span[jj])
            ii, jj, ni, nj = ii[keep], jj[keep], ni[keep], nj[keep]
            pi = centres[ii] + rho[ii, None] * ni
            pj = centres[jj] + rho[jj, None] * nj
            out.append((ii, jj, pi, pj, ni, nj))
    return tuple(np.concatenate(parts) for parts in zip(*out))


def _arc_vertices(centre: np.ndarray, rho: float, theta0: float, sweep: float) -> np.ndarray:
    """Circumscribed polyline of the arc from angle theta0 over ``sweep`` (may be negative)."""
    m = max(1, math.ceil(abs(sweep) / ARC_STEP - 1e-9))
    step = sweep / m
    ang = np.concatenate([[theta0], theta0 + (np.arange(m) + 0.5) * step, [theta0 + sweep]])
    rad = np.full(m + 2, rho)
    rad[1:-1] = rho / math.cos(step / 2)
    return centre + rad[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])


def _arcs(centres, rho, lo, span, circle, offset, node):
    """Arc edges between consecutive tangent points on each circle.

    Returns the end nodes, the circle, the start angle and sweep of each arc,
    and its weight (circumscribed polyline length).
    """
    on = rho[circle] > 0
    circle, offset, node = circle[on], offset[on], node[on]
    order = np.lexsort((offset, circle))
    circle, offset, node = circle[order], offset[order], node[order]
    same = circle[1:] == circle[:-1]
    ua, ub, ck = node[:-1][same], node[1:][same], circle[:-1][same]
    t0, sw = offset[:-1][same], (offset[1:] - offset[:-1])[same]
    # Full circles also wrap from their last tangent point to the first.
    if len(circle):
        starts = np.flatnonzero(np.r_[True, ~same])
        ends = np.r_[starts[1:] - 1, len(circle) - 1]
        wrap = (span[circle[starts]] >= _TWO_PI) & (ends > starts)
        s_, e_ = starts[wrap], ends[wrap]
        ua = np.r_[ua, node[e_]]
        ub = np.r_[ub, node[s_]]
        ck = np.r_[ck, circle[e_]]
        t0 = np.r_[t0, offset[e_]]
        sw = np.r_[sw, _TWO_PI - (offset[e_] - offset[s_])]
    theta0 = lo[ck] + t0
    m = np.maximum(1, np.ceil(sw / ARC_STEP - 1e-9)).astype(int)
    weight = 2.0 * m * rho[ck] * np.tan(sw / m / 2)
    return ua, ub, ck, theta0, sw, m, weight


def _arc_blocked(checker: _Checker, centres, rho, ck, theta0, sw, m) -> np.ndarray:
    """Whether each arc's circumscribed polyline comes closer than the radius to an obstacle."""
    n_arc = len(ck)
    if n_arc == 0:
        return np.zeros(0, dtype=bool)
    n_v = m + 2
    arc_of = np.repeat(np.arange(n_arc), n_v)
    first = np.cumsum(n_v) - n_v
    idx = np.arange(arc_of.size) - first[arc_of]  # 0 .. m+1 within each arc
    mm = m[arc_of]
    step = sw[arc_of] / mm
    frac = np.where(idx == 0, 0.0, np.where(idx == mm + 1, mm, idx - 0.5))
    ang = theta0[arc_of] + frac * step
    rad = np.where((idx == 0) | (idx == mm + 1), rho[ck][arc_of], rho[ck][arc_of] / np.cos(step / 2))
    pts = centres[ck][arc_of] + rad[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
    piece = idx < mm + 1  # a piece runs from vertex idx to idx + 1
    P, Q = pts[piece], pts[np.flatnonzero(piece) + 1]
    bad = checker.blocked(P, Q)
    return np.bincount(arc_of[piece][bad], minlength=n_arc) > 0


def shortest_path(world: World, radius: float | None = None) -> ShortestPath:
    """Shortest path from ``world.start`` to ``world.goal`` keeping ``radius`` clear of everything.

    Parameters
    ----------
    world : World
        World to plan in.
    radius : float or None
        Required clearance [m], > 0; default ``world.robot.radius``.

    Returns
    -------
    ShortestPath
        ``length`` [m] and a polyline ``path`` that passes
        :func:`fahp.sim.judge.check_path` with ``radius``; status
        ``"unreachable"`` (length ``inf``, empty path) when no such path
        exists, including when the start or goal itself is closer than
        ``radius`` to an obstacle or wall. See docs/shortest.md for the
        method and its error bound (``length`` exceeds the true infimum by a
        factor of at most ``1 + ARC_EXCESS``). Results are remembered per
        (world, radius) and shared: the same world asks once
        (``shortest_path(w) is shortest_path(w)``; the path is read-only).

    Raises
    ------
    ValueError
        If ``radius`` is not finite and > 0.

    Examples
    --------
    >>> from fahp.sim.shapes import World
    >>> w = World("open", (0, 0, 10, 10), (), (1, 1, 0), (4, 5))
    >>> shortest_path(w).length
    5.0
    """
    r = world.robot.radius if radius is None else validate.positive(radius, "radius")
    key = (world, r)  # a World is frozen and hashable (its fields are stored as tuples)
    with _MEMO_LOCK:
        sp = _MEMO.get(key)
        if sp is not None:
            _MEMO.move_to_end(key)
            return sp
    sp = _shortest_path(world, r)
    sp.path.setflags(write=False)
    return _keep(key, sp)


#: Paths remembered per (world, radius), the least recently asked dropped beyond :data:`_MEMO_SIZE`: a
#: world's path is asked for by the world generator, the benchmark and the notebooks' figures.
_MEMO: OrderedDict = OrderedDict()
_MEMO_SIZE = 1024
_MEMO_LOCK = threading.Lock()


def _keep(key, sp: ShortestPath) -> ShortestPath:
    """Remember ``sp`` under ``key`` unless a path is remembered there already; return the one remembered."""
    with _MEMO_LOCK:
        if key in _MEMO:
            _MEMO.move_to_end(key)
            return _MEMO[key]
        _MEMO[key] = sp
        if len(_MEMO) > _MEMO_SIZE:
            _MEMO.popitem(last=False)
        return sp


def remember(world: World, sp: ShortestPath, radius: float | None = None) -> ShortestPath:
    """Remember ``sp`` as ``shortest_path(world, radius)``: a path found by that function in another
    process (:func:`fahp.experiments.generate.default_worlds` draws worlds in worker processes).

    Only a found path is taken, and only after the checks a found path passes: from the world's
    start to its goal, ``length`` its polyline's length, clear by ``radius``
    (:func:`fahp.sim.judge.check_path`). A path remembered already is kept. Returns the one remembered.

    Raises
    ------
    TypeError
        If ``sp`` is not a :class:`ShortestPath`.
    ValueError
        If its status is not ``"ok"`` or its path fails a check (naming the world).
    fahp.sim.judge.CollisionError
        If its path comes closer than ``radius`` to an obstacle.
    """
    if not isinstance(sp, ShortestPath):
        raise TypeError(f"sp must be a ShortestPath, got {type(sp).__name__}")
    r = world.robot.radius if radius is None else validate.positive(radius, "radius")
    if sp.status != "ok":
        raise ValueError(f"only a found path (status 'ok') can be remembered for {world.name!r}, got {sp.status!r}")
    path = np.array(sp.path, dtype=float)  # a copy: the caller's array cannot change the memo
    if path.ndim != 2 or path.shape[0] < 2 or path.shape[1] != 2:
        raise ValueError(f"the path of {world.name!r} must be (N >= 2, 2), got shape {path.shape}")
    if not (np.array_equal(path[0], world.start[:2]) and np.array_equal(path[-1], world.goal)):
        raise ValueError(f"the path of {world.name!r} must run from its start to its goal")
    length = float(np.sum(np.hypot(*np.diff(path, axis=0).T)))
    if not math.isclose(sp.length, length, rel_tol=1e-9, abs_tol=1e-12):
        raise ValueError(f"the path of {world.name!r} is {length!r} m long, not its length {sp.length!r}")
    check_path(world, path, r)  # what shortest_path's own paths pass
    path.setflags(write=False)
    return _keep((world, r), ShortestPath(sp.length, path, "ok"))


def _shortest_path(world: World, r: float) -> ShortestPath:
    """:func:`shortest_path` with the clearance ``r`` validated: the tangent graph, then Dijkstra, checking
    the arcs of a candidate route lazily until a route's arcs and pieces are all clear."""
    start, goal = np.array(world.start[:2]), np.array(world.goal)
    unreachable = ShortestPath(math.inf, np.empty((0, 2)), "unreachable")
    ends = np.array([start, goal])
    if np.any(segments_clearance(world, ends, ends) < r - _TOL):
        return unreachable
    if np.hypot(*(goal - start)) <= 1e-12:
        return ShortestPath(0.0, ends.copy(), "ok")
    checker = _Checker(world, r)
    g = _graph(world, r, checker, ends)
    if g is None:
        return unreachable
    alive = np.ones(len(g.u), dtype=bool)
    # Arcs are checked lazily: only those on a candidate route (most arcs are
    # free, and there are many), all at once after a few rounds.
    checked = g.arc < 0
    rounds = 0
    while True:
        if not alive.any():
            return unreachable
        csr = csr_matrix((np.maximum(g.w[alive], 1e-15), (g.u[alive], g.v[alive])), shape=(g.n_nodes, g.n_nodes))
        dist, pred = dijkstra(csr, directed=False, indices=0, return_predecessors=True)
        if not math.isfinite(dist[1]):
            return unreachable
        route = [1]
        while route[-1] != 0:
            route.append(int(pred[route[-1]]))
        route.reverse()
        a_, b_ = np.array(route[:-1]), np.array(route[1:])
        edge = np.searchsorted(g.key, np.minimum(a_, b_) * g.n_nodes + np.maximum(a_, b_))
        rounds += 1
        todo = edge[~checked[edge]] if rounds <= _LAZY_ROUNDS else np.flatnonzero(~checked)
        if todo.size:
            k = g.arc[todo]
            alive[todo[_arc_blocked(checker, g.centres, g.rho, g.ck[k], g.theta0[k], g.sweep[k], g.m[k])]] = False
            checked[todo] = True
            if not alive[edge].all():
                continue
        path, owner = _polyline(g, route, edge, start, goal)
        seg_ok = segments_clearance(world, path[:-1], path[1:]) >= r - _TOL
        if seg_ok.all():
            break
        alive[owner[~seg_ok]] = False  # never expected; stay correct anyway
    # Drop zero-length pieces (coincident tangent points).
    step = np.hypot(*np.diff(path, axis=0).T)
    path = np.concatenate([path[:1], path[1:][step > 1e-12]])
    if len(path) == 1:
        path = np.array([start, goal])
    path[-1] = goal
    length = float(np.sum(np.hypot(*np.diff(path, axis=0).T)))
    path.setflags(write=False)
    return ShortestPath(length, path, "ok")


class _Graph(NamedTuple):
    """The tangent graph: node positions, the lightest edge per node pair (``u``, ``v``, weight ``w``,
    ``arc`` index or -1 for a straight edge, sorted by ``key``), and the arcs' geometry."""

    n_nodes: int
    node_xy: np.ndarray
    u: np.ndarray
    v: np.ndarray
    w: np.ndarray
    arc: np.ndarray
    key: np.ndarray
    ua: np.ndarray
    centres: np.ndarray
    rho: np.ndarray
    ck: np.ndarray
    theta0: np.ndarray
    sweep: np.ndarray
    m: np.ndarray


def _graph(world: World, r: float, checker: _Checker, ends: np.ndarray) -> _Graph | None:
    """The tangent graph of ``world`` at clearance ``r``: node 0 the start, 1 the goal, then one node per
    tangent point on an inflated outline; None if it has no edge."""
    centres, rho, lo, span = _arc_circles(world, r)
    ci, cj, pi, pj, ni, nj = _bitangents(centres, rho, lo, span)
    keep = ~checker.blocked(pi, pj)
    ci, cj, pi, pj, ni, nj = ci[keep], cj[keep], pi[keep], pj[keep], ni[keep], nj[keep]
    ti = _wedge_offset(np.arctan2(ni[:, 1], ni[:, 0]), lo[ci], span[ci])
    tj = _wedge_offset(np.arctan2(nj[:, 1], nj[:, 0]), lo[cj], span[cj])
    T = len(ci)
    circle = np.concatenate([ci, cj])
    points = np.concatenate([pi, pj])
    offset = np.concatenate([ti, tj])
    node = np.where(circle < 2, circle, 2 + np.arange(2 * T))
    # A tangent point deep inside another obstacle is invisible to the edge
    # distances; drop every bitangent touching one.
    inside = np.zeros(2 * T, dtype=bool)
    tp = circle >= 2
    if tp.any() and world.obstacles:
        inside[tp] = obstacle_index(world, points[tp]) >= 0
    good = ~(inside[:T] | inside[T:])
    good2 = np.concatenate([good, good])
    su, sv = node[:T][good], node[T:][good]
    sw_len = np.hypot(*(pj[good] - pi[good]).T)
    circle, offset, node, points = circle[good2], offset[good2], node[good2], points[good2]
    ua, ub, ck, theta0, sweep, m, aw = _arcs(centres, rho, lo, span, circle, offset, node)
    n_nodes = 2 + 2 * T
    node_xy = np.empty((n_nodes, 2))
    node_xy[:2] = ends
    node_xy[node] = points
    # Edge table: straight edges (arc index -1) then arcs; keep the lightest per node pair.
    u = np.concatenate([su, ua]).astype(np.int64)
    v = np.concatenate([sv, ub]).astype(np.int64)
    w = np.concatenate([sw_len, aw])
    arc = np.concatenate([np.full(len(su), -1), np.arange(len(ua))])
    if len(u) == 0:
        return None
    key = np.minimum(u, v) * n_nodes + np.maximum(u, v)
    order = np.lexsort((w, key))
    first = np.r_[True, key[order][1:] != key[order][:-1]]
    sel = order[first]
    return _Graph(n_nodes, node_xy, u[sel], v[sel], w[sel], arc[sel], key[sel], ua, centres, rho, ck, theta0, sweep, m)


def _polyline(g: _Graph, route: list, edge: np.ndarray, start: np.ndarray, goal: np.ndarray):
    """The route's polyline (straight edges and arcs as their vertices) and the edge each piece belongs to."""
    pts = [start[None]]
    owner = []
    for a, b, e in zip(route[:-1], route[1:], edge):
        if g.arc[e] < 0:
            piece = g.node_xy[b][None]
        else:
            k = int(g.arc[e])
            verts = _arc_vertices(g.centres[g.ck[k]], g.rho[g.ck[k]], g.theta0[k], g.sweep[k])
            if g.ua[k] != a:
                verts = verts[::-1]
            piece = verts[1:]
        pts.append(piece)
        owner.extend([e] * len(piece))
    path = np.concatenate(pts)
    path[-1] = goal
    return path, np.array(owner)
