"""A planner's memory of LRF hit points, and its exact clearance tests.

:class:`PointMap` keeps every point the LRF has hit (one per 1 cm cell; the
world is static) and answers two questions about them exactly: the distance
from a position to the nearest point within a bound (:meth:`PointMap.distance`)
and whether a position comes closer than a clearance (:meth:`PointMap.blocked`;
the DWA's compiled window asks the same through :meth:`PointMap.kernel_args`).
A 2 cm grid settles most samples without a distance; the rest are measured
against the points of the 0.2 m buckets round them, in compiled loops
(:mod:`fahp.planners._kernels`). A distance is ``sqrt(dx*dx + dy*dy)`` to the
nearest point, reported when its square is below ``bound**2``: the numbers
:class:`scipy.spatial.cKDTree` reports, bit for bit (``tests/test_pointmap.py``
compares the two).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from . import _kernels

__all__ = ["PointMap", "hit_points", "beams_through_reference"]


def hit_points(pose, ranges, lrf) -> np.ndarray:
    """The world-frame ends (M, 2) [m] of the beams of a scan that read less than the sensing range ``lrf.range``.

    Beam b points along :meth:`fahp.sim.robot.LRF.directions`' ``(c ux - s uy, s ux + c uy)``, ``c, s``
    the heading's cos and sin; its end is ``pose + ranges[b]`` times that (the kernel ``beam_ends``).

    Raises
    ------
    ValueError
        If ``ranges`` does not hold one reading per beam.
    """
    ranges = np.ascontiguousarray(ranges, dtype=float)
    ux, uy = lrf.unit
    if ranges.shape != ux.shape:
        raise ValueError(f"ranges must hold one reading per beam, shape {ux.shape}, got {ranges.shape}")
    heading = pose[2]
    out = np.empty((ranges.size, 2))
    n = _kernels.beam_ends(float(pose[0]), float(pose[1]), float(np.cos(heading)), float(np.sin(heading)), ux, uy,
                           ranges, lrf.range * (1.0 - 1e-12), out)
    return out[:n]


#: The kernels' grid arguments of a map without a grid.
_NO_GRID = (np.zeros((1, 1), dtype=np.uint8), False, 0.0, 0.0, 1.0)


class PointMap:
    """The LRF hit points sensed so far, with a conservative grid for fast clearance tests.

    Points are kept one per 1 cm cell (the first seen) until a later beam
    passes through them (:meth:`clear_beams`) or a recovery clears round the
    robot (:meth:`clear_around`); a planner without clearing never forgets. Clearance queries are *exact* with respect to the
    kept points; the grid only accelerates them. Every 2 cm grid cell is
    classified against the points: a sample in a cell whose centre is at
    least ``clearance + cell/sqrt(2)`` from every point is surely free (no
    position in the cell comes within the clearance), one whose centre is
    within ``clearance - cell/sqrt(2)`` of some point surely blocked (a small
    slack for rounding aside), and only samples in between (a ring about
    3 cm wide around the obstacles) are measured, against the points of the
    :attr:`BUCKET` buckets within reach.

    Parameters
    ----------
    bounds : (xmin, ymin, xmax, ymax)
        Extent of the world [m]; the grid covers it with a margin.
    clearance : float
        The clearance ``radius + margin`` [m] the grid is built for.
    cell : float
        Grid cell [m]. Default 0.02 (two byte grids: 13 MB for the 30 m x 84 m factory);
        coarser in a world that would need more than :attr:`MAX_CELLS` cells.

    Raises
    ------
    ValueError
        From :meth:`add`, for points outside ``bounds``.
    """

    #: De-duplication cell [m] of the kept points.
    KEEP_CELL = 0.01

    #: Largest grid (cells); a larger world gets a proportionally coarser
    #: cell, which changes no answer (the grid only sorts out the exact queries).
    MAX_CELLS = 20_000_000

    #: Side [m] of the buckets the points are filed in for exact queries;
    #: coarser in a world that would need more than :attr:`MAX_BUCKETS`.
    BUCKET = 0.2
    MAX_BUCKETS = 4_000_000

    #: Radius [m] of the first, bounded try of an unbounded :meth:`distance`.
    LOCAL_PAD = 0.5

    def __init__(self, bounds, clearance: float, cell: float = 0.02):
        xmin, ymin, xmax, ymax = (float(b) for b in bounds)
        self.bounds, self._cell = (xmin, ymin, xmax, ymax), float(cell)
        self.clearance = float(clearance)
        area = (xmax - xmin + 2 * self.clearance + 4 * cell) * (ymax - ymin + 2 * self.clearance + 4 * cell)
        self.cell = max(float(cell), 1.01 * math.sqrt(area / self.MAX_CELLS))
        pad = self.clearance + 2.0 * self.cell
        self.origin = np.array([xmin - pad, ymin - pad])
        self.shape = (int(math.ceil((xmax - xmin + 2 * pad) / self.cell)) + 1,
                      int(math.ceil((ymax - ymin + 2 * pad) / self.cell)) + 1)
        # Per cell: 0 surely free, 1 undecided (ring), 2 surely blocked.
        self._state = np.zeros(self.shape, dtype=np.uint8)
        # Every position in a cell lies within half its diagonal of its centre. The slack beyond that
        # (1e-6 of it, and 1e-12 of the coordinates' size) covers the rounding of the centres, of the
        # cell a position is read in and of the exact distances, by orders of magnitude.
        half = 0.5 * math.sqrt(2.0) * self.cell * (1.0 + 1e-6) + 1e-12 * (
            1.0 + abs(self.origin[0]) + abs(self.origin[1]) + self.cell * sum(self.shape))
        self._inner, self._outer = self.clearance - half, self.clearance + half
        self._table = np.full(1024, _kernels.EMPTY_KEY, dtype=np.int64)  # the 1 cm cells holding a kept point
        self._n_keys = 0
        self._sentinel_seen = np.zeros(1, dtype=bool)  # the cell whose key is the table's empty marker
        self._init_buckets(self.origin, self.origin + self.cell * (np.array(self.shape) - 1))

    def _init_buckets(self, lo, hi) -> None:
        """Empty point storage and buckets covering the box ``lo``-``hi``."""
        extent = np.maximum(np.asarray(hi, dtype=float) - lo, 0.0)
        size = self.BUCKET
        while (extent[0] / size + 1) * (extent[1] / size + 1) > self.MAX_BUCKETS:  # any aspect ratio
            size *= 1.5
        self._bucket = size
        self._bucket_origin = np.asarray(lo, dtype=float).copy()
        nb = (int(extent[0] / size) + 1, int(extent[1] / size) + 1)
        self._head = np.full(nb, -1, dtype=np.int64)
        self._buf = np.zeros((64, 2))
        self._next = np.full(64, -1, dtype=np.int64)
        self._n = 0
        self._tree: cKDTree | None = None

    def _store(self, new: np.ndarray) -> None:
        """Append points (inside the buckets' box) to the storage and file them in their buckets."""
        n, m = self._n, len(new)
        if n + m > len(self._buf):
            cap = max(2 * len(self._buf), n + m)
            self._buf = np.concatenate([self._buf[:n], np.zeros((cap - n, 2))])
            self._next = np.concatenate([self._next[:n], np.full(cap - n, -1, dtype=np.int64)])
        self._buf[n:n + m] = new
        self._n = n + m
        _kernels.bucket_link(self._head, self._next, self._buf, n, n + m, *self._bucket_origin, self._bucket)

    @property
    def _points(self) -> np.ndarray:
        return self._buf[:self._n]

    @property
    def points(self) -> np.ndarray:
        """The kept points, shape (M, 2) [m] (a read-only view)."""
        view = self._points.view()
        view.setflags(write=False)
        return view

    def add(self, points) -> None:
        """Remember new hit points (world frame, shape (M, 2)); a point just outside the map's grid (a hit
        seen from a noisy pose estimate) is moved onto its edge, towards the robot's side."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(pts) == 0:
            return
        if np.isfinite(pts).all():  # the grid's inner cells, [1, n - 1) (the stamp's ring stays inside)
            lo = self.origin + self.cell * (1.0 + 1e-9)
            hi = self.origin + self.cell * (np.array(self.shape, dtype=float) - 1.0 - 1e-6)
            pts = np.clip(pts, lo, hi)
        if not _kernels.on_grid(pts, float(self.origin[0]), float(self.origin[1]), self.cell, *self.shape):
            raise ValueError("points must be finite and lie within the map's bounds")
        key = self._keys(pts)
        if 2 * (self._n_keys + len(key)) > len(self._table):
            self._grow_table(self._n_keys + len(key))
        fresh = np.empty(len(key), dtype=bool)
        self._n_keys += _kernels.fresh_keys(self._table, key, fresh, self._sentinel_seen)
        if not fresh.any():
            return
        new = pts[fresh]  # the first point of each new cell, in the order given
        self._store(new)
        _kernels.stamp(new, self._state, float(self.origin[0]), float(self.origin[1]), self.cell, self._inner, self._outer)

    def moved(self, transform) -> "PointMap":
        """A new map of the same bounds and clearance holding ``transform(points)`` (a change of
        coordinates, :class:`fahp.planners.frames.Rigid`), the points carried off the bounds forgotten;
        the moved points are kept one per 1 cm cell, in their order, as :meth:`add` keeps them."""
        out = PointMap(self.bounds, self.clearance, self._cell)
        pts = np.asarray(transform(self._points), dtype=float).reshape(-1, 2)
        x0, y0, x1, y1 = self.bounds
        out.add(pts[(pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1)])
        return out

    def remove(self, drop) -> int:
        """Forget the kept points where ``drop`` (M,) is True; returns how many were forgotten.

        Afterwards every answer is the one a map given only the remaining points, in their order, would
        give: the buckets and the 1 cm cells are rebuilt from them, and the grid cells round the forgotten
        points that said "surely blocked" say "undecided" (the exact query settles them; a new point
        stamped there raises them again).

        Raises
        ------
        ValueError
            If ``drop`` does not hold one flag per kept point.
        """
        drop = np.asarray(drop, dtype=bool)
        if drop.shape != (self._n,):
            raise ValueError(f"drop must hold one flag per kept point, shape ({self._n},), got {drop.shape}")
        gone = int(drop.sum())
        if gone == 0:
            return 0
        lost, kept = self._points[drop].copy(), self._points[~drop].copy()
        self._head[:] = -1
        self._n = 0
        self._store(kept)
        self._tree = None
        self._table = np.full(1 << max(10, int(2 * len(kept)).bit_length()), _kernels.EMPTY_KEY, dtype=np.int64)
        self._sentinel_seen = np.zeros(1, dtype=bool)
        self._n_keys = _kernels.fresh_keys(self._table, self._keys(kept), np.empty(len(kept), dtype=bool),
                                           self._sentinel_seen)
        if self._state is not None:
            self._unblock(lost)
        return gone

    def _unblock(self, lost: np.ndarray) -> None:
        """Downgrade to undecided every grid cell a forgotten point's stamp may have made surely blocked (those
        within ``outer + cell`` of it): "surely free" stays true when points go, "surely blocked" may not, and
        an undecided cell is settled by the exact query against the points that remain."""
        reach = self._outer + self.cell
        lo = np.maximum(np.floor((lost.min(axis=0) - reach - self.origin) / self.cell).astype(int) - 2, 0)
        hi = np.minimum(np.ceil((lost.max(axis=0) + reach - self.origin) / self.cell).astype(int) + 2,
                        np.array(self.shape) - 1)
        box = np.zeros((hi[0] - lo[0] + 1, hi[1] - lo[1] + 1), dtype=np.uint8)
        _kernels.stamp(lost, box, float(self.origin[0]) + lo[0] * self.cell, float(self.origin[1]) + lo[1] * self.cell,
                       self.cell, -1.0, reach)
        sub = self._state[lo[0]:hi[0] + 1, lo[1]:hi[1] + 1]
        sub[(box > 0) & (sub == 2)] = 1

    def clear_beams(self, pose, ranges, lrf, tolerance: float) -> int:
        """Forget every kept point a beam of this scan has passed through (a costmap's raytrace clearing).

        A point within the field of view and the sensing range of ``pose`` is tested against the beam
        nearest its bearing: if that beam has an echo (reads less than ``lrf.range``) farther than the
        point by more than ``tolerance`` [m], the beam passed where the point was, and it is forgotten. A
        beam without an echo (nothing in range, or a dropout: indistinguishable) clears nothing, as Nav2's
        obstacle layer ignores a maximum-range reading. Returns how many points were forgotten.
        """
        if self._n == 0:
            return 0
        ranges = np.ascontiguousarray(ranges, dtype=float)
        if ranges.shape != (lrf.beams,):
            raise ValueError(f"ranges must hold one reading per beam, shape ({lrf.beams},), got {ranges.shape}")
        drop = np.zeros(self._n, dtype=bool)
        if _kernels.beams_through(float(pose[0]), float(pose[1]), float(pose[2]), float(lrf.relative_angles[0]),
                                      float(lrf.resolution), int(lrf.beams), float(lrf.range), ranges,
                                      float(tolerance), self._buf, self._head, self._next,
                                      float(self._bucket_origin[0]), float(self._bucket_origin[1]), self._bucket, drop) == 0:
            return 0
        return self.remove(drop)

    def clear_around(self, xy, radius: float) -> int:
        """Forget every kept point within ``radius`` [m] of ``xy`` (a recovery's costmap clearing round the
        robot); returns how many."""
        if self._n == 0:
            return 0
        pts = self._points
        return self.remove(np.hypot(pts[:, 0] - xy[0], pts[:, 1] - xy[1]) < radius)

    def _keys(self, pts: np.ndarray) -> np.ndarray:
        """The key of each point's 1 cm cell (:attr:`KEEP_CELL`), as the key table holds it."""
        cells = np.floor(pts / self.KEEP_CELL).astype(np.int64)
        return cells[:, 0] * 4_294_967_296 + cells[:, 1]

    def _grow_table(self, n: int) -> None:
        """A key table for at least ``n`` keys at most half full, holding the keys so far."""
        old = self._table[self._table != _kernels.EMPTY_KEY]
        self._table = np.full(1 << max(10, int(2 * n).bit_length()), _kernels.EMPTY_KEY, dtype=np.int64)
        self._n_keys = _kernels.fresh_keys(self._table, old, np.empty(len(old), dtype=bool), np.zeros(1, dtype=bool))

    def distance(self, xy, bound: float = np.inf) -> np.ndarray:
        """Exact distance from each position (N, 2) to the nearest kept point.

        Distances >= ``bound`` are reported as inf (as are all if there is no
        point), exactly as ``cKDTree(points).query(xy, distance_upper_bound=bound)``
        reports them. A finite ``bound`` reads only the buckets within it; an
        unbounded query goes to a k-d tree of all points for the positions
        with no point within :attr:`LOCAL_PAD`.

        Raises
        ------
        ValueError
            If a position is not finite or ``bound`` is not >= 0 (inf allowed).
        """
        xy = np.ascontiguousarray(xy, dtype=float).reshape(-1, 2)
        if not bound >= 0:
            raise ValueError(f"bound must be >= 0 (inf for none), got {bound!r}")
        if not np.isfinite(xy).all():
            raise ValueError("positions must be finite")
        if self._n == 0 or len(xy) == 0:
            return np.full(len(xy), np.inf)
        if bound == math.inf:
            d = self.distance(xy, self.LOCAL_PAD)
            far = ~np.isfinite(d)
            if far.any():
                if self._tree is None or self._tree.n != self._n:
                    self._tree = cKDTree(self._points)
                d[far] = self._tree.query(xy[far])[0]
            return d
        out = np.empty(len(xy))
        _kernels.distances(xy, float(bound), *self.kernel_args(bound)[5:], out)
        return out

    def kernel_args(self, required: float) -> tuple:
        """The map as compiled code reads it (the kernels ``verdict`` and ``closer``), eleven arguments.

        The grid, ``(state, answers, x0, y0, cell)``, ``answers`` False where
        it does not answer for ``required``; then the buckets, ``(points, head,
        next, x0, y0, size)``: linked lists of the point indices per bucket.
        Valid until the next :meth:`add`. (Flat, not two tuples: compiled code
        unpacking a tuple of arrays pays for reference counting per call.)
        """
        grid = _NO_GRID if self._state is None else (
            self._state, required == self.clearance, float(self.origin[0]), float(self.origin[1]), self.cell)
        return (*grid, self._buf, self._head, self._next, float(self._bucket_origin[0]),
                float(self._bucket_origin[1]), self._bucket)

    def verdict(self, x: float, y: float, required: float) -> int:
        """The grid's verdict on one position: 0 surely free, 1 undecided, 2 surely blocked.

        "Blocked" means closer than ``required`` to a kept point. Without a
        grid for this clearance (``required != clearance``), and off the grid,
        a position is undecided; with no point at all, free.
        """
        return _kernels.verdict(float(x), float(y), *self.kernel_args(required)[:5]) if self._n else 0

    def blocked(self, xy, required: float) -> np.ndarray:
        """Whether each position (N, 2) is closer than ``required`` to a kept point (exact).

        Raises
        ------
        ValueError
            If a position is not finite or ``required`` is not a finite distance >= 0.
        """
        xy = np.ascontiguousarray(xy, dtype=float).reshape(-1, 2)
        if not np.isfinite(xy).all():
            raise ValueError("positions must be finite")
        if not (required >= 0 and math.isfinite(required)):
            raise ValueError(f"required must be a finite distance >= 0, got {required!r}")
        out = np.zeros(len(xy), dtype=bool)
        if self._n:
            _kernels.blocked(xy, float(required), *self.kernel_args(required), out)
        return out

    def capsules_blocked(self, pose, lrf, reach: float, r0: float, kappa: float, hits) -> np.ndarray:
        """Whether each beam's capsule holds a kept point or one of ``hits``: the beams (B,) along which the
        straight move of ``reach`` [m] from ``pose`` comes within ``r0 + kappa d`` of a point at distance
        ``d`` from the robot (``r0`` [m], ``kappa`` [-]); exact (:func:`fahp.planners._kernels.capsules_blocked`)."""
        c, s = lrf.directions(pose[2])
        out = np.zeros(lrf.beams, dtype=bool)
        _kernels.capsules_blocked(float(pose[0]), float(pose[1]), float(pose[2]), float(lrf.relative_angles[0]),
                                  lrf.resolution, np.ascontiguousarray(c), np.ascontiguousarray(s), float(reach),
                                  float(r0), float(kappa), np.ascontiguousarray(hits, dtype=float).reshape(-1, 2),
                                  *self.kernel_args(math.nan)[5:], out)
        return out

    def capsules_slack(self, pose, lrf, reach: float, kappa: float, limit: float, hits) -> np.ndarray:
        """The clearance of each beam's straight move of ``reach`` [m] from ``pose``: the least
        ``|p - move| - kappa d`` over the kept points and ``hits`` (``d`` a point's distance from the
        robot), at most ``limit`` [m] (:func:`fahp.planners._kernels.capsules_slack`)."""
        c, s = lrf.directions(pose[2])
        out = np.full(lrf.beams, float(limit))
        _kernels.capsules_slack(float(pose[0]), float(pose[1]), float(pose[2]), float(lrf.relative_angles[0]),
                                lrf.resolution, np.ascontiguousarray(c), np.ascontiguousarray(s), float(reach),
                                float(kappa), float(limit), np.ascontiguousarray(hits, dtype=float).reshape(-1, 2),
                                *self.kernel_args(math.nan)[5:], out)
        return out

    def segment_blocked(self, p, q, r0: float, kappa: float, hits) -> bool:
        """Whether the move p -> q comes within ``r0 + kappa d`` of a kept point or one of ``hits`` (``d`` its
        distance from ``p``): :meth:`capsules_blocked` of the one beam along the move."""
        d = np.asarray(q, dtype=float)[:2] - np.asarray(p, dtype=float)[:2]
        reach = float(np.hypot(d[0], d[1]))
        c, s = (d / reach) if reach > 0 else (1.0, 0.0)
        out = np.zeros(1, dtype=bool)
        _kernels.capsules_blocked(float(p[0]), float(p[1]), math.atan2(s, c), 0.0, 1.0, np.array([c]), np.array([s]),
                                  max(reach, 1e-12), float(r0), float(kappa),
                                  np.ascontiguousarray(hits, dtype=float).reshape(-1, 2),
                                  *self.kernel_args(math.nan)[5:], out)
        return bool(out[0])

    @classmethod
    def from_points(cls, points) -> "PointMap":
        """A map of the given points without a grid (every query exact)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if not np.isfinite(pts).all():
            raise ValueError("points must be finite")
        pm = cls.__new__(cls)
        pm.clearance, pm.cell, pm._state = np.nan, np.nan, None
        lo = pts.min(axis=0) if len(pts) else np.zeros(2)
        hi = pts.max(axis=0) if len(pts) else np.zeros(2)
        pm._init_buckets(lo, hi)
        pm._store(pts)
        return pm


def beams_through_reference(px, py, th, a0, res, beams, rmax, ranges, tol, pts) -> np.ndarray:
    """Whether a beam of the scan ``ranges`` (taken at ``(px, py, th)``, beam 0 at ``a0``, ``res`` apart)
    passed each point ``pts`` (M, 2): within ``rmax`` and the field of view, the beam nearest its bearing
    has an echo (below ``rmax``) farther than the point by more than ``tol``
    (:meth:`fahp.planners.memory.PointMap.clear_beams`)."""
    dx, dy = pts[:, 0] - px, pts[:, 1] - py
    d = np.hypot(dx, dy)
    rel = (np.arctan2(dy, dx) - th + math.pi) % (2 * math.pi) - math.pi
    beam = np.rint((rel - a0) / res).astype(np.int64)
    seen = (beam >= 0) & (beam < beams) & (d < rmax)
    r = np.where(seen, ranges[np.clip(beam, 0, beams - 1)], 0.0)
    return seen & (r < rmax * (1.0 - 1e-12)) & (r > d + tol)
