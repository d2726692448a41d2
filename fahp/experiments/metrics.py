"""Path metrics, defined precisely because the paper defines none (Section 6, Table 8).

``distance`` [m] of the travelled polyline; ``safety_score`` [-], 100 times the
mean safety margin (rebuilt Eq. 17) of the chosen sub-goals over its plateau;
``steep_turns``, heading changes above :data:`fahp.model.STEEP_TURN_DEG` between
pieces of the path one sensing range long (the one count: every table, notebook,
figure and the CLI call :func:`steep_turns` with the robot's range); ``min_clearance`` [m], the smallest
distance from the centre line to any obstacle or wall; ``mean_clearance`` [m]
and ``near_fraction`` [-] (the share of the path within
:data:`NEAR_OBSTACLE_M` of an obstacle), which see the whole path, not only
the sub-goals; ``decisions``. :func:`path_metrics` computes them all;
:func:`result_dict` writes the CLI's JSON. The definitions: docs/metrics.md.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .. import validate
from ..angles import wrap_angle
from ..model import STEEP_TURN_DEG
from ..sim.clearance import clearance, segments_clearance
from ..sim.shapes import World

__all__ = ["result_dict", "dumps_result", "save_result", "STEEP_TURN_DEG", "Metrics", "path_length", "heading_changes", "resample", "steep_turns",
           "safety_score", "min_clearance", "path_metrics", "NEAR_OBSTACLE_M", "CLEARANCE_STEP",
           "clearance_profile", "mean_clearance", "near_fraction"]

#: [m] a stretch of path whose centre line is closer than this to an obstacle
#: or wall counts as "near" in :func:`near_fraction`.
NEAR_OBSTACLE_M = 0.5

#: [m] arc-length step at which :func:`clearance_profile` samples the path.
CLEARANCE_STEP = 0.05


class Metrics(NamedTuple):
    """The Table 8 columns plus what the paper leaves out."""

    distance: float
    safety_score: float
    steep_turns: int
    min_clearance: float
    decisions: int
    mean_clearance: float
    near_fraction: float


def _xy(path) -> np.ndarray:
    p = validate.array(path, "path")
    if p.ndim != 2 or p.shape[1] < 2:
        raise ValueError(f"path must have shape (N, 2) or (N, 3), got {p.shape}")
    return p[:, :2]


def path_length(path) -> float:
    """Total length [m] of the polyline through ``path[:, :2]``."""
    xy = _xy(path)
    return float(np.hypot(*np.diff(xy, axis=0).T).sum())


def heading_changes(path, min_step: float = 1e-9) -> np.ndarray:
    """Absolute heading change [rad] at every interior vertex of the polyline.

    Segments shorter than ``min_step`` [m] (repeated samples of a dense
    trajectory) are dropped first, since they have no direction.
    """
    xy = _xy(path)
    seg = np.diff(xy, axis=0)
    seg = seg[np.hypot(*seg.T) > min_step]
    if seg.shape[0] < 2:
        return np.zeros(0)
    heading = np.arctan2(seg[:, 1], seg[:, 0])
    return np.abs(wrap_angle(np.diff(heading)))


def resample(path, spacing: float) -> np.ndarray:
    """Points every ``spacing`` [m] of arc length along the polyline (start and end kept).

    Dense trajectories (APF steps, unicycle samples) and 2 m sub-goal paths
    are only comparable in steep turns when their heading changes are taken
    over the same distance; a sub-goal path with 2 m steps resampled every
    2 m is unchanged.
    """
    validate.positive(spacing, "spacing")
    xy = _xy(path)
    s = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))))
    if s[-1] == 0:
        return xy[:1].copy()
    # Round-off guard: a vertex at 2.0000000001 m must count as the 2 m point.
    q = np.arange(0.0, s[-1] + 1e-9 * max(1.0, s[-1]), spacing)
    if s[-1] - q[-1] > 1e-9:
        q = np.append(q, s[-1])
    return np.column_stack((np.interp(q, s, xy[:, 0]), np.interp(q, s, xy[:, 1])))


def steep_turns(path, threshold_deg: float = STEEP_TURN_DEG, *, spacing: float) -> int:
    """Number of steep turns along the path: heading changes above ``threshold_deg`` [deg] between
    consecutive pieces ``spacing`` [m] long.

    The path is first resampled every ``spacing`` of arc length (:func:`resample`), so a
    dense trajectory and a polyline of long moves are counted over equal distances. The
    tables use the robot's sensing range (:func:`path_metrics`, :data:`fahp.model.STEEP_TURN_DEG`).
    """
    if not 0 <= validate.finite(threshold_deg, "threshold_deg") < 180:
        raise ValueError(f"threshold_deg must be in [0, 180), got {threshold_deg}")
    return int(np.count_nonzero(heading_changes(resample(path, spacing)) > np.deg2rad(threshold_deg)))


def safety_score(subgoal_safety, sm_max: float) -> float:
    """``100 * mean(SM / SM_max)`` of the chosen sub-goals; NaN if there were none."""
    s = np.asarray(subgoal_safety, dtype=float)
    if s.size == 0:
        return float("nan")
    return float(100.0 * np.mean(s / sm_max))


def min_clearance(world: World, path) -> float:
    """Smallest exact distance [m] from the path's polyline to any obstacle or wall."""
    xy = _xy(path)
    if xy.shape[0] == 1:
        return float(segments_clearance(world, xy, xy)[0])
    return float(segments_clearance(world, xy[:-1], xy[1:]).min())


