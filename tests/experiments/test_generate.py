"""Tests of fahp.experiments.generate: seeded factory-like worlds."""

from __future__ import annotations

import collections
import math

import numpy as np
import pytest

import fahp.experiments.generate as gen
from fahp.experiments.generate import (
    KIND_CYCLE,
    KINDS,
    default_worlds,
    generate_world,
    world_kind,
)
from fahp.planners.shortest import ShortestPath, shortest_path
from fahp.sim.clearance import clearance, segment_clearance
from fahp.sim.io import world_from_dict, world_to_dict
from fahp.sim.judge import check_path
from fahp.sim.shapes import Circle, Rect, World


@pytest.fixture(scope="module")
def worlds():
    return default_worlds()


@pytest.fixture(scope="module")
def paths(worlds):
    return [shortest_path(w) for w in worlds]


def walls(world):
    return [ob for ob in world.obstacles if ob.kind == "wall"]


def only(world, obstacles):
    """The same hall with only some of its obstacles."""
    return World("part", world.bounds, tuple(obstacles), world.start, world.goal, world.robot)


# ---------------------------------------------------------------------------
# Reproducibility
# ---------------------------------------------------------------------------


def test_same_seed_same_world():
    for seed in (0, 1, 17, 123):
        assert world_to_dict(generate_world(seed)) == world_to_dict(generate_world(seed))


def test_different_seeds_differ():
    dicts = [world_to_dict(generate_world(s)) for s in range(10)]
    for i in range(10):
        for j in range(i + 1, 10):
            assert dicts[i]["obstacles"] != dicts[j]["obstacles"]


def test_default_worlds_are_the_seeded_worlds():
    ws = default_worlds(n=5, base_seed=7, dense=0)
    assert [world_to_dict(w) for w in ws] == [world_to_dict(generate_world(s)) for s in range(7, 12)]


def test_default_worlds_add_the_dense_worlds_after_the_cycled_ones():
    ws = default_worlds(n=5, base_seed=7)  # dense defaults to n // 5 = 1
    assert [w.name for w in ws] == [generate_world(s).name for s in range(7, 12)] + ["gen-0012-dense"]
    assert world_to_dict(ws[-1]) == world_to_dict(generate_world(12, kind="dense"))
    assert [w.name for w in default_worlds(n=3, dense=2)] == [
        "gen-0000-aisles", "gen-0001-u_trap", "gen-0002-aisles", "gen-0003-dense", "gen-0004-dense"]


def test_name_and_description():
    w = generate_world(16)
    assert w.name == "gen-0016-u_trap"
    assert w.description == "kind=u_trap seed=16"
    assert world_kind(w) == "u_trap"


def test_named_regenerates_a_world_from_its_name():
    assert gen.named("gen-0003-narrow") == generate_world(3)
    assert gen.named("gen-0010-dense") == generate_world(10, kind="dense")
    assert gen.named("gen-0010-dense") != generate_world(10)
    assert gen.named(generate_world(7).name) == generate_world(7)


@pytest.mark.parametrize("name", ["gen-12-plaza", "factory", "gen-0003", "gen--1-aisles", "gen-x1-aisles",
                                  "gen-0003-narrow-x", "gen-3-narrow", "gen-00003-narrow", "gen-\u0663\u0663\u0663\u0663-narrow",
                                  "gen-\u00b2\u00b2\u00b2\u00b2-narrow", "GEN-0003-narrow", "gen-0003-NARROW", "", None, 3])
def test_named_refuses_other_names(name):
    with pytest.raises(ValueError, match="generated world"):
        gen.named(name)


def test_explicit_kind():
    for kind in KINDS:
        w = generate_world(5, kind=kind)
        assert world_kind(w) == kind
        assert w.name == f"gen-0005-{kind}"


def test_other_size():
    w = generate_world(3, size=(40, 60))
    assert w.bounds == (0.0, 0.0, 40.0, 60.0)
    assert shortest_path(w).status == "ok"


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"seed": True}, "seed"),
        ({"seed": 0, "kind": "maze"}, "unknown kind"),
        ({"seed": 0, "size": (10, 40)}, "size"),
        ({"seed": 0, "size": (30, math.nan)}, "size"),
    ],
)
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        generate_world(**kwargs)


def test_bad_n():
    with pytest.raises(ValueError, match="n must be"):
        default_worlds(n=-1)
    with pytest.raises(ValueError, match="dense must be"):
        default_worlds(n=5, dense=1.5)


