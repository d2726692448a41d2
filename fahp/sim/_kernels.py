"""The simulator's compiled loops, each with the numpy expression it gives bit for bit.

Every kernel is :data:`fahp.compiled.jit` (no fastmath: each operation is the
one written, in the order written) and calls compiled functions of this module
only, which keeps numba's on-disk cache valid. The numpy functions they match
are named in each docstring (:mod:`fahp.sim.geometry`, :mod:`fahp.sim.clearance`,
:mod:`fahp.sim.lrf`), and the references the tests hold them to live here.
"""

from __future__ import annotations

import math

import numpy as np

from ..compiled import inline, jit

#: [m] how far inside an obstacle a pose may be (rounding of a robot exactly on a surface).
INSIDE_TOL = 1e-9
#: Relative slack on the segment parameter s in [0, 1], so that a beam aimed exactly at a corner
#: hits it instead of slipping between the two edges.
S_TOL = 1e-12
#: Rays within this angle [rad] of a segment's direction count as parallel and miss it; the
#: adjacent edges of the (closed) outline catch the hit instead.
PARALLEL_TOL = 1e-12
#: Relative margin of the culling bounds of the fan clearance (round-off is ~1e-15).
CULL = 1e-9


# --- geometry: point-segment and segment-segment distances ---------------------------------


@inline
def clip01(t):
    """``np.clip(t, 0.0, 1.0)`` of a finite float: numpy's maximum, then minimum."""
    t = t if t > 0.0 else 0.0
    return t if t < 1.0 else 1.0


@inline
def point_segment(px, py, ax, ay, ex, ey):
    """:func:`fahp.sim.geometry.point_segment_distance` of one point and one segment, its operations in its order."""
    wx, wy = px - ax, py - ay
    ee = ex * ex + ey * ey
    t = clip01((wx * ex + wy * ey) / ee if ee > 0 else 0.0)
    return math.hypot(wx - t * ex, wy - t * ey)


@inline
def segment_segment(px, py, dx, dy, ax, ay, ex, ey):
    """:func:`fahp.sim.geometry.segment_distance` of p -> p + d and a -> a + e: the least of the four
    endpoint distances, 0 where the two cross properly (its four cross products)."""
    d = min(min(min(point_segment(px, py, ax, ay, ex, ey), point_segment(px + dx, py + dy, ax, ay, ex, ey)),
                point_segment(ax, ay, px, py, dx, dy)), point_segment(ax + ex, ay + ey, px, py, dx, dy))
    o1 = ex * (py - ay) - ey * (px - ax)
    o2 = ex * (py + dy - ay) - ey * (px + dx - ax)
    o3 = dx * (ay - py) - dy * (ax - px)
    o4 = dx * (ay + ey - py) - dy * (ax + ex - px)
    return 0.0 if o1 * o2 < 0 and o3 * o4 < 0 else d


@jit
def points_nearest(P, A, E, C, dist, index):
    """``dist[i]``, ``index[i]``: the least distance from the point P[i] to the segments A[j] -> A[j] + E[j]
    (:func:`point_segment_distance`) and to the circle outlines C[k] (``|hypot(P[i] - C[k, :2]) - C[k, 2]|``),
    and the index of the first least: j, or ``len(A) + k``; inf and -1 if there are neither.

    ``numpy.argmin`` over those functions' columns, edges first, bit for bit (a test holds it to them).
    """
    n_a = A.shape[0]
    for i in range(P.shape[0]):
        px, py = P[i, 0], P[i, 1]
        best, arg = math.inf, -1
        for j in range(n_a):
            d = point_segment(px, py, A[j, 0], A[j, 1], E[j, 0], E[j, 1])
            if arg < 0 or d < best:
                best, arg = d, j
        for k in range(C.shape[0]):
            d = abs(math.hypot(px - C[k, 0], py - C[k, 1]) - C[k, 2])
            if arg < 0 or d < best:
                best, arg = d, n_a + k
        dist[i] = best
        index[i] = arg


