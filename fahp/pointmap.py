"""The DWA's memory of LRF hit points, and its exact clearance tests.

:class:`PointMap` keeps every point the LRF has hit (one per 1 cm cell; the
world is static) and answers two questions about them exactly: the distance
from a position to the nearest point within a bound (:meth:`PointMap.distance`)
and whether a position comes closer than a clearance (:meth:`PointMap.blocked`;
:func:`verdict` and :func:`closer` for the DWA's compiled window). A 2 cm grid
settles most samples without a distance; the rest are measured against the
points of the 0.2 m buckets round them, in compiled loops
(:data:`fahp.compiled.jit`). A distance is ``sqrt(dx*dx + dy*dy)`` to the
nearest point, reported when its square is below ``bound**2``: the numbers
:class:`scipy.spatial.cKDTree` reports, bit for bit (``tests/test_pointmap.py``
compares the two).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from .compiled import inline as _inline
from .compiled import jit as _jit

__all__ = ["PointMap", "verdict", "closer", "window_hits"]


@_jit
def _link(head, nxt, pts, start, stop, x0, y0, size):
    """Push points ``start:stop`` onto the linked lists of their buckets."""
    nbx, nby = head.shape
    for k in range(start, stop):
        i = min(max(int((pts[k, 0] - x0) / size), 0), nbx - 1)
        j = min(max(int((pts[k, 1] - y0) / size), 0), nby - 1)
        nxt[k] = head[i, j]
        head[i, j] = k


@_inline
def _span(lo, hi, origin, size, n):
    """Bucket indices ``i0..i1`` holding every point filed (by :func:`_link`) between ``lo`` and ``hi``.

    The same clamped ``int((p - origin) / size)`` as the filing, so a point on the far edge,
    filed in bucket ``n - 1``, is found; empty (i1 < i0) only below the first bucket.
    """
    a = (lo - origin) / size
    b = (hi - origin) / size
    if not b >= 0.0:
        return 0, -1
    i0 = 0 if not a > 0.0 else (n - 1 if a >= n - 1 else int(a))
    i1 = n - 1 if b >= n - 1 else int(b)
    return i0, i1


@_inline
def _nearest2(x, y, reach, bound2, stop, pts, head, nxt, bx0, by0, size):
    """Smallest squared distance below ``bound2`` from (x, y) to a kept point (inf if none).

    Only buckets meeting the square of half-side ``reach`` round (x, y) are
    read. Returns early at a point closer than ``stop`` (squared distance
    below ``stop**2`` and its root below ``stop``); ``stop = 0`` never does.
    """
    nbx, nby = head.shape
    i0, i1 = _span(x - reach, x + reach, bx0, size, nbx)
    j0, j1 = _span(y - reach, y + reach, by0, size, nby)
    best = math.inf
    stop2 = stop * stop
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            k = head[i, j]
            while k >= 0:
                dx = x - pts[k, 0]
                dy = y - pts[k, 1]
                d2 = dx * dx + dy * dy
                if d2 < best and d2 < bound2:
                    best = d2
                    if d2 < stop2 and math.sqrt(d2) < stop:
                        return best
                k = nxt[k]
    return best


@_jit
def _distances(q, bound, pts, head, nxt, bx0, by0, size, out):
    """``out[i]``: distance from q[i] to the nearest kept point if its square is below ``bound**2``, else inf."""
    reach = bound * (1.0 + 1e-9) + 1e-12
    bound2 = bound * bound
    for i in range(q.shape[0]):
        d2 = _nearest2(q[i, 0], q[i, 1], reach, bound2, 0.0, pts, head, nxt, bx0, by0, size)
        out[i] = math.sqrt(d2) if d2 < bound2 else math.inf


@_inline
def verdict(x, y, state, answers, gx0, gy0, cell):
    """The grid's verdict on (x, y): 0 surely free, 1 undecided, 2 surely blocked.

    The grid arguments are the first five of :meth:`PointMap.kernel_args`;
    off the grid, or where it does not answer for the clearance, 1.
    """
    if not answers:
        return 1
    ux = (x - gx0) / cell
    uy = (y - gy0) / cell
    if ux >= 0 and ux < state.shape[0] - 1 and uy >= 0 and uy < state.shape[1] - 1:
        return state[int(ux), int(uy)]
    return 1


@_inline
def closer(x, y, required, pts, head, nxt, bx0, by0, size):
    """Whether a kept point is closer than ``required`` to (x, y): ``d < required`` of a k-d tree query
    bounded by ``required``, exactly (``d**2`` below ``required**2`` and ``d`` below ``required``).

    The bucket arguments are the last six of :meth:`PointMap.kernel_args`; ``(x, y)`` must be finite.
    """
    r2 = required * required
    d2 = _nearest2(x, y, required * (1.0 + 1e-9) + 1e-12, r2, required, pts, head, nxt, bx0, by0, size)
    return d2 < r2 and math.sqrt(d2) < required


@_jit
def _blocked(xy, required, state, answers, gx0, gy0, cell, pts, head, nxt, bx0, by0, size, out):
    """``out[i]``: whether position i is closer than ``required`` to a kept point: the grid's
    :func:`verdict`, and :func:`closer` where it is undecided.

    (Compiled callers spell this out rather than call a function doing it: numba inlines
    one level only, and a call per sample costs more than the test.)
    """
    for i in range(xy.shape[0]):
        x, y = xy[i, 0], xy[i, 1]
        v = verdict(x, y, state, answers, gx0, gy0, cell)
        out[i] = v == 2 or (v == 1 and closer(x, y, required, pts, head, nxt, bx0, by0, size))


@_jit
def _on_grid(pts, x0, y0, cell, n0, n1):
    """Whether every point is finite with ``(p - origin) / cell`` in [1, n - 1) on both axes
    (:meth:`PointMap.add`'s check: its stamp and its buckets stay inside the arrays)."""
    for k in range(pts.shape[0]):
        ux = (pts[k, 0] - x0) / cell
        uy = (pts[k, 1] - y0) / cell
        if not (ux >= 1.0 and uy >= 1.0 and ux < n0 - 1 and uy < n1 - 1):  # NaN fails, and so does inf
            return False
    return True


_EMPTY = np.iinfo(np.int64).min  #: an empty slot of the key table


@_jit
def _fresh(table, keys, fresh, sentinel_seen):
    """Insert ``keys`` into the open-addressing ``table``; ``fresh[i]``: whether key i was new.

    A key already in the table, or earlier in ``keys``, is not fresh. The key equal to the
    empty-slot marker is remembered in ``sentinel_seen[0]`` instead. Returns the number inserted.
    """
    mask = table.shape[0] - 1
    added = 0
    for i in range(keys.shape[0]):
        k = keys[i]
        if k == _EMPTY:
            fresh[i] = not sentinel_seen[0]
            sentinel_seen[0] = True
            continue
        h = k ^ (k >> 29)  # mix the high bits (the x cell) into the low ones before hashing
        h = h * -7046029254386353131
        h = (h ^ (h >> 32)) & mask
        while table[h] != _EMPTY and table[h] != k:
            h = (h + 1) & mask
        fresh[i] = table[h] == _EMPTY
        if fresh[i]:
            table[h] = k
            added += 1
    return added


@_jit
def _stamp(pts, state, x0, y0, cell, inner, outer):
    """Raise the grid states round each point of ``pts`` (K, 2): 2 (blocked) on the cells whose centre
    ``(x0 + (i + 1/2) cell, y0 + (j + 1/2) cell)`` is closer than ``inner`` to it, 1 (undecided) on the
    others closer than ``outer``; none blocked where ``inner <= 0`` (a cell wider than the clearance)."""
    n0, n1 = state.shape
    inner2 = inner * inner if inner > 0.0 else -1.0
    outer2 = outer * outer
    for k in range(pts.shape[0]):
        px, py = pts[k, 0], pts[k, 1]
        # every cell whose centre is within `outer` of the point, and a row more on each side
        i0 = max(int(math.floor((px - outer - x0) / cell - 0.5)) - 1, 0)
        i1 = min(int(math.ceil((px + outer - x0) / cell - 0.5)) + 1, n0 - 1)
        j0 = max(int(math.floor((py - outer - y0) / cell - 0.5)) - 1, 0)
        j1 = min(int(math.ceil((py + outer - y0) / cell - 0.5)) + 1, n1 - 1)
        for i in range(i0, i1 + 1):
            dx = x0 + (i + 0.5) * cell - px
            dx2 = dx * dx
            if dx2 >= outer2:
                continue
            for j in range(j0, j1 + 1):
                dy = y0 + (j + 0.5) * cell - py
                d2 = dx2 + dy * dy
                if d2 < inner2:
                    state[i, j] = 2
                elif d2 < outer2 and state[i, j] == 0:
                    state[i, j] = 1


@_jit
def window_hits(px, py, th, vf, dt, t, sinc, half, reach, brake_dv, brake_sinc, brake_th, brake_half, free2, required,
                 state, answers, gx0, gy0, cell, pts, head, nxt, bx0, by0, size, first, brake_free, x_end, y_end):
    """The DWA window's collision tests (:func:`fahp.dwa.evaluate_window`), sample by sample, with the
    numbers of the numpy expressions they replace.

    Trajectory k holds ``(vf[k], ws[j])``, ``j = k % nw``. Its held sample s is at chord
    ``c = vf[k] t[s] sinc[j, s]`` in the direction ``th + half[j, s]`` from ``(px, py)``
    (``fahp.dwa._held``), asked about only while ``s vf[k] dt <= reach``. Its braking step s has
    chord ``max(0, vf[k] - brake_dv[s]) dt brake_sinc[j, s]`` in the direction
    ``(th + brake_th[j, s]) + brake_half[j, s]``, summed in ``numpy.cumsum``'s order
    (:func:`fahp.dwa.rollout`). The cos and sin of those angles are taken once per yaw rate
    (numba's are numpy's: the libm of numpy's float64 loops). A sample
    within ``sqrt(free2)`` of ``(px, py)`` is free; any other is blocked if the grid's
    :func:`verdict` says so, or, where it is undecided, if :func:`closer` does (here, in this
    module: numba's cache notices changes to the compiled function's own file only). Fills ``first[k]`` (index of the first blocked held
    sample, n if none), ``brake_free[k]`` and the braking manoeuvre's end
    ``(x_end[k], y_end[k])``. Returns False at a non-finite sample.
    """
    n_k = vf.shape[0]
    nw, n = half.shape
    nb = brake_dv.shape[0]
    cos_h, sin_h = np.empty((nw, n)), np.empty((nw, n))
    cos_b, sin_b = np.empty((nw, nb)), np.empty((nw, nb))
    for j in range(nw):
        for s in range(n):
            a = th + half[j, s]
            cos_h[j, s] = np.cos(a)
            sin_h[j, s] = np.sin(a)
        for s in range(nb):
            a = (th + brake_th[j, s]) + brake_half[j, s]
            cos_b[j, s] = np.cos(a)
            sin_b[j, s] = np.sin(a)
    # A held sample whose arc length |v| t[s] (no less than its chord |c|: |sinc| <= 1) is below
    # `inside` lies within sqrt(free2) of (px, py) however its coordinates round: free, and not
    # even computed. The slack covers the rounding of sinc, of the chord's product and of the
    # coordinates (sums with px, py), many times over. A non-finite px, py or free2 makes `inside`
    # NaN or -inf: nothing is skipped, and the first sample reports the pose.
    inside = math.sqrt(free2) * (1.0 - 1e-9) - 1e-12 * (1.0 + abs(px) + abs(py) + reach)
    for k in range(n_k):
        j = k % nw
        v = vf[k]
        first[k] = n
        for s in range(n):
            if s * v * dt > reach:
                break
            if abs(v) * t[s] < inside:
                continue
            c = v * t[s] * sinc[j, s]
            xs = px + c * cos_h[j, s]
            ys = py + c * sin_h[j, s]
            if not (math.isfinite(xs) and math.isfinite(ys)):
                return False
            dx = xs - px
            dy = ys - py
            if dx * dx + dy * dy <= free2:
                continue
            g = verdict(xs, ys, state, answers, gx0, gy0, cell)
            if g == 2 or (g == 1 and closer(xs, ys, required, pts, head, nxt, bx0, by0, size)):
                first[k] = s
                break
        free = True
        sx = 0.0
        sy = 0.0
        xs = px
        ys = py
        for s in range(nb):
            c = max(0.0, v - brake_dv[s]) * dt * brake_sinc[j, s]
            tx = c * cos_b[j, s]
            ty = c * sin_b[j, s]
            sx = tx if s == 0 else sx + tx
            sy = ty if s == 0 else sy + ty
            xs = px + sx
            ys = py + sy
            if free:
                if not (math.isfinite(xs) and math.isfinite(ys)):
                    return False
                dx = xs - px
                dy = ys - py
                if dx * dx + dy * dy > free2:
                    g = verdict(xs, ys, state, answers, gx0, gy0, cell)
                    free = not (g == 2 or (g == 1 and closer(xs, ys, required, pts, head, nxt, bx0, by0, size)))
        brake_free[k] = free
        x_end[k] = xs
        y_end[k] = ys
    return True


#: The kernels' grid arguments of a map without a grid.
_NO_GRID = (np.zeros((1, 1), dtype=np.uint8), False, 0.0, 0.0, 1.0)


class PointMap:
    """The LRF hit points sensed so far, with a conservative grid for fast clearance tests.

    Points are kept one per 1 cm cell (the first seen) and never forgotten
    (the world is static). Clearance queries are *exact* with respect to the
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
        self._table = np.full(1024, _EMPTY, dtype=np.int64)  # the 1 cm cells holding a kept point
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
        _link(self._head, self._next, self._buf, n, n + m, *self._bucket_origin, self._bucket)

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
        """Remember new hit points (world frame, shape (M, 2))."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(pts) == 0:
            return
        if not _on_grid(pts, float(self.origin[0]), float(self.origin[1]), self.cell, *self.shape):
            raise ValueError("points must be finite and lie within the map's bounds")
        cells = np.floor(pts / self.KEEP_CELL).astype(np.int64)
        key = cells[:, 0] * 4_294_967_296 + cells[:, 1]
        if 2 * (self._n_keys + len(key)) > len(self._table):
            self._grow_table(self._n_keys + len(key))
        fresh = np.empty(len(key), dtype=bool)
        self._n_keys += _fresh(self._table, key, fresh, self._sentinel_seen)
        if not fresh.any():
            return
        new = pts[fresh]  # the first point of each new cell, in the order given
        self._store(new)
        _stamp(new, self._state, float(self.origin[0]), float(self.origin[1]), self.cell, self._inner, self._outer)

    def _grow_table(self, n: int) -> None:
        """A key table for at least ``n`` keys at most half full, holding the keys so far."""
        old = self._table[self._table != _EMPTY]
        self._table = np.full(1 << max(10, int(2 * n).bit_length()), _EMPTY, dtype=np.int64)
        self._n_keys = _fresh(self._table, old, np.empty(len(old), dtype=bool), np.zeros(1, dtype=bool))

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
        _distances(xy, float(bound), *self.kernel_args(bound)[5:], out)
        return out

    def kernel_args(self, required: float) -> tuple:
        """The map as compiled code reads it (:func:`verdict`, :func:`closer`), eleven arguments.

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
        return verdict(float(x), float(y), *self.kernel_args(required)[:5]) if self._n else 0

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
            _blocked(xy, float(required), *self.kernel_args(required), out)
        return out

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