def clearance_profile(world: World, path, step: float = CLEARANCE_STEP) -> tuple[np.ndarray, np.ndarray]:
    """Clearance of the path's centre line sampled along its arc length.

    The polyline is sampled at every vertex and, within each segment, at
    ``ceil(length / step)`` equal steps (so no gap exceeds ``step``); at each
    sample the exact distance to the nearest obstacle surface or wall is taken
    (:func:`fahp.sim.clearance.clearance`, negative inside an obstacle).

    Parameters
    ----------
    world : World
    path : array_like, shape (N, 2) or (N, 3)
    step : float
        [m] largest arc-length gap between samples.

    Returns
    -------
    s : ndarray, shape (M,)
        Arc length [m] of each sample, from 0 to the path length.
    c : ndarray, shape (M,)
        Clearance [m] at each sample.
    """
    validate.positive(step, "step")
    xy = _xy(path)
    seg = np.hypot(*np.diff(xy, axis=0).T)
    n = np.maximum(1, np.ceil(seg / step).astype(int))  # samples after each segment's start
    k = np.repeat(np.arange(seg.size), n)
    t = (np.arange(k.size) - np.repeat(np.cumsum(n) - n, n) + 1) / n[k]
    pts = np.concatenate((xy[:1], xy[k] + t[:, None] * (xy[k + 1] - xy[k])))
    arc = np.concatenate(([0.0], np.concatenate(([0.0], np.cumsum(seg)[:-1]))[k] + t * seg[k]))
    return arc, clearance(world, pts)


def mean_clearance(world: World, path, step: float = CLEARANCE_STEP) -> float:
    """Length-weighted mean clearance [m] of the path's centre line.

    ``mean_clearance = (1 / L) * integral_0^L c(s) ds``, where ``c(s)`` is the
    distance from the point at arc length ``s`` to the nearest obstacle or
    wall and ``L`` the path length. The integral is taken by the trapezoidal
    rule over :func:`clearance_profile`'s samples (at most ``step`` apart);
    since ``c`` is 1-Lipschitz the error is at most ``step / 4`` (0.0125 m by
    default). A path of zero length gives the clearance of its point.
    """
    return _mean_of_profile(*clearance_profile(world, path, step))


def _mean_of_profile(s: np.ndarray, c: np.ndarray) -> float:
    if s[-1] == 0:
        return float(c[0])
    return float(np.trapezoid(c, s) / s[-1])


def near_fraction(world: World, path, near: float = NEAR_OBSTACLE_M, step: float = CLEARANCE_STEP) -> float:
    """Fraction [-] of the path length whose centre line is within ``near`` [m] of an obstacle.

    ``near_fraction = |{s in [0, L] : c(s) < near}| / L``, with ``c(s)`` as in
    :func:`mean_clearance`. Between two samples of :func:`clearance_profile`
    ``c`` is taken as linear, so a crossing of ``near`` is located to within
    a fraction of ``step``. A path of zero length gives 1 or 0 by its point.
    """
    validate.positive(near, "near")
    return _near_of_profile(*clearance_profile(world, path, step), near)