@jit
def segments_nearest(P, D, A, E, C, dist, index):
    """``dist[i]``, ``index[i]``: the least distance from the segment P[i] -> P[i] + D[i] to the segments
    A[j] -> A[j] + E[j] (:func:`segment_distance`, 0 where they cross) and to the discs C[k] (from the
    centre to the segment less the radius, at least 0), and the index of the first least: j, or
    ``len(A) + k``; inf and -1 if there are neither.

    ``numpy.argmin`` over those functions' columns, edges first, bit for bit (a test holds it to them;
    a minimum does not depend on the order its terms are taken in, so the fan case of
    :func:`segment_distance` gives the same numbers). The segment-segment distance is :func:`segment_segment`.
    """
    n_a = A.shape[0]
    for i in range(P.shape[0]):
        px, py, dx, dy = P[i, 0], P[i, 1], D[i, 0], D[i, 1]
        best, arg = math.inf, -1
        for j in range(n_a):
            d = segment_segment(px, py, dx, dy, A[j, 0], A[j, 1], E[j, 0], E[j, 1])
            if arg < 0 or d < best:
                best, arg = d, j
        for k in range(C.shape[0]):
            d = point_segment(C[k, 0], C[k, 1], px, py, dx, dy) - C[k, 2]
            d = d if d > 0.0 else 0.0  # np.maximum(d, 0.0)
            if arg < 0 or d < best:
                best, arg = d, n_a + k
        dist[i] = best
        index[i] = arg


@jit
def segments_blocked(P, Q, lo, hi, centre, half, circ_row, circles, edge_start, edge_count, edges, limit, bad):
    """``bad[i] |=`` whether an obstacle comes closer than ``limit`` to the segment P[i] -> Q[i].

    Every obstacle j is asked, in index order: :func:`segments_blocked_grid` on a grid of one cell
    holding them all. Obstacle j is asked about only if its box ``lo[j]``-``hi[j]`` meets the
    segment's and the segment's line passes within ``|n . half[j]|`` of ``centre[j]`` (``n`` its unit
    normal): a circle (row ``circ_row[j]`` of ``circles``, -1 if none) by the distance from its centre
    less its radius, an outline by the :func:`segment_distance` to each of its edges
    ``edges[edge_start[j]:edge_start[j] + edge_count[j]]``. The arithmetic of those numpy functions,
    operation by operation (``fahp.planners.shortest`` used them on the pairs the same two culls left).
    """
    n = centre.shape[0]
    start = np.zeros(2, dtype=np.int64)
    start[1] = n
    segments_blocked_grid(P, Q, lo, hi, centre, half, circ_row, circles, edge_start, edge_count, edges, limit, bad,
                          0.0, 0.0, 1.0, 1, 1, start, np.arange(n), np.full(n, -1, dtype=np.int64))


@inline
def grid_cell(v, origin, size, n):
    """The clamped cell ``floor((v - origin) / size)`` in ``[0, n - 1]`` of a finite ``v``."""
    k = math.floor((v - origin) / size)
    return 0 if k < 0 else (n - 1 if k > n - 1 else int(k))


@jit
def box_grid(lo, hi, x0, y0, size, nx, ny):
    """The boxes ``lo[j]``-``hi[j]`` filed per cell of an ``nx`` x ``ny`` grid (origin ``x0, y0``, square
    cells of ``size``): ``(start, items)``, cell ``c = row nx + col`` holding the boxes
    ``items[start[c]:start[c + 1]]`` in increasing order, every box in every cell it meets."""
    count = np.zeros(nx * ny + 1, dtype=np.int64)
    for j in range(lo.shape[0]):
        for row in range(grid_cell(lo[j, 1], y0, size, ny), grid_cell(hi[j, 1], y0, size, ny) + 1):
            for col in range(grid_cell(lo[j, 0], x0, size, nx), grid_cell(hi[j, 0], x0, size, nx) + 1):
                count[row * nx + col + 1] += 1
    start = np.cumsum(count)
    items = np.empty(start[-1], dtype=np.int64)
    fill = start[:-1].copy()
    for j in range(lo.shape[0]):
        for row in range(grid_cell(lo[j, 1], y0, size, ny), grid_cell(hi[j, 1], y0, size, ny) + 1):
            for col in range(grid_cell(lo[j, 0], x0, size, nx), grid_cell(hi[j, 0], x0, size, nx) + 1):
                items[fill[row * nx + col]] = j
                fill[row * nx + col] += 1
    return start, items


#: [m] how far beyond the segment the cells :func:`segments_blocked_grid` reads reach (rounding is ~1e-13 m).
GRID_PAD = 1e-6


