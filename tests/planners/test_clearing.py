"""Tests of a memory that forgets: PointMap.remove, clear_beams (raytrace clearing) and clear_around."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fahp.planners.memory import PointMap, beams_through_reference
from fahp.sim.robot import LRF
from tests.pointsets import brute_distance, wall_points

LRF2 = LRF(range=2.0)


def _same(a: PointMap, b: PointMap, rng) -> None:
    """Two maps that answer alike: the same points in the same order, the same exact answers; ``a``'s grid
    (of a map that forgot) may leave undecided what ``b``'s decides, never the other way round."""
    assert np.array_equal(a.points, b.points)
    assert np.all((a._state == b._state) | (a._state == 1))
    q = rng.uniform(-0.5, 6.5, (3000, 2))
    for required in (a.clearance, 0.2):
        assert np.array_equal(a.blocked(q, required), b.blocked(q, required))
    assert np.array_equal(a.distance(q, 0.8), b.distance(q, 0.8))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_points=st.integers(1, 300), share=st.floats(0.0, 1.0))
def test_a_map_that_forgot_is_the_map_of_what_it_kept(seed, n_points, share):
    rng = np.random.default_rng(seed)
    pts = np.concatenate([wall_points(3.0, 1.0, 5.0), rng.uniform(0, 6, (n_points, 2))])
    pm = PointMap((0, 0, 6, 6), 0.37)
    pm.add(pts)
    drop = rng.random(len(pm.points)) < share
    kept = pm.points[~drop].copy()
    assert pm.remove(drop) == int(drop.sum())
    fresh = PointMap((0, 0, 6, 6), 0.37)
    fresh.add(kept)
    _same(pm, fresh, rng)
    # A point seen again in a forgotten cell is kept again; one in a kept cell is not.
    pm.add(pts)
    fresh.add(pts)
    _same(pm, fresh, rng)


def test_remove_refuses_a_mask_of_the_wrong_size():
    pm = PointMap((0, 0, 6, 6), 0.35)
    pm.add([[1.0, 1.0], [2.0, 2.0]])
    with pytest.raises(ValueError, match="one flag per kept point"):
        pm.remove([True])
    assert pm.remove([False, False]) == 0 and len(pm.points) == 2


def _scan(reading: float) -> np.ndarray:
    r = np.full(LRF2.beams, LRF2.range)
    r[LRF2.beams // 2] = reading  # the beam straight ahead (0 rad)
    return r


@pytest.mark.parametrize("reading, cleared", [(1.5, True), (1.08, True), (1.06, False), (0.9, False),
                                              (2.0, False)])
def test_a_beam_clears_what_it_passed_through(reading, cleared):
    """A remembered point 1 m straight ahead; the beam ahead reads ``reading`` (tolerance 0.07 m): farther
    than 1.07 m it passed through the point's place; nearer, or no echo (2 m: nothing, or a dropout), not."""
    pm = PointMap((-3, -3, 3, 3), 0.37)
    pm.add([[1.0, 0.0], [-1.0, 0.0], [0.0, 2.5]])  # ahead; behind (out of view); beyond the range
    assert pm.clear_beams(np.zeros(3), _scan(reading), LRF2, 0.07) == int(cleared)
    left = {tuple(p) for p in pm.points.tolist()}
    assert ((1.0, 0.0) not in left) == cleared and {(-1.0, 0.0), (0.0, 2.5)} <= left


def test_a_shifted_copy_of_a_wall_is_cleared_and_the_wall_kept():
    """A wall at x = 1.5 seen once from a pose estimate 0.2 m off (a copy of its middle at x = 1.3), then from the truth:
    the copy lies in front of the true echoes and goes; the true wall stays."""
    pm = PointMap((-3, -3, 3, 3), 0.37)
    wall = wall_points(1.5, -1.0, 1.0, step=0.01)
    pm.add(wall_points(1.3, -0.5, 0.5, step=0.01))
    pm.add(wall)
    ang = np.arctan2(wall[:, 1], wall[:, 0])
    r = np.full(LRF2.beams, LRF2.range)
    idx = np.rint((ang - LRF2.relative_angles[0]) / LRF2.resolution).astype(int)
    r[idx] = np.hypot(wall[:, 0], wall[:, 1])
    # every beam between the hit beams reads the wall too
    full = np.arange(idx.min(), idx.max() + 1)
    r[full] = 1.5 / np.cos(LRF2.relative_angles[full])
    pm.clear_beams(np.zeros(3), r, LRF2, 0.07)
    assert brute_distance(pm.points, wall).max() < 1e-9  # only the true wall is left
    assert len(pm.points) == len({tuple(np.floor(p / 0.01)) for p in wall})


def test_clear_around_forgets_the_neighbourhood():
    pm = PointMap((-3, -3, 3, 3), 0.37)
    pm.add([[0.5, 0.0], [0.0, 0.9], [2.0, 2.0]])
    assert pm.clear_around((0.0, 0.0), 1.0) == 2
    assert pm.points.tolist() == [[2.0, 2.0]] and not pm.blocked([[0.5, 0.0]], 0.37)[0]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_points=st.integers(1, 400))
def test_the_compiled_clearing_flags_the_references_points(seed, n_points):
    """The kernel reads only the buckets within range and flags exactly the points the numpy reference
    flags, from any pose (headings all round, points on every side and beyond the range)."""
    from fahp.planners import _kernels

    rng = np.random.default_rng(seed)
    pm = PointMap((0, 0, 8, 8), 0.37)
    pm.add(rng.uniform(0, 8, (n_points, 2)))
    pose = np.array([*rng.uniform(1, 7, 2), rng.uniform(-4, 4)])
    ranges = np.where(rng.random(LRF2.beams) < 0.2, LRF2.range, rng.uniform(0.1, 2.0, LRF2.beams))
    args = (float(pose[0]), float(pose[1]), float(pose[2]), float(LRF2.relative_angles[0]), float(LRF2.resolution),
            LRF2.beams, LRF2.range, ranges, 0.07)
    want = beams_through_reference(*args, pm.points)
    drop = np.zeros(len(pm.points), dtype=bool)
    n = _kernels.beams_through(*args, pm._buf, pm._head, pm._next, *pm._bucket_origin, pm._bucket, drop)
    assert np.array_equal(drop, want) and n == int(want.sum())
    assert pm.clear_beams(pose, ranges, LRF2, 0.07) == n and len(pm.points) == len(want) - n


def test_clear_beams_refuses_a_scan_of_the_wrong_size():
    pm = PointMap((-3, -3, 3, 3), 0.37)
    pm.add([[1.0, 0.0]])
    with pytest.raises(ValueError, match="one reading per beam"):
        pm.clear_beams(np.zeros(3), np.ones(5), LRF2, 0.07)