def _near_of_profile(s: np.ndarray, c: np.ndarray, near: float) -> float:
    if s[-1] == 0:
        return float(c[0] < near)
    ds, c0, c1 = np.diff(s), c[:-1], c[1:]
    # Share of each sample interval with c below `near`, c linear in between.
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip((near - c0) / (c1 - c0), 0.0, 1.0)
    share = np.where(c0 < near, np.where(c1 < near, 1.0, t), np.where(c1 < near, 1.0 - t, 0.0))
    return float(np.sum(share * ds) / s[-1])


def path_metrics(world: World, path, subgoal_safety, sm_max: float,
                 threshold_deg: float = STEEP_TURN_DEG) -> Metrics:
    """All metrics of one run (see the module docstring for the definitions); steep turns over
    pieces one sensing range of ``world.robot`` long."""
    profile = clearance_profile(world, path)  # sampled once for both clearance averages
    return Metrics(
        distance=path_length(path),
        safety_score=safety_score(subgoal_safety, sm_max),
        steep_turns=steep_turns(path, threshold_deg, spacing=world.robot.sensor_range),
        min_clearance=min_clearance(world, path),
        decisions=int(np.asarray(subgoal_safety).size),
        mean_clearance=_mean_of_profile(*profile),
        near_fraction=_near_of_profile(*profile, NEAR_OBSTACLE_M),
    )


def result_dict(world: World, result, threshold_deg: float = STEEP_TURN_DEG, **meta) -> dict:
    """A navigation result in the CLI's JSON format.

    Keys: ``status``, ``path`` (``[[x, y, theta], ...]``), ``distance``,
    ``safety_score`` (``None`` where undefined), ``steep_turns``,
    ``min_clearance``, ``decisions``, ``mean_clearance``, ``near_fraction``,
    ``near_obstacle_m``, then ``planner``, ``world`` and any
    ``meta`` given (e.g. the planner's settings). Floats are rounded to 1e-9
    so the file is stable across runs and platforms' last-bit noise.
    """
    m = path_metrics(world, result.path, result.subgoal_safety, result.sm_max, threshold_deg)
    r9 = lambda x: round(float(x), 9)
    score = None if np.isnan(m.safety_score) else r9(m.safety_score)
    return {
        "status": result.status,
        "path": [[r9(v) for v in row] for row in np.asarray(result.path)],
        "distance": r9(m.distance),
        "safety_score": score,
        "steep_turns": m.steep_turns,
        "steep_turn_threshold_deg": threshold_deg,
        "steep_turn_spacing_m": world.robot.sensor_range,
        "min_clearance": r9(m.min_clearance),
        "decisions": m.decisions,
        "mean_clearance": r9(m.mean_clearance),
        "near_fraction": r9(m.near_fraction),
        "near_obstacle_m": NEAR_OBSTACLE_M,
        "planner": result.planner,
        "world": world.name,
        **meta,
    }


def _no_nan(value):
    """``value`` with every NaN or infinite float replaced by None (JSON has no NaN)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _no_nan(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_no_nan(v) for v in value]
    return value


def dumps_result(out: dict) -> str:
    """Serialise a :func:`result_dict` as JSON with one path pose per line; NaN and infinity become null."""
    import json

    body = {k: _no_nan(v) for k, v in out.items() if k != "path"}
    lines = ",\n".join("  " + json.dumps(_no_nan(p), allow_nan=False) for p in out["path"])
    head = json.dumps(body, indent=1, allow_nan=False)[:-2]
    return f'{head},\n "path": [\n{lines}\n ]\n}}\n'


def save_result(world: World, result, path, **meta) -> dict:
    """Write a run as the CLI's result JSON (see :func:`result_dict`) and return the dict."""
    out = result_dict(world, result, **meta)
    with open(path, "w") as f:
        f.write(dumps_result(out))
    return out
