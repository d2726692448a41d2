"""What moves in the scans: clusters tracked from scan to scan, and the clearance of a move from where they
will be.

:class:`Tracks` cuts each scan's hit points into clusters (neighbouring beams' ends closer than
:data:`fahp.model.TRACK_GAP`), keeps those no wider than :data:`fahp.model.TRACK_WIDEST` (a person, not a wall), and associates each with the
nearest cluster of the scan before within what a person can walk in the time between them (greedy, nearest
first, each used once). A cluster's velocity is the displacement of its centroid over that time (0 for a new
one): a constant-velocity estimate. :func:`predicted_clearance` is the clearance of every candidate's move
(a turn in place at the top yaw rate, then the drive at top speed) from each tracked cluster's points moved
on at its velocity, over the move's time: for straight motions against straight motions the least distance
has a closed form. The predictive FAHP (``Planner(predict=True)``) refuses a move that comes within its
margin of where a person will be and takes that clearance as O3.
"""

from __future__ import annotations

import math

import numpy as np

from .. import model

__all__ = ["Tracks", "predicted_clearance", "move_clearance", "clusters"]


def clusters(hits: np.ndarray) -> list[np.ndarray]:
    """The scan's hit points (in beam order) cut where neighbouring ends are :data:`fahp.model.TRACK_GAP`
    apart or more; those no wider than :data:`fahp.model.TRACK_WIDEST`."""
    if len(hits) == 0:
        return []
    cut = np.flatnonzero(np.hypot(*np.diff(hits, axis=0).T) >= model.TRACK_GAP) + 1
    out = []
    for part in np.split(hits, cut):
        if np.hypot(*(part.max(axis=0) - part.min(axis=0))) <= model.TRACK_WIDEST:
            out.append(part)
    return out


class Tracks:
    """The clusters of the latest scan with a velocity estimate each."""

    def __init__(self):
        self.time: float | None = None
        self.points: list[np.ndarray] = []
        self.centres = np.zeros((0, 2))
        self.velocities = np.zeros((0, 2))

    def update(self, time: float | None, hits: np.ndarray) -> None:
        """The clusters of a scan taken at ``time`` [s] (None: no clock, every velocity 0)."""
        parts = clusters(np.asarray(hits, dtype=float).reshape(-1, 2))
        centres = np.array([p.mean(axis=0) for p in parts]).reshape(-1, 2)
        velocities = np.zeros_like(centres)
        if time is not None and self.time is not None and time > self.time and len(self.centres) and len(centres):
            dt = time - self.time
            dist = np.hypot(*(centres[:, None, :] - self.centres[None, :, :]).transpose(2, 0, 1))
            taken_new, taken_old = set(), set()
            for flat in np.argsort(dist, axis=None, kind="stable"):
                i, j = divmod(int(flat), dist.shape[1])
                if dist[i, j] > model.TRACK_FASTEST * dt:
                    break
                if i in taken_new or j in taken_old:
                    continue
                taken_new.add(i)
                taken_old.add(j)
                v = (centres[i] - self.centres[j]) / dt
                velocities[i] = v if math.hypot(*v) <= model.TRACK_FASTEST else 0.0
        self.time, self.points, self.centres, self.velocities = time, parts, centres, velocities

    def moving(self, slowest: float = 0.1):
        """The clusters moving faster than ``slowest`` [m/s]: (points, velocity) pairs."""
        return [(p, v) for p, v in zip(self.points, self.velocities) if math.hypot(*v) > slowest]


def predicted_clearance(pose, lrf, reach: float, limits, movers, limit: float) -> np.ndarray:
    """The least distance [m] between the robot's centre on each beam's move and the tracked points moved on at
    their velocities, over the move's time, at most ``limit``.

    The move turns in place to face the beam (``|angle| / omega_max``, the centre still), then drives
    ``reach`` along it at ``v_max``. A point ``p + v t`` against the centre ``x(t)``: in each phase the
    relative position is linear in time and its least norm is the clipped foot of a perpendicular.
    """
    c, s = lrf.directions(pose[2])
    return _clearance(pose, np.abs(lrf.relative_angles), np.column_stack((c, s)), np.full(lrf.beams, float(reach)),
                      limits, movers, limit)


def move_clearance(pose, end, limits, movers, limit: float) -> float:
    """:func:`predicted_clearance` of the one move from ``pose`` to ``end`` (a turn to face it, then the drive)."""
    d = np.asarray(end[:2], dtype=float) - np.asarray(pose[:2], dtype=float)
    length = float(np.hypot(*d))
    if length == 0.0:
        return float(_clearance(pose, np.zeros(1), np.array([[1.0, 0.0]]), np.zeros(1), limits, movers, limit)[0])
    turn = abs(math.remainder(math.atan2(d[1], d[0]) - float(pose[2]), 2 * math.pi))
    return float(_clearance(pose, np.array([turn]), (d / length)[None], np.array([length]), limits, movers, limit)[0])


def _clearance(pose, turns, directions, lengths, limits, movers, limit: float) -> np.ndarray:
    out = np.full(len(turns), float(limit))
    if not movers:
        return out
    x0 = np.asarray(pose[:2], dtype=float)
    turn = turns / limits.omega_max
    drive = lengths / limits.v_max
    pts = np.vstack([p for p, _ in movers])                        # (m, 2)
    vel = np.vstack([np.broadcast_to(v, p.shape) for p, v in movers])
    for t0, t1, moving in ((np.zeros(len(turns)), turn, False), (turn, turn + drive, True)):
        # relative position q(t) = p + v t - x(t) at the phase's start, and its rate
        start = pts[None, :, :] + vel[None, :, :] * t0[:, None, None] - x0[None, None, :]
        rate = np.broadcast_to(vel[None, :, :], start.shape).copy()
        if moving:
            rate -= (limits.v_max * directions)[:, None, :]
        span = (t1 - t0)[:, None]
        rr = (rate * rate).sum(axis=2)
        t = np.where(rr > 0, -(start * rate).sum(axis=2) / np.where(rr > 0, rr, 1.0), 0.0)
        t = np.clip(t, 0.0, span)
        d = np.hypot(*(start + rate * t[:, :, None]).transpose(2, 0, 1))
        out = np.minimum(out, d.min(axis=1))
    return out
