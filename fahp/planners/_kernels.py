"""The planners' compiled loops (their memory of points, the DWA's window, the route's look-ups and
clusters, the shortest path's bitangents).

Every kernel is :data:`fahp.compiled.jit` (no fastmath: each operation is the
one written, in the order written) and calls compiled functions of this module
only, which keeps numba's on-disk cache valid. Each docstring names the numpy
expression it gives bit for bit; the numpy (or scipy) references the tests hold
the kernels to (:func:`rollout_reference`, :func:`stamp_reference`, ...) live here too, or
beside their module's main path.
"""

from __future__ import annotations

import math

import numpy as np

from ..angles import wrap_angle
from ..compiled import inline, jit

# --- the memory of hit points (fahp.planners.memory) ---------------------------------


@jit
def bucket_link(head, nxt, pts, start, stop, x0, y0, size):
    """Push points ``start:stop`` onto the linked lists of their buckets."""
    nbx, nby = head.shape
    for k in range(start, stop):
        i = min(max(int((pts[k, 0] - x0) / size), 0), nbx - 1)
        j = min(max(int((pts[k, 1] - y0) / size), 0), nby - 1)
        nxt[k] = head[i, j]
        head[i, j] = k


@inline
def bucket_span(lo, hi, origin, size, n):
    """Bucket indices ``i0..i1`` holding every point filed (by :func:`bucket_link`) between ``lo`` and ``hi``.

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


@inline
def nearest2(x, y, reach, bound2, stop, pts, head, nxt, bx0, by0, size):
    """Smallest squared distance below ``bound2`` from (x, y) to a kept point (inf if none).

    Only buckets meeting the square of half-side ``reach`` round (x, y) are
    read. Returns early at a point closer than ``stop`` (squared distance
    below ``stop**2`` and its root below ``stop``); ``stop = 0`` never does.
    """
    nbx, nby = head.shape
    i0, i1 = bucket_span(x - reach, x + reach, bx0, size, nbx)
    j0, j1 = bucket_span(y - reach, y + reach, by0, size, nby)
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


@jit
def distances(q, bound, pts, head, nxt, bx0, by0, size, out):
    """``out[i]``: distance from q[i] to the nearest kept point if its square is below ``bound**2``, else inf."""
    reach = bound * (1.0 + 1e-9) + 1e-12
    bound2 = bound * bound
    for i in range(q.shape[0]):
        d2 = nearest2(q[i, 0], q[i, 1], reach, bound2, 0.0, pts, head, nxt, bx0, by0, size)
        out[i] = math.sqrt(d2) if d2 < bound2 else math.inf


@inline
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


@inline
def closer(x, y, required, pts, head, nxt, bx0, by0, size):
    """Whether a kept point is closer than ``required`` to (x, y): ``d < required`` of a k-d tree query
    bounded by ``required``, exactly (``d**2`` below ``required**2`` and ``d`` below ``required``).

    The bucket arguments are the last six of :meth:`PointMap.kernel_args`; ``(x, y)`` must be finite.
    """
    r2 = required * required
    d2 = nearest2(x, y, required * (1.0 + 1e-9) + 1e-12, r2, required, pts, head, nxt, bx0, by0, size)
    return d2 < r2 and math.sqrt(d2) < required


@jit
def blocked(xy, required, state, answers, gx0, gy0, cell, pts, head, nxt, bx0, by0, size, out):
    """``out[i]``: whether position i is closer than ``required`` to a kept point: the grid's
    :func:`verdict`, and :func:`closer` where it is undecided.

    (Compiled callers spell this out rather than call a function doing it: numba inlines
    one level only, and a call per sample costs more than the test.)
    """
    for i in range(xy.shape[0]):
        x, y = xy[i, 0], xy[i, 1]
        v = verdict(x, y, state, answers, gx0, gy0, cell)
        out[i] = v == 2 or (v == 1 and closer(x, y, required, pts, head, nxt, bx0, by0, size))


@jit
def beams_through(px, py, th, a0, res, beams, rmax, ranges, tol, pts, head, nxt, bx0, by0, size, drop):
    """:func:`fahp.planners.memory.beams_through_reference`'s flags into ``drop`` (False on entry), by its
    operations (Python's float ``%`` is numpy's ``mod``), reading the buckets within ``rmax`` only; returns how many."""
    nbx, nby = head.shape
    i0, i1 = bucket_span(px - rmax, px + rmax, bx0, size, nbx)
    j0, j1 = bucket_span(py - rmax, py + rmax, by0, size, nby)
    echo = rmax * (1.0 - 1e-12)
    two_pi = 2.0 * math.pi
    count = 0
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            k = head[i, j]
            while k >= 0:
                dx = pts[k, 0] - px
                dy = pts[k, 1] - py
                d = np.hypot(dx, dy)
                if d < rmax:
                    rel = (np.arctan2(dy, dx) - th + math.pi) % two_pi - math.pi
                    b = np.rint((rel - a0) / res)
                    if b >= 0.0 and b < beams:
                        r = ranges[int(b)]
                        if r < echo and r > d + tol:
                            drop[k] = True
                            count += 1
                k = nxt[k]
    return count


@jit
def on_grid(pts, x0, y0, cell, n0, n1):
    """Whether every point is finite with ``(p - origin) / cell`` in [1, n - 1) on both axes
    (:meth:`PointMap.add`'s check: its stamp and its buckets stay inside the arrays)."""
    for k in range(pts.shape[0]):
        ux = (pts[k, 0] - x0) / cell
        uy = (pts[k, 1] - y0) / cell
        if not (ux >= 1.0 and uy >= 1.0 and ux < n0 - 1 and uy < n1 - 1):  # NaN fails, and so does inf
            return False
    return True


EMPTY_KEY = np.iinfo(np.int64).min  #: an empty slot of the key table


@jit
def fresh_keys(table, keys, fresh, sentinel_seen):
    """Insert ``keys`` into the open-addressing ``table``; ``fresh[i]``: whether key i was new.

    A key already in the table, or earlier in ``keys``, is not fresh. The key equal to the
    empty-slot marker is remembered in ``sentinel_seen[0]`` instead. Returns the number inserted.
    """
    mask = table.shape[0] - 1
    added = 0
    for i in range(keys.shape[0]):
        k = keys[i]
        if k == EMPTY_KEY:
            fresh[i] = not sentinel_seen[0]
            sentinel_seen[0] = True
            continue
        h = k ^ (k >> 29)  # mix the high bits (the x cell) into the low ones before hashing
        h = h * -7046029254386353131
        h = (h ^ (h >> 32)) & mask
        while table[h] != EMPTY_KEY and table[h] != k:
            h = (h + 1) & mask
        fresh[i] = table[h] == EMPTY_KEY
        if fresh[i]:
            table[h] = k
            added += 1
    return added


@inline
def _stamp_run(dx2, y0, cell, py, u, h, lo, hi, jm, bound2):
    """The run ``[a, b]`` of rows ``lo..hi`` round ``jm`` (which is in it) with ``dx2 + dy * dy < bound2``,
    ``dy = y0 + (j + 1/2) cell - py``: ends estimated as ``u -+ h``, then moved row by row until
    confirmed by those squared distances."""
    a, b = min(max(int(math.ceil(u - h)), lo), jm), max(min(int(math.floor(u + h)), hi), jm)
    while a > lo and dx2 + (y0 + (a - 0.5) * cell - py) ** 2 < bound2:
        a -= 1
    while not dx2 + (y0 + (a + 0.5) * cell - py) ** 2 < bound2:
        a += 1
    while b < hi and dx2 + (y0 + (b + 1.5) * cell - py) ** 2 < bound2:
        b += 1
    while not dx2 + (y0 + (b + 0.5) * cell - py) ** 2 < bound2:
        b -= 1
    return a, b


@jit
def stamp(pts, state, x0, y0, cell, inner, outer):
    """Raise the grid states round each point of ``pts`` (K, 2): 2 (blocked) on the cells whose centre
    ``(x0 + (i + 1/2) cell, y0 + (j + 1/2) cell)`` is closer than ``inner`` to it, 1 (undecided) on the
    others closer than ``outer``; none blocked where ``inner <= 0`` (a cell wider than the clearance).
    :func:`stamp_reference`'s states: along a column the squared distance falls, then rises (each
    rounded step of ``dy`` is monotone in ``j``), so the cells below a bound form one run (:func:`_stamp_run`)."""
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
        u = (py - y0) / cell - 0.5  # the row whose centre is at py
        jc = min(max(j0 if not u > j0 else (j1 if u >= j1 else int(u + 0.5)), j0), j1)
        for i in range(i0, i1 + 1 if j1 >= j0 else i0):
            dx = x0 + (i + 0.5) * cell - px
            dx2 = dx * dx
            if dx2 >= outer2:
                continue
            jm, dm = jc, dx2 + (y0 + (jc + 0.5) * cell - py) ** 2  # downhill to the column's least
            for step in (-1, 1):
                while j0 <= jm + step <= j1 and dx2 + (y0 + (jm + step + 0.5) * cell - py) ** 2 < dm:
                    jm += step
                    dm = dx2 + (y0 + (jm + 0.5) * cell - py) ** 2
            if not dm < outer2:
                continue
            oa, ob = _stamp_run(dx2, y0, cell, py, u, math.sqrt(outer2 - dx2) / cell, j0, j1, jm, outer2)
            ia, ib = _stamp_run(dx2, y0, cell, py, u, math.sqrt(inner2 - dx2) / cell, oa, ob, jm, inner2) if (
                dm < inner2) else (jm + 1, jm)
            state[i, ia:ib + 1] = 2
            for j in range(oa, ob + 1):
                if state[i, j] == 0:
                    state[i, j] = 1


@jit
def window_hits(px, py, th, vf, dt, t, sinc, half, reach, brake_dv, brake_sinc, brake_th, brake_half, free2, required,
                 state, answers, gx0, gy0, cell, pts, head, nxt, bx0, by0, size, first, brake_free, x_end, y_end):
    """The DWA window's collision tests (:func:`fahp.planners.dwa.evaluate_window`), sample by sample, with the
    numbers of the numpy expressions they replace.

    Trajectory k holds ``(vf[k], ws[j])``, ``j = k % nw``. Its held sample s is at chord
    ``c = vf[k] t[s] sinc[j, s]`` in the direction ``th + half[j, s]`` from ``(px, py)``
    (``fahp.planners.dwa._held``), asked about only while ``s vf[k] dt <= reach``. Its braking step s has
    chord ``max(0, vf[k] - brake_dv[s]) dt brake_sinc[j, s]`` in the direction
    ``(th + brake_th[j, s]) + brake_half[j, s]``, summed in ``numpy.cumsum``'s order
    (:func:`fahp.planners.dwa.rollout`). The cos and sin of those angles are taken once per yaw rate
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
    # NaN or -inf: nothing is skipped, and the first sample reports the pose. A negative free2 (the
    # robot already inside its clearance) frees no sample at all.
    inside = (math.sqrt(free2) * (1.0 - 1e-9) - 1e-12 * (1.0 + abs(px) + abs(py) + reach)) if free2 > 0.0 else -math.inf
    # Skipped as inside: the samples before the first with abs(v) t[s] >= inside (monotone in s), found
    # once per speed (the grid repeats a speed over nw yaw rates); the reach test still comes first.
    s_lo, v_lo = 0, math.nan
    for k in range(n_k):
        j = k % nw
        v = vf[k]
        first[k] = n
        if not v == v_lo:
            v_lo = v
            s_lo = 0
            while s_lo < n and not s_lo * v * dt > reach and abs(v) * t[s_lo] < inside:
                s_lo += 1
        for s in range(s_lo, n):
            if s * v * dt > reach:
                break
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



@inline
def beam_window(dx, dy, d2, r, r2, rho, th, a0, res, n):
    """The beams ``[lo, hi]`` whose segment (length ``rho`` from the robot at heading ``th``, beam 0 at
    ``a0``, ``res`` apart) can come within ``r`` of the point (``dx``, ``dy``) from the robot (``d2`` its
    squared distance, ``r2 = r * r``): the cone the point's disc subtends, a beam wider each side;
    every beam when the robot is inside the disc or the cone is wider than 1.2 rad."""
    lo, hi = 0, n - 1
    if d2 > r2:
        d = math.sqrt(d2)
        if math.sqrt(d2 - r2) <= rho:
            alpha = math.asin(r / d)
        else:
            ca = (d2 + rho * rho - r2) / (2.0 * d * rho)
            alpha = math.acos(min(1.0, max(-1.0, ca)))
        if alpha < 1.2:
            phi = math.atan2(dy, dx) - th
            phi = (phi + math.pi) % (2.0 * math.pi) - math.pi
            lo = max(int(math.floor((phi - alpha - a0) / res)) - 1, 0)
            hi = min(int(math.ceil((phi + alpha - a0) / res)) + 1, n - 1)
    return lo, hi


@inline
def capsule_mark(px, py, th, a0, res, c, s, rho, r0, kappa, qx, qy, out):
    """Mark ``out[b]`` for the beams whose capsule holds the point (qx, qy): within ``R = r0 + kappa d`` of the
    segment from (px, py) along beam b for ``rho`` (``d`` the point's distance from (px, py)), and ahead of
    the robot along it (a point beside or behind the move is left: the body only moves away from it).

    Beam b's direction is ``(c[b], s[b])`` at the relative angle ``a0 + b res`` from the heading ``th``.
    The point can lie in the capsules of the beams within ``alpha`` of its bearing only (the distance to
    a segment turning away from it only grows): those are culled, with a beam to spare on each side, and
    every other beam is decided by the exact point-segment distance (:func:`capsules_blocked_reference`'s).
    """
    n = c.shape[0]
    dx = qx - px
    dy = qy - py
    d2 = dx * dx + dy * dy
    r = r0 + kappa * math.sqrt(d2)
    reach = rho + r
    if d2 >= reach * reach:
        return
    r2 = r * r
    lo, hi = beam_window(dx, dy, d2, r, r2, rho, th, a0, res, n)
    for b in range(lo, hi + 1):
        t = dx * c[b] + dy * s[b]
        if t <= 0.0:
            continue  # a point beside or behind the move: the body only moves away from it
        t = t if t < rho else rho
        ex = dx - t * c[b]
        ey = dy - t * s[b]
        if ex * ex + ey * ey < r2:
            out[b] = True


@jit
def capsules_blocked(px, py, th, a0, res, c, s, rho, r0, kappa, hits, pts, head, nxt, bx0, by0, size, out):
    """``out[b]`` True where a point of ``hits`` (K, 2) or of the memory's buckets (the last six of
    :meth:`fahp.planners.memory.PointMap.kernel_args`) lies in beam b's capsule (:func:`capsule_mark`)."""
    for k in range(hits.shape[0]):
        capsule_mark(px, py, th, a0, res, c, s, rho, r0, kappa, hits[k, 0], hits[k, 1], out)
    reach = (rho + r0) / (1.0 - kappa) if kappa < 1.0 else 1e300  # no point farther can be within its R
    nbx, nby = head.shape
    i0, i1 = bucket_span(px - reach, px + reach, bx0, size, nbx)
    j0, j1 = bucket_span(py - reach, py + reach, by0, size, nby)
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            k = head[i, j]
            while k >= 0:
                capsule_mark(px, py, th, a0, res, c, s, rho, r0, kappa, pts[k, 0], pts[k, 1], out)
                k = nxt[k]


@inline
def capsule_least(px, py, th, a0, res, c, s, rho, kappa, limit, qx, qy, out):
    """``out[b] = min(out[b], |q - seg_b| - kappa d)`` for the beams whose segment (from (px, py) along
    beam b for ``rho``) comes within ``limit + kappa d`` of the point q (``d`` its distance from (px, py)):
    :func:`capsule_mark`'s cone culling, with the running least slack in place of a flag."""
    n = c.shape[0]
    dx = qx - px
    dy = qy - py
    d2 = dx * dx + dy * dy
    d = math.sqrt(d2)
    r = limit + kappa * d
    reach = rho + r
    if d2 >= reach * reach:
        return
    r2 = r * r
    lo, hi = beam_window(dx, dy, d2, r, r2, rho, th, a0, res, n)
    for b in range(lo, hi + 1):
        t = dx * c[b] + dy * s[b]
        if t <= 0.0:
            continue  # beside or behind: the move never comes nearer it than the robot is now
        t = t if t < rho else rho
        ex = dx - t * c[b]
        ey = dy - t * s[b]
        e2 = ex * ex + ey * ey
        if e2 < r2:
            v = math.sqrt(e2) - kappa * d
            if v < out[b]:
                out[b] = v


@jit
def capsules_slack(px, py, th, a0, res, c, s, rho, kappa, limit, hits, pts, head, nxt, bx0, by0, size, out):
    """``out[b]``: the least ``|q - seg_b| - kappa d`` over the points of ``hits`` and of the memory's buckets,
    at most ``limit`` (``out`` holds ``limit`` on entry)."""
    for k in range(hits.shape[0]):
        capsule_least(px, py, th, a0, res, c, s, rho, kappa, limit, hits[k, 0], hits[k, 1], out)
    reach = (rho + limit) / (1.0 - kappa) if kappa < 1.0 else 1e300
    nbx, nby = head.shape
    i0, i1 = bucket_span(px - reach, px + reach, bx0, size, nbx)
    j0, j1 = bucket_span(py - reach, py + reach, by0, size, nby)
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            k = head[i, j]
            while k >= 0:
                capsule_least(px, py, th, a0, res, c, s, rho, kappa, limit, pts[k, 0], pts[k, 1], out)
                k = nxt[k]


# --- the dynamic window (fahp.planners.dwa) ---------------------------------------


#: The 3x3 binomial kernel of sigma.
KERNEL = np.outer([1.0, 2.0, 1.0], [1.0, 2.0, 1.0]) / 16.0


@jit
def smooth(g, kernel, out):
    """sigma: ``scipy.ndimage.convolve(g, kernel, mode="nearest")`` of a symmetric 3x3 kernel, bit for bit.

    Each output is ndimage's sum, from 0, of the nine products in row-major
    order, the grid's edge values repeated beyond it.
    """
    n_i, n_j = g.shape
    for i in range(n_i):
        for j in range(n_j):
            acc = 0.0
            for a in range(3):
                ii = min(max(i + a - 1, 0), n_i - 1)
                for b in range(3):
                    acc += g[ii, min(max(j + b - 1, 0), n_j - 1)] * kernel[a, b]
            out[i, j] = acc


@jit
def window_score(vf, nw, dt, n_h, first, brake_free, v_brake, a_max, bearing, th_end, cap, v_max, weights, smoothing,
           kernel, dist, admissible, heading, clear, vel, g, score):
    """The window's terms, G (``g``, scratch) and the score: the flat index of the best sample, -1 if none
    (:func:`evaluate_window`; ``score`` is then left unset).

    numpy's expressions one sample at a time, in its order: ``dist``, the
    admissibility test, ``heading = 1 - |wrap(bearing - theta_end)| / pi`` (the
    wrap :func:`fahp.angles.wrap_angle`'s, with numpy's ``mod``), the
    clearance and velocity terms, then G normalised by each term's largest
    admissible value, summed from 0 in the order heading, clearance, velocity;
    sigma by :func:`smooth`; the first maximum, as ``argmax``.
    """
    k = vf.size
    two_pi = 2.0 * np.pi
    anyone = False
    for i in range(k):
        d = vf[i] * dt * first[i] if first[i] < n_h else np.inf
        dist[i] = d
        ok = brake_free[i] and (vf[i] <= math.sqrt(2.0 * d * a_max) or vf[i] == v_brake)
        admissible[i] = ok
        anyone = anyone or ok
        m = np.fmod(bearing[i] - th_end[i % nw] + np.pi, two_pi)  # np.mod: fmod moved into [0, 2 pi)
        if m < 0.0:  # (np.mod's +0.0 for a zero remainder gives the same |a| as fmod's -0.0)
            m += two_pi
        a = m - np.pi
        if a >= np.pi:
            a = a - two_pi
        heading[i] = 1.0 - abs(a) / np.pi
        clear[i] = min(d, cap)
        vel[i] = vf[i] / v_max
    if not anyone:
        return -1
    for i in range(k):
        g[i] = 0.0
    for term, weight in ((heading, weights[0]), (clear, weights[1]), (vel, weights[2])):
        top = -np.inf
        for i in range(k):
            if admissible[i] and term[i] > top:
                top = term[i]
        if weight > 0 and top > 0:
            for i in range(k):
                g[i] = g[i] + weight * term[i] / top
    for i in range(k):
        if not admissible[i]:
            g[i] = 0.0
    if smoothing:
        smooth(g.reshape((k // nw, nw)), kernel, score.reshape((k // nw, nw)))
    else:
        score[:] = g
    best = 0
    for i in range(k):
        score[i] = score[i] if admissible[i] else -np.inf
        if score[i] > score[best]:
            best = i
    return best


@inline
def sinc1(x):
    """:func:`sinc_reference` of one number, in compiled loops."""
    return np.sin(x) / x if x != 0 else 1.0


@jit
def omega_tables(ws, t, alpha_max, dt, half, sinc, brake_th, brake_half, brake_sinc):
    """The per-yaw-rate tables of :func:`_window_geometry`, numpy's expressions element by element.

    ``half[j, s - 1] = ws[j] (0.5 t[s])`` and its :func:`sinc_reference` for the samples s = 1..n_h
    (``numpy.multiply.outer(ws, 0.5 t)``); per braking step k the yaw rate
    ``sign(w) max(0, |w| - (k alpha_max) dt)`` times dt, summed from 0 into ``brake_th``
    (``numpy.cumsum``'s order), its half (``brake_half``) and that half's sinc. numba's ``np.sin``
    calls the libm numpy's float64 loop calls (a test compares them on this machine).
    """
    nb = brake_half.shape[1]
    for j in range(ws.shape[0]):
        w = ws[j]
        for s in range(1, t.shape[0]):
            x = w * (0.5 * t[s])
            half[j, s - 1] = x
            sinc[j, s - 1] = sinc1(x)
        sign = 1.0 if w > 0 else (-1.0 if w < 0 else 0.0)  # np.sign: 0.0 for either zero
        brake_th[j, 0] = 0.0
        turned = 0.0
        for k in range(nb):
            rest = abs(w) - k * alpha_max * dt
            d = sign * (rest if rest > 0.0 else 0.0) * dt  # np.maximum(0.0, rest): |w| is never -0.0
            turned = d if k == 0 else turned + d
            brake_th[j, k + 1] = turned
            h = 0.5 * d
            brake_half[j, k] = h
            brake_sinc[j, k] = sinc1(h)


@jit
def arc(x0, y0, th0, v, w, dt, n, out):
    """:func:`_executed_arc` into ``out`` (n + 1, 3): rollout_reference's operations on scalars, in its order."""
    h = dt / n
    dth = w * h
    half = 0.5 * dth
    chord = v * h * sinc1(half)  # v dt times sinc_reference(dth / 2)
    out[0, 0] = x0 + 0.0
    out[0, 1] = y0 + 0.0
    out[0, 2] = th0 + 0.0
    turned = 0.0
    sx = 0.0
    sy = 0.0
    for i in range(n):
        mid = (th0 + turned) + half
        tx = chord * np.cos(mid)
        ty = chord * np.sin(mid)
        sx = tx if i == 0 else sx + tx
        sy = ty if i == 0 else sy + ty
        turned = dth if i == 0 else turned + dth
        out[i + 1, 0] = x0 + sx
        out[i + 1, 1] = y0 + sy
        out[i + 1, 2] = th0 + turned


# --- the route (fahp.planners.route) ---------------------------------------------


@jit
def route_project(points, edges, s, x, y, s_min, s_max):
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


@inline
def _root(parent, a):
    """The root of ``a``'s set, halving the path on the way."""
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@jit
def union(parent, pairs):
    """Join the sets of every pair's two nodes (``pairs`` (E, 2)) in the union-find ``parent``; the root of a
    set is always its smallest node."""
    for e in range(pairs.shape[0]):
        a = _root(parent, pairs[e, 0])
        b = _root(parent, pairs[e, 1])
        if a < b:
            parent[b] = a
        elif b < a:
            parent[a] = b


@jit
def labels(parent, label):
    """Number the sets of the union-find ``parent`` (built by :func:`union`) into ``label``; returns their
    number. Sets are numbered in the order of their smallest nodes, as :func:`fahp.planners.route.components_reference`
    (scipy's ``connected_components``) numbers the components of the graph of the pairs."""
    count = 0
    for i in range(parent.shape[0]):
        r = _root(parent, i)
        if r == i:
            label[i] = count
            count += 1
        else:
            label[i] = label[r]
    return count


@jit
def beam_ends(x, y, c, s, ux, uy, ranges, limit, out):
    """:func:`hit_points`' ends into ``out``, in beam order; returns their number. numpy's
    operations one by one: the rotation as :meth:`fahp.sim.robot.LRF.directions` does it, then
    ``x + r * direction``."""
    n = 0
    for b in range(ranges.shape[0]):
        r = ranges[b]
        if r < limit:
            out[n, 0] = x + r * (c * ux[b] - s * uy[b])
            out[n, 1] = y + r * (s * ux[b] + c * uy[b])
            n += 1
    return n


# --- the shortest path (fahp.planners.shortest) --------------------------------------------


@inline
def on_wedge(nx, ny, full, cos_lo, sin_lo, sin_hi, cos_hi):
    """:func:`fahp.planners.shortest._on_wedge` of one direction: ``full`` or both sines >= -1e-9, the sines
    formed as there (``cos(lo) n_y - sin(lo) n_x`` and ``n_x sin(hi) - n_y cos(hi)``)."""
    return full or (cos_lo * ny - sin_lo * nx >= -1e-9 and nx * sin_hi - ny * cos_hi >= -1e-9)


@jit
def bitangents(centres, rho, full, cos_lo, sin_lo, sin_hi, cos_hi, ii, jj, pts, nrm):
    """:func:`fahp.planners.shortest._bitangents_reference`, pair by pair: into ``ii``, ``jj`` (the circles),
    ``pts`` (T, 4: both tangent points) and ``nrm`` (T, 4: both directions); returns T, or -1 if the
    arrays cannot hold them all.

    Blocks in the reference's order (outer tangents, then inner; the ``+`` root, then the ``-``), each
    over the pairs i < j in ``numpy.triu_indices`` order; every number formed by the reference's
    operations in its order: ``d = c_j - c_i``, ``D = hypot(d)``, ``u = d / D``, ``v = (-u_y, u_x)``,
    ``a = (rho_i -/+ rho_j) / D``, ``b = sqrt(max(1 - a a, 0))``, ``n = a u + (sigma b) v``. The wedge's
    cosines and sines are the reference's, taken once per circle by numpy and handed in.
    """
    K = centres.shape[0]
    t = 0
    for block in range(4):
        s = 1.0 if block < 2 else -1.0
        sigma = 1.0 if block % 2 == 0 else -1.0
        for i in range(K):
            for j in range(i + 1, K):
                dx = centres[j, 0] - centres[i, 0]
                dy = centres[j, 1] - centres[i, 1]
                D = math.hypot(dx, dy)
                if not D > 1e-12:
                    continue
                point_i = rho[i] == 0
                point_j = rho[j] == 0
                if s < 0 and (point_i or point_j):  # with a point end the inner tangents repeat the outer ones
                    continue
                if sigma < 0 and point_i and point_j:  # two points: one segment, not two
                    continue
                a = (rho[i] - s * rho[j]) / D
                if not abs(a) <= 1.0:
                    continue
                q = 1.0 - a * a
                b = math.sqrt(q if q > 0.0 else 0.0)
                ux = dx / D
                uy = dy / D
                sb = sigma * b
                nx = a * ux + sb * -uy
                ny = a * uy + sb * ux
                mx = s * nx
                my = s * ny
                if not (on_wedge(nx, ny, full[i], cos_lo[i], sin_lo[i], sin_hi[i], cos_hi[i])
                        and on_wedge(mx, my, full[j], cos_lo[j], sin_lo[j], sin_hi[j], cos_hi[j])):
                    continue
                if t == ii.shape[0]:
                    return -1
                ii[t] = i
                jj[t] = j
                pts[t, 0] = centres[i, 0] + rho[i] * nx
                pts[t, 1] = centres[i, 1] + rho[i] * ny
                pts[t, 2] = centres[j, 0] + rho[j] * mx
                pts[t, 3] = centres[j, 1] + rho[j] * my
                nrm[t, 0] = nx
                nrm[t, 1] = ny
                nrm[t, 2] = mx
                nrm[t, 3] = my
                t += 1
    return t


# --- numpy references of the kernels -----------------------------------------------


def sinc_reference(x: np.ndarray) -> np.ndarray:
    """sin(x) / x, 1 at 0 (no cancellation for small x)."""
    x = np.asarray(x, dtype=float)
    return np.divide(np.sin(x), x, out=np.ones_like(x), where=x != 0)


def held_reference(pose: np.ndarray, v: np.ndarray, omega: np.ndarray, n: int, dt: float) -> np.ndarray:
    """:func:`rollout_reference` of commands held constant for n steps, in closed form, shape (K, n + 1, 3).

    After time t the robot is at chord ``v t sinc(omega t / 2)`` in direction
    ``theta + omega t / 2``.
    """
    pose = np.asarray(pose, dtype=float)
    t = np.arange(n + 1) * dt
    half = np.multiply.outer(np.asarray(omega, dtype=float), 0.5 * t)
    s = np.multiply.outer(np.asarray(v, dtype=float), t) * sinc_reference(half)
    ang = pose[2] + half
    return np.stack([pose[0] + s * np.cos(ang), pose[1] + s * np.sin(ang), pose[2] + 2.0 * half], axis=-1)


def rollout_reference(pose, v, omega, dt: float) -> np.ndarray:
    """Integrate the unicycle exactly under piecewise-constant commands.

    Each step holds ``(v, omega)`` for ``dt``: the robot moves along the arc
    of chord ``v dt sinc(omega dt / 2)`` in direction ``theta + omega dt / 2``
    and turns by ``omega dt`` (exact; a straight line when ``omega = 0``).

    Parameters
    ----------
    pose : array_like (3,)
        Start ``(x, y, theta)`` [m, m, rad].
    v, omega : array_like (K, n)
        Commands of K trajectories over n steps.
    dt : float

    Returns
    -------
    ndarray (K, n + 1, 3)
        Poses, the start first; theta is continuous (not wrapped).
    """
    pose = np.asarray(pose, dtype=float)
    v = np.atleast_2d(np.asarray(v, dtype=float))
    dth = np.atleast_2d(np.asarray(omega, dtype=float)) * dt
    v, dth = np.broadcast_arrays(v, dth)
    k = v.shape[0]
    zero = np.zeros((k, 1))
    th = pose[2] + np.concatenate([zero, np.cumsum(dth, axis=1)], axis=1)
    chord = v * dt * sinc_reference(0.5 * dth)
    mid = th[:, :-1] + 0.5 * dth
    x = pose[0] + np.concatenate([zero, np.cumsum(chord * np.cos(mid), axis=1)], axis=1)
    y = pose[1] + np.concatenate([zero, np.cumsum(chord * np.sin(mid), axis=1)], axis=1)
    return np.stack([x, y, th], axis=-1)


def omega_tables_reference(ws, t, alpha_max, dt, nb):
    """:func:`omega_tables` in numpy: ``half``, ``sinc``, ``brake_th``, ``brake_half``, ``brake_sinc``."""
    half = np.multiply.outer(ws, 0.5 * t)
    k = np.arange(nb)
    w_tail = np.sign(ws)[:, None] * np.maximum(0.0, np.abs(ws)[:, None] - k * alpha_max * dt)
    dth = w_tail * dt
    brake_th = np.concatenate([np.zeros((ws.size, 1)), np.cumsum(dth, axis=1)], axis=1)
    return half[:, 1:], sinc_reference(half)[:, 1:], brake_th, 0.5 * dth, sinc_reference(0.5 * dth)


def window_score_reference(vf, nw, dt, n_h, first, brake_free, v_brake, a_max, bearing, th_end, cap, v_max, weights,
                           smoothing):
    """:func:`window_score` in numpy: ``(best, dist, admissible, heading, clear, vel, score)``."""
    from scipy.ndimage import convolve

    dist = np.where(first < n_h, vf * dt * first, np.inf)
    admissible = brake_free & ((vf <= np.sqrt(2.0 * dist * a_max)) | (vf == v_brake))
    heading = 1.0 - np.abs(wrap_angle(bearing - np.tile(th_end, vf.size // nw))) / np.pi
    clear, vel = np.minimum(dist, cap), vf / v_max
    score, best = np.full(vf.size, -np.inf), -1
    if admissible.any():
        g = np.zeros(vf.size)
        for weight, term in zip(weights, (heading, clear, vel)):
            top = term[admissible].max()
            if weight > 0 and top > 0:
                g += weight * term / top
        g = np.where(admissible, g, 0.0)
        if smoothing:
            g = convolve(g.reshape(-1, nw), KERNEL, mode="nearest").ravel()
        score = np.where(admissible, g, -np.inf)
        best = int(np.argmax(score))
    return best, dist, admissible, heading, clear, vel, score


def capsules_blocked_reference(px, py, c, s, rho, r0, kappa, points) -> np.ndarray:
    """:func:`capsules_blocked` in numpy: every (beam, point) pair's clamped point-segment distance."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    dx, dy = points[:, 0] - px, points[:, 1] - py
    r = r0 + kappa * np.sqrt(dx * dx + dy * dy)
    along = np.multiply.outer(c, dx) + np.multiply.outer(s, dy)
    t = np.minimum(np.maximum(along, 0.0), rho)
    ex, ey = dx - t * c[:, None], dy - t * s[:, None]
    return ((ex * ex + ey * ey < r * r) & (along > 0.0)).any(axis=1) if len(points) else np.zeros(len(c), dtype=bool)


def capsules_slack_reference(px, py, c, s, rho, kappa, limit, points) -> np.ndarray:
    """:func:`capsules_slack` in numpy: every (beam, point ahead) pair's clamped point-segment distance less
    ``kappa d``, the least per beam, at most ``limit``."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if not len(points):
        return np.full(len(c), float(limit))
    dx, dy = points[:, 0] - px, points[:, 1] - py
    d = np.sqrt(dx * dx + dy * dy)
    along = np.multiply.outer(c, dx) + np.multiply.outer(s, dy)
    t = np.minimum(np.maximum(along, 0.0), rho)
    ex, ey = dx - t * c[:, None], dy - t * s[:, None]
    slack = np.where(along > 0.0, np.sqrt(ex * ex + ey * ey) - kappa * d, np.inf)
    return np.minimum(slack.min(axis=1), limit)


def stamp_reference(pts, state, x0, y0, cell, inner, outer) -> np.ndarray:
    """:func:`stamp` in numpy: every cell's centre against every point, the states raised (a new array)."""
    state, i2 = np.array(state, dtype=np.uint8), inner * inner if inner > 0.0 else -1.0
    cx, cy = x0 + (np.arange(state.shape[0]) + 0.5) * cell, y0 + (np.arange(state.shape[1]) + 0.5) * cell
    for px, py in np.asarray(pts, dtype=float).reshape(-1, 2):
        d2 = np.add.outer((cx - px) * (cx - px), (cy - py) * (cy - py))
        state[d2 < i2] = 2
        state[(d2 < outer * outer) & (state == 0)] = 1
    return state