@jit
def segments_blocked_grid(P, Q, lo, hi, centre, half, circ_row, circles, edge_start, edge_count, edges, limit, bad,
                          x0, y0, size, gx, gy, start, items, stamp):
    """Whether an obstacle comes closer than ``limit`` to each segment (as :func:`segments_blocked`),
    asking only the obstacles filed (:func:`box_grid`, their boxes ``lo``-``hi``) in the cells it crosses: the same answer, since an obstacle closer than ``limit`` to the
    segment has a box (inflated by more than ``limit``) that the segment meets, in a cell it crosses.

    Row by row, the cells of the segment's stretch over the row's heights, both widened by
    :data:`GRID_PAD`; ``stamp`` (one entry per obstacle, not ``i`` on entry) asks each obstacle once per
    segment. Which obstacles are asked and in what order differs; the verdict, an "any", does not.
    """
    for i in range(P.shape[0]):
        if bad[i]:
            continue
        px, py, qx, qy = P[i, 0], P[i, 1], Q[i, 0], Q[i, 1]
        lox, hix = (px, qx) if px <= qx else (qx, px)
        loy, hiy = (py, qy) if py <= qy else (qy, py)
        dx, dy = qx - px, qy - py
        length = math.hypot(dx, dy)
        nx = -dy / length if length > 0 else 0.0
        ny = dx / length if length > 0 else 0.0
        r0 = grid_cell(loy - GRID_PAD, y0, size, gy)
        r1 = grid_cell(hiy + GRID_PAD, y0, size, gy)
        for row in range(r0, r1 + 1):
            ya = max(y0 + row * size - GRID_PAD, loy - GRID_PAD)
            yb = min(y0 + (row + 1) * size + GRID_PAD, hiy + GRID_PAD)
            if row == 0:
                ya = loy - GRID_PAD
            if row == gy - 1:
                yb = hiy + GRID_PAD
            if dy == 0.0:
                xa, xb = lox, hix
            else:
                xa = px + (ya - py) / dy * dx
                xb = px + (yb - py) / dy * dx
                if xb < xa:
                    xa, xb = xb, xa
                xa = max(xa, lox)
                xb = min(xb, hix)
            c0 = grid_cell(xa - GRID_PAD, x0, size, gx)
            c1 = grid_cell(xb + GRID_PAD, x0, size, gx)
            for col in range(c0, c1 + 1):
                cell = row * gx + col
                for m in range(start[cell], start[cell + 1]):
                    j = items[m]
                    if stamp[j] == i:
                        continue
                    stamp[j] = i
                    # the box and line culls, then the exact tests (written out here: a helper handed
                    # these arrays costs their reference counts on every call)
                    if not (lox <= hi[j, 0] and hix >= lo[j, 0] and loy <= hi[j, 1] and hiy >= lo[j, 1]):
                        continue
                    off = abs(nx * (centre[j, 0] - px) + ny * (centre[j, 1] - py))
                    if not off <= abs(nx) * half[j, 0] + abs(ny) * half[j, 1]:
                        continue
                    c = circ_row[j]
                    if c >= 0 and point_segment(circles[c, 0], circles[c, 1], px, py, dx, dy) - circles[c, 2] < limit:
                        bad[i] = True
                        break
                    for k in range(edge_start[j], edge_start[j] + edge_count[j]):
                        ax, ay = edges[k, 0, 0], edges[k, 0, 1]
                        if segment_segment(px, py, dx, dy, ax, ay, edges[k, 1, 0] - ax, edges[k, 1, 1] - ay) < limit:
                            bad[i] = True
                            break
                    if bad[i]:
                        break
                if bad[i]:
                    break
            if bad[i]:
                break


# --- the laser range finder: beams against segments and circles -------------------------


@jit
def segment_hits(ux, uy, ex, ey, wx, wy, ct, length, t_min, out):
    """``out[b]``: the nearest hit of beam b on the given segments (robot frame), as :func:`_cast_segments`.

    Per (segment, beam) numpy's operations one by one; the nearest, then
    ``maximum(t, 0)``.
    """
    for b in range(ux.shape[0]):
        best = math.inf
        for k in range(ex.shape[0]):
            denom = ux[b] * ey[k] - uy[b] * ex[k]
            if not denom < -PARALLEL_TOL * length[k]:
                continue
            cs = wx[k] * uy[b] - wy[k] * ux[b]
            if not (cs <= -S_TOL * denom and cs >= (1 + S_TOL) * denom):
                continue
            t = ct[k] / denom
            if not t < t_min and not best <= t:
                best = t
        out[b] = best if best > 0.0 else 0.0  # numpy's maximum(t, 0): +0.0 for either zero


@jit
def circle_hits(ux, uy, fx, fy, r, dist_c, t_floor, out):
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