def test_unreachable_draw_is_redrawn_deterministically(monkeypatch):
    """A draw whose goal cannot be reached is rejected and redrawn from the same generator."""
    real = gen.shortest_path
    calls = []

    def first_fails(world, radius=None):
        calls.append(world_to_dict(world))
        if len(calls) == 1:
            return ShortestPath(math.inf, np.empty((0, 2)), "unreachable")
        return real(world, radius)

    monkeypatch.setattr(gen, "shortest_path", first_fails)
    w = generate_world(4)
    assert len(calls) == 2 and calls[0] != calls[1]
    assert world_to_dict(w) == calls[1]
    calls.clear()
    assert world_to_dict(generate_world(4)) == world_to_dict(w)  # deterministic, retries included
    monkeypatch.setattr(gen, "shortest_path", real)
    assert world_to_dict(generate_world(4)) == calls[0]  # without the failure: the first draw


# ---------------------------------------------------------------------------
# The default set
# ---------------------------------------------------------------------------


def test_default_set_size_and_names(worlds):
    assert len(worlds) == 240
    assert len({w.name for w in worlds}) == 240
    assert [w.name for w in worlds[200:]] == [f"gen-{s:04d}-dense" for s in range(200, 240)]


def test_kinds_in_the_stated_proportions(worlds):
    counts = collections.Counter(world_kind(w) for w in worlds)
    assert counts == {"aisles": 80, "u_trap": 40, "narrow": 40, "long_wall": 40, "dense": 40}
    assert [world_kind(w) for w in worlds[:10]] == list(KIND_CYCLE) * 2


def test_every_world_is_valid_and_round_trips(worlds):
    for w in worlds:
        assert world_from_dict(world_to_dict(w)) == w
        assert w.bounds == (0.0, 0.0, 30.0, 40.0)
        assert (w.robot.radius, w.robot.sensor_range) == (0.3, 2.0)
        assert w.start[2] == pytest.approx(-math.pi / 2)
        assert w.start[1] > 35 and w.goal[1] < 5  # start at the top end, goal at the bottom end


def test_start_and_goal_clearance(worlds):
    for w in worlds:
        ends = np.array([w.start[:2], w.goal])
        assert np.all(clearance(w, ends) >= w.robot.radius + 0.2)


def test_every_goal_is_reachable(worlds, paths):
    for w, res in zip(worlds, paths):
        assert res.status == "ok", w.name
        check_path(w, res.path, w.robot.radius)
        assert res.length >= math.dist(w.start[:2], w.goal) - 1e-9


def test_obstacle_sizes(worlds):
    for w in worlds:
        kinds = collections.Counter(ob.kind for ob in w.obstacles)
        if world_kind(w) == "dense":
            assert set(kinds) <= {"pillar", "person", "box"} and kinds["pillar"] >= 20
        else:
            assert set(kinds) <= {"station", "person", "box", "wall"}
            assert kinds["station"] >= 2
        assert 1 <= kinds["person"] and 1 <= kinds["box"]
        for ob in w.obstacles:
            if ob.kind == "person":
                assert isinstance(ob, Circle) and 0.25 <= ob.radius <= 0.3
            elif ob.kind == "box":
                if isinstance(ob, Circle):
                    assert 0.25 <= ob.radius <= 0.5
                else:
                    assert 0.5 <= ob.width <= 1.0 and 0.5 <= ob.height <= 1.0


def test_aisles_have_no_walls(worlds):
    for w in worlds:
        if world_kind(w) == "aisles":
            assert not walls(w)


def test_u_trap_blocks_the_straight_line_and_opens_to_the_start(worlds):
    for w in (w for w in worlds if world_kind(w) == "u_trap"):
        cup = walls(w)
        assert len(cup) == 3 and all(isinstance(ob, Rect) for ob in cup)
        bottom = min(cup, key=lambda ob: ob.y)
        sides = [ob for ob in cup if ob is not bottom]
        assert bottom.width > bottom.height  # the bar facing the goal
        assert all(s.height > s.width and s.y == bottom.y for s in sides)
        left, right = sorted(sides, key=lambda ob: ob.x)
        assert left.x == bottom.x
        assert right.x + right.width == pytest.approx(bottom.x + bottom.width, abs=0.02)
        top = max(s.y + s.height for s in sides)
        assert w.goal[1] < bottom.y < top < w.start[1]  # opening towards the start
        # The straight line from the start to the goal runs into the cup.
        cup_only = only(w, cup)
        assert segment_clearance(cup_only, w.start[:2], w.goal) < w.robot.radius


def test_narrow_passage_is_the_only_way(worlds):
    for w in (w for w in worlds if world_kind(w) == "narrow"):
        parts = sorted(walls(w), key=lambda ob: ob.x)
        assert len(parts) == 2
        left, right = parts
        assert left.x == 0.0 and right.x + right.width == pytest.approx(30.0)  # touches both side walls
        assert left.y == right.y
        gap = right.x - (left.x + left.width)
        assert 0.8 - 0.01 <= gap <= 1.2 + 0.01
        # A robot a little wider than the passage cannot get through.
        assert shortest_path(only(w, parts), radius=gap / 2 + 0.01).status == "unreachable"


