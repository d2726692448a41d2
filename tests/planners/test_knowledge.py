"""What each planner knows: no planner but APF reads the true world while it decides (docs/knowledge.md).

The world handed to :func:`fahp.sim.loop.run` here raises on any look at its obstacles made while a
planner's code (a frame of ``fahp/planners``) is between the question and the loop, the way a real
robot cannot look at the world: the loop's own sensing and judging pass, a planner's questions fail.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

from fahp.experiments import factory, generate
from fahp.planners import registry
from fahp.planners.subgoal import Planner
from fahp.sim import loop
from fahp.sim.shapes import World

PLANNERS_DIR = Path(registry.__file__).resolve().parent
LOOP_FILE = Path(loop.__file__).resolve()

#: What anyone may read of a world: its extent, start, goal and robot.
_PUBLIC = {"name", "bounds", "start", "goal", "robot", "route", "description"}


class TruthRead(AssertionError):
    """A planner looked at the true world."""


def _planner_frame() -> str | None:
    """The first fahp/planners frame between here and the simulation loop, or None."""
    f = sys._getframe(2)
    while f is not None:
        path = Path(f.f_code.co_filename).resolve()
        if path == LOOP_FILE:
            return None
        if path.parent == PLANNERS_DIR:
            return f"{path.name}:{f.f_lineno} ({f.f_code.co_name})"
        f = f.f_back
    return None


class Guarded(World):
    """A world whose obstacles no planner code may look at."""

    def __getattribute__(self, name):
        if not name.startswith("__") and name not in _PUBLIC:
            who = _planner_frame()
            if who is not None:
                raise TruthRead(f"{who} read World.{name}")
        return object.__getattribute__(self, name)

    __hash__ = World.__hash__


def guarded(world: World) -> Guarded:
    return Guarded(**{f.name: getattr(world, f.name) for f in dataclasses.fields(World)})


@pytest.fixture(scope="module")
def worlds():
    mixed = [w for w in generate.default_worlds(8) if any(ob.kind not in {"wall", "station", "rack", "pillar"}
                                                          for ob in w.obstacles)][:2]
    return [factory.load_factory()] + mixed


@pytest.mark.parametrize("name", list(registry.PLANNERS))
def test_no_planner_but_the_full_map_one_reads_the_truth(name, worlds):
    planner = registry.build(name)
    for w in worlds:
        g = guarded(w)
        if planner.knows == "full map":
            with pytest.raises(TruthRead):
                loop.run(g, planner, max_steps=5)
        else:
            r = loop.run(g, planner, max_steps=40)
            assert r.path.shape[1] == 3


def test_apf_and_the_orca_reference_are_the_declared_full_map_planners():
    """APF as the paper gives it, and the ORCA robot, the reference told the people's true states."""
    knows = {name: registry.build(name).knows for name in registry.PLANNERS}
    assert {n for n, k in knows.items() if k == "full map"} == {"apf", "orca"}
    assert set(knows.values()) <= set(loop.KNOWLEDGE)


def test_the_oracle_rule_is_caught_reading_the_truth(worlds):
    """A positive control: the comparison option that asks the world is seen doing so."""
    with pytest.raises(TruthRead, match="subgoal.py"):
        loop.run(guarded(worlds[0]), Planner(feasibility="oracle"), max_steps=3)


def test_a_planner_is_told_the_map_only_at_its_level(worlds):
    seen = {}

    class Spy:
        name, max_steps, senses, dt, goal_tolerance, sm_max = "spy", 1, True, None, 0.0, 1.0

        def __init__(self, knows):
            self.knows = knows

        def start(self, task):
            seen[self.knows] = task
            return self

        def decide(self, percept):
            return loop.Stop("blocked")

    w = worlds[0]
    for level in loop.KNOWLEDGE:
        loop.run(w, Spy(level))
    assert seen["scan"].known_map is None and seen["scan"].oracle is None
    assert seen["scan + memory"].known_map is None and seen["scan + memory"].oracle is None
    assert seen["known map"].oracle is None
    kinds = {ob.kind for ob in seen["known map"].known_map.obstacles}
    assert kinds <= {"wall", "station", "rack", "pillar"}
    assert seen["full map"].oracle is not None
    with pytest.raises(ValueError, match="knows 'everything'"):
        loop.run(w, Spy("everything"))


def test_the_known_map_drops_people_and_boxes(worlds):
    for w in worlds:
        m = loop.known_map(w)
        unknown = [ob for ob in w.obstacles if ob.kind not in {"wall", "station", "rack", "pillar"}]
        assert len(m.obstacles) == len(w.obstacles) - len(unknown)
        assert (m.bounds, m.start, m.goal) == (w.bounds, w.start, w.goal)
        assert np.all([ob in w.obstacles for ob in m.obstacles])