@jit
def scan_segments(a, e, length, lo, hi, x, y, c, s, rs, t_min, ux, uy, out):
    """:func:`_cast_segments` after its look-ups: the culls, the rotation into the robot frame
    (``c, s`` the heading's cos and sin), then :func:`segment_hits`; numpy's operations one by one.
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
        if not ctk <= INSIDE_TOL * length[k]:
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
    segment_hits(ux, uy, ex[:n], ey[:n], wx[:n], wy[:n], ct[:n], ln[:n], t_min, out)


@jit
def scan_circles(circ, x, y, c, s, rs, t_floor, ux, uy, out):
    """:func:`_cast_circles` after its look-ups: the range cull, the rotation into the robot frame,
    then :func:`circle_hits`; numpy's operations one by one.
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
    circle_hits(ux, uy, fx[:n], fy[:n], r[:n], dist_c[:n], t_floor, out)


# --- clearance: point containment and the fan of feasibility segments ------------------


@jit
def rect_or_circle(rect_limits, rect_owner, circles, circle_owner, x, y):
    """:func:`fahp.sim.clearance.point_obstacle`'s first two tests: the owner of the first rect, else of the first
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


@jit
def obstacle_owner(px, py, rect_rows, rect_owner, circles, circle_owner, edges, starts, poly_owner, out):
    """:func:`obstacle_index_reference` point by point: the lowest-numbered obstacle containing each point
    (``px``, ``py``) into ``out``, -1 if none. A rect row ``[x0, y0, x1, y1]`` contains it iff
    ``x0 <= x <= x1`` and ``y0 <= y <= y1``; a circle iff ``(x - cx)^2 + (y - cy)^2 <= r^2``; a polygon
    iff an odd number of its edges cross the ray towards +x (:func:`fahp.sim.geometry.crossing_parity`:
    ``y0 <= y`` differs from ``y1 <= y`` and ``x < x0 + (y - y0)(x1 - x0) / (y1 - y0)``)."""
    n_poly = starts.shape[0]
    for k in range(px.shape[0]):
        x, y = px[k], py[k]
        best = -1
        for i in range(rect_rows.shape[0]):
            o = rect_owner[i]
            if (best < 0 or o < best) and rect_rows[i, 0] <= x and x <= rect_rows[i, 2] and rect_rows[i, 1] <= y \
                    and y <= rect_rows[i, 3]:
                best = o
        for i in range(circles.shape[0]):
            o = circle_owner[i]
            if best < 0 or o < best:
                dx, dy = x - circles[i, 0], y - circles[i, 1]
                if dx * dx + dy * dy <= circles[i, 2] * circles[i, 2]:
                    best = o
        for g in range(n_poly):
            o = poly_owner[g]
            if not (best < 0 or o < best):
                continue
            stop = starts[g + 1] if g + 1 < n_poly else edges.shape[0]
            odd = False
            for e in range(starts[g], stop):
                x0, y0, x1, y1 = edges[e, 0, 0], edges[e, 0, 1], edges[e, 1, 0], edges[e, 1, 1]
                if (y0 <= y) != (y1 <= y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
                    odd = not odd
            if odd:
                best = o
        out[k] = best


@jit
def fan_pairs(px, py, Q, ax, ay, ex, ey, ee_e, f_min, cx, cy, cr, cap, out):
    """``out[i]``: distance of the segment (px, py) -> Q[i] to the edges and circles given, as
    :func:`fahp.sim.clearance.segments_clearance` computes it (values above ``cap`` may be inf).

    Per edge: from the segment's end to the edge, and from the edge's two ends to the segment;
    per circle: from its centre to the segment less r (>= 0); then at least ``f_min`` (the start
    to the nearest edge), and 0 where the segment properly crosses an edge. ``hypot`` is taken
    only where the squared distance is within ``((r + cap)(1 + CULL))**2``. The operations are
    numpy's, one by one (``np.clip`` as :func:`clip01`).
    """
    grow = 1.0 + CULL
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
        slack = CULL * (1.0 + abs(px) + abs(py) + abs(dx) + abs(dy) + lim)
        for e in range(m):
            gap = max(min(ax[e], ax[e] + ex[e]) - hi_x, lo_x - max(ax[e], ax[e] + ex[e]),
                      min(ay[e], ay[e] + ey[e]) - hi_y, lo_y - max(ay[e], ay[e] + ey[e]))
            if gap > lim + slack:
                continue
            wax = qx - ax[e]
            way = qy - ay[e]
            t = clip01((wax * ex[e] + way * ey[e]) / ee_e[e])
            ux = wax - t * ex[e]
            uy = way - t * ey[e]
            if ux * ux + uy * uy <= lim2:
                best = min(best, math.hypot(ux, uy))
            wx0 = ax[e] - px
            wy0 = ay[e] - py
            wx1 = (ax[e] + ex[e]) - px
            wy1 = (ay[e] + ey[e]) - py
            for wx, wy in ((wx0, wy0), (wx1, wy1)):
                s = clip01((wx * dx + wy * dy) / ee_d)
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
            s = clip01((wx * dx + wy * dy) / ee_d)
            ux = wx - s * dx
            uy = wy - s * dy
            lc = (cr[c] + cap) * grow
            if ux * ux + uy * uy <= lc * lc:
                h = math.hypot(ux, uy) - cr[c]
                best = min(best, h if h > 0.0 else 0.0)
        if m:
            best = min(best, f_min)
        out[i] = 0.0 if cross else best


# --- numpy references of the ray casting kernels ---------------------------------------


def segment_hits_reference(ux, uy, ex, ey, wx, wy, ct, length, t_min):
    """The (segments x beams) numpy formulation that :func:`segment_hits` gives bit for bit."""
    ex, ey, wx, wy, ct, length = (a[:, None] for a in (ex, ey, wx, wy, ct, length))
    denom = ux * ey - uy * ex
    cs = wx * uy - wy * ux
    hit = (denom < -PARALLEL_TOL * length) & (cs <= -S_TOL * denom) & (cs >= (1 + S_TOL) * denom)
    t = np.divide(ct, denom, out=np.full(denom.shape, np.inf), where=hit)
    if t_min > -np.inf:
        t[t < t_min] = np.inf
    return np.maximum(t.min(axis=0), 0.0)


def circle_hits_reference(ux, uy, fx, fy, r, dist_c, t_floor):
    """The (circles x beams) numpy formulation that :func:`circle_hits` gives bit for bit."""
    fx, fy, r, dist_c = (a[:, None] for a in (fx, fy, r, dist_c))
    b = ux * fx + uy * fy
    cc = (dist_c - r) * (dist_c + r)
    disc = b * b - cc
    ok = disc >= -1e-12 * r * r
    sq = np.sqrt(np.maximum(disc, 0.0))
    t1 = np.divide(cc, sq - b, out=-b - sq, where=b < 0)
    ok &= t1 >= t_floor
    return np.maximum(np.where(ok, t1, np.inf).min(axis=0), 0.0)


def obstacle_index_reference(p, rect_rows, rect_owner, circles, circle_owner, edges, starts, poly_owner, n_obs):
    """:func:`obstacle_owner` in numpy: the (points x obstacles) containment matrix, then the first True."""
    from .geometry import crossing_parity

    inside = np.zeros((len(p), n_obs), dtype=bool)
    px, py = p[:, 0:1], p[:, 1:2]
    r = rect_rows
    if len(r):
        inside[:, rect_owner] = (px >= r[:, 0]) & (px <= r[:, 2]) & (py >= r[:, 1]) & (py <= r[:, 3])
    c = circles
    if len(c):
        inside[:, circle_owner] = (px - c[:, 0]) ** 2 + (py - c[:, 1]) ** 2 <= c[:, 2] ** 2
    if len(edges):
        crossings = np.add.reduceat(crossing_parity(p, edges).astype(np.int64), starts, axis=1)
        inside[:, poly_owner] = crossings % 2 == 1
    return np.where(inside.any(axis=1), np.argmax(inside, axis=1), -1)


def points_nearest_reference(P, A, E, C):
    """:func:`points_nearest` in numpy: the (points x surfaces) distances and the first argmin, edges first."""
    from .geometry import point_segment_distance

    d_seg = point_segment_distance(P[:, None, :], A[None], E[None])
    d_circ = np.abs(np.hypot(P[:, 0:1] - C[:, 0], P[:, 1:2] - C[:, 1]) - C[:, 2])
    d = np.concatenate([d_seg, d_circ], axis=1)
    if d.shape[1] == 0:
        return np.full(len(P), np.inf), np.full(len(P), -1)
    k = np.argmin(d, axis=1)
    return d[np.arange(len(P)), k], k


def segments_nearest_reference(P, D, A, E, C):
    """:func:`segments_nearest` in numpy: the (segments x surfaces) distances (:func:`fahp.sim.geometry.segment_distance`,
    and from the discs' centres less their radius, at least 0) and the first argmin, edges first."""
    from .geometry import point_segment_distance, segment_distance

    p, d = P[:, None, :], D[:, None, :]
    d_seg = segment_distance(p, d, A[None], E[None])
    d_circ = np.maximum(point_segment_distance(C[None, :, :2], p, d) - C[None, :, 2], 0.0)
    dist = np.concatenate([d_seg, d_circ], axis=1)
    if dist.shape[1] == 0:
        return np.full(len(P), np.inf), np.full(len(P), -1)
    k = np.argmin(dist, axis=1)
    return dist[np.arange(len(P)), k], k