def test_long_wall_right_in_front_of_the_goal(worlds):
    for w in (w for w in worlds if world_kind(w) == "long_wall"):
        (wall,) = walls(w)
        assert 15.0 - 0.01 <= wall.width <= 22.5 + 0.01
        assert 1.0 - 0.01 <= wall.y - w.goal[1] <= 1.5 + 0.01
        assert wall.x < w.goal[0] < wall.x + wall.width
        assert segment_clearance(only(w, [wall]), w.start[:2], w.goal) == 0.0  # the wall is in the way


def test_hard_cases_make_a_detour(worlds, paths):
    """The straight line is blocked in the hard cases, so the limit is longer than it."""
    for w, res in zip(worlds, paths):
        if world_kind(w) in ("u_trap", "long_wall"):
            assert res.length > math.dist(w.start[:2], w.goal) + 0.01, w.name


# ---------------------------------------------------------------------------
# The dense field
# ---------------------------------------------------------------------------


def dense_worlds(worlds):
    return [w for w in worlds if world_kind(w) == "dense"]


def test_dense_same_seed_same_world():
    assert world_to_dict(generate_world(7, kind="dense")) == world_to_dict(generate_world(7, kind="dense"))
    assert world_to_dict(generate_world(7, kind="dense")) != world_to_dict(generate_world(8, kind="dense"))


def test_dense_gaps_within_bounds(worlds):
    lo, hi = (f * 2 * 0.3 for f in gen.DENSE_GAP)  # 0.66 .. 1.2 m for the 0.3 m robot
    assert (lo, hi) == pytest.approx((0.66, 1.2))
    for w in dense_worlds(worlds):
        pillars = [ob for ob in w.obstacles if ob.kind == "pillar"]
        assert all(isinstance(p, Circle) for p in pillars)
        (rho,) = {p.radius for p in pillars}
        assert gen.DENSE_PILLAR_RADIUS[0] - 0.005 <= rho <= gen.DENSE_PILLAR_RADIUS[1] + 0.005
        rows = sorted({p.y for p in pillars}, reverse=True)
        row_gaps = -np.diff(rows) - 2 * rho
        assert np.all((row_gaps >= lo) & (row_gaps <= hi)), w.name
        for y in rows:  # each row spans the hall: wall, pillar, gap, ..., pillar, wall
            xs = np.sort([p.x for p in pillars if p.y == y])
            edges = np.concatenate([[0.0], np.repeat(xs, 2) + np.tile([-rho, rho], xs.size), [30.0]])
            gaps = edges[1::2] - edges[::2]
            assert gaps.size >= 10 and np.all((gaps >= lo - 1e-9) & (gaps <= hi + 1e-9)), w.name
        centres = np.array([(p.x, p.y) for p in pillars])
        d = np.hypot(*(centres[:, None] - centres[None]).transpose(2, 0, 1)) + np.eye(len(pillars)) * 99
        assert d.min() - 2 * rho >= lo - 1e-9  # no narrower gap anywhere, diagonals included
        # Start and goal lie on opposite sides of the field, so the robot has to cross it.
        assert w.goal[1] < rows[-1] - rho and rows[0] + rho < w.start[1]
        # The people and boxes keep out of the field.
        others = [ob for ob in w.obstacles if ob.kind != "pillar"]
        assert all(min(abs(gen._box_of(ob)[1] - r) for r in rows) > 0 for ob in others)


def test_dense_field_has_a_path_for_the_robot_but_not_for_a_wider_one(worlds, paths):
    """The field is crossable by the robot (radius 0.3) but not by a robot wider than every gap."""
    for w, res in list(zip(worlds, paths))[200:203]:
        assert world_kind(w) == "dense" and res.status == "ok"
        check_path(w, res.path, w.robot.radius)
        pillars = only(w, [ob for ob in w.obstacles if ob.kind == "pillar"])
        assert shortest_path(pillars, radius=1.2 / 2 + 0.01).status == "unreachable"


def test_default_worlds_in_worker_processes_are_the_serial_ones_and_their_paths_remembered():
    from fahp.planners import shortest

    serial = default_worlds(n=6, base_seed=40, dense=2)
    for w in serial:
        shortest._MEMO.pop((w, w.robot.radius), None)
    parallel = default_worlds(n=6, base_seed=40, dense=2, processes=2)
    assert parallel == serial and [w.name for w in parallel] == [w.name for w in serial]
    remembered = [shortest._MEMO.get((w, w.robot.radius)) for w in parallel]
    assert all(sp is not None for sp in remembered)  # no path is computed again in this process
    assert all(shortest.shortest_path(w) is sp for w, sp in zip(parallel, remembered))
    for w, sp in zip(parallel, remembered):  # the workers' paths are this process's, bit for bit
        shortest._MEMO.pop((w, w.robot.radius))
        here = shortest.shortest_path(w)
        assert here.length == sp.length and np.array_equal(here.path, sp.path) and here.status == sp.status
    with pytest.raises(ValueError, match="processes"):
        default_worlds(n=2, processes=0)
