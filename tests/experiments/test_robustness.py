"""Tests for fahp.experiments.robustness: the study's tasks, their order, its summary and the Wilson interval."""

import numpy as np
import pandas as pd
import pytest

from fahp.experiments import robustness
from fahp.sim.io import world_from_dict

SMALL = world_from_dict({"name": "small", "description": "kind=test", "bounds": [0, 0, 12, 20],
                         "obstacles": [{"rect": [5, 9, 2, 2]}],
                         "start": [6, 18, -1.5708], "goal": [6, 2]})


def test_seeds_per_planner_and_level():
    assert robustness.seeds_of("FAHP_safe", "typical") == (0, 1)
    assert robustness.seeds_of("DWA", "harsh") == (0, 1)
    assert robustness.seeds_of("DWA", "none") == (0,)  # no seed changes a noiseless run
    assert robustness.seeds_of("FAHP_safe", "typical", seeds=(7,)) == (7,)


def test_the_study_has_its_declared_size():
    worlds = robustness.study_worlds()
    assert len(worlds) == 60 + robustness.BENCHMARK_WORLDS
    runs = sum(len(robustness.seeds_of(p, level)) for level in robustness.LEVELS for p in robustness.PLANNERS)
    assert runs * len(worlds) == 11000
    tasks = robustness.study_tasks(list(enumerate(worlds)))
    assert len(tasks) == 11000 and tasks[0][:3] == ("none", 0, 0) and tasks[-1][:3] == ("harsh", 1, 199)
    skip = {(level, seed, i, p) for level, seed, i, _, p in tasks[:100]}
    assert robustness.study_tasks(list(enumerate(worlds)), skip=skip) == tasks[100:]
    # FAHP_safe's claim at typical noise rests on 400 runs in 200 worlds
    assert len(robustness.seeds_of("FAHP_safe", "typical")) * len(worlds) == 400


def test_the_committed_study_holds_fahp_safes_claims():
    """robustness.csv: at each noisy level FAHP_safe collides in at most a tenth as many of its 400 runs as
    FAHP_dist on the same worlds and seeds, and its median closest approach at typical is at least
    r + MARGIN; every blocked or stalled run of a planner with a recovery came after one."""
    from fahp import model
    from fahp.sim.robot import Robot

    runs = pd.read_csv(robustness.CSV)
    for level in ("typical", "harsh"):
        safe = runs[(runs.planner == "FAHP_safe") & (runs.level == level)]
        dist = runs[(runs.planner == "FAHP_dist") & (runs.level == level)]
        assert len(safe) == len(dist) == 400 and set(safe.world_index) == set(dist.world_index)
        assert 10 * safe.collision.sum() <= dist.collision.sum()
    typical = runs[(runs.planner == "FAHP_safe") & (runs.level == "typical")]
    assert typical.min_clearance_m.median() >= Robot().radius + model.MARGIN
    recovering = runs[runs.planner.isin(["FAHP_safe", "FAHP+route", "AHP+route", "DWA+route", "DWA_safe"])]
    gave_up = recovering[recovering.status.isin(["blocked", "stalled"])]
    assert len(gave_up) and (gave_up.recoveries > 0).all()


def test_noise_seeds_are_distinct_per_world_and_seed():
    seeds = {robustness.noise_seed(i, s) for i in range(200) for s in range(5)}
    assert len(seeds) == 1000


@pytest.fixture(scope="module")
def tiny():
    return robustness.run_robustness([SMALL, SMALL], planners=["FAHP_safe", "APF"], seeds=(0, 1), processes=1)


def test_rows_come_in_task_order_and_columns(tiny):
    assert list(tiny.columns) == robustness.COLUMNS
    # none: seed 0 only; typical and harsh: seeds 0 and 1; two worlds; two planners
    assert len(tiny) == (1 + 2 + 2) * 2 * 2
    assert list(tiny.level.unique()) == ["none", "typical", "harsh"]
    assert list(tiny.planner[:4]) == ["FAHP_safe", "APF", "FAHP_safe", "APF"]
    assert list(tiny.world_index[:4]) == [0, 0, 1, 1]
    shuffled = tiny.sample(frac=1.0, random_state=3)
    pd.testing.assert_frame_equal(robustness.in_task_order(shuffled), tiny)


def test_the_same_world_twice_gives_different_noise_but_the_same_noiseless_run(tiny):
    none = tiny[tiny.level == "none"]
    assert none.iloc[0].distance_m == none.iloc[2].distance_m  # world 0 and 1 are the same, no noise
    typ = tiny[(tiny.level == "typical") & (tiny.planner == "FAHP_safe")]
    assert typ.distance_m.nunique() > 1  # distinct noise seeds per world and seed


def test_workers_and_skip_change_nothing(tiny):
    two = robustness.run_robustness([SMALL, SMALL], planners=["FAHP_safe", "APF"], seeds=(0, 1), processes=2)
    pd.testing.assert_frame_equal(two, tiny)
    done = set(zip(tiny.level, tiny.seed, tiny.world_index, tiny.planner))
    rest = robustness.run_robustness([SMALL, SMALL], planners=["FAHP_safe", "APF"], seeds=(0, 1, 2), processes=1,
                                     skip=done)
    assert set(rest.seed) == {2} and len(rest) == 2 * 2 * 2  # typical and harsh, two worlds, two planners


def test_unknown_planner_is_refused():
    with pytest.raises(ValueError, match="unknown planner"):
        robustness.run_robustness([SMALL], planners=["FAHP"])


def test_summary_by_hand():
    df = pd.DataFrame({"level": ["typical"] * 4, "planner": ["P"] * 4, "knows": ["scan"] * 4, "world_index": [0, 0, 1, 1],
                       "status": ["reached", "reached", "collision", "reached"],
                       "reached": [True, True, False, True], "collision": [False, False, True, False],
                       "min_clearance_m": [0.3, 0.4, 0.5, 0.6], "gap_0.1_m": [0.0, 0.1, 0.2, 0.3],
                       "gap_0.5_m": [0.5, 0.5, 0.5, 0.5]})
    (row,) = robustness.summary(df).to_dict("records")
    assert row["runs"] == 4 and row["collisions"] == 1 and row["success [%]"] == 75.0
    assert row["collision rate [%]"] == 25.0
    assert row["worlds"] == 2 and row["missed"] == 0
    # By world: two worlds, collision shares 0 and 1/2 -> resamples give 0, 1/4 or 1/2.
    assert (row["collision CI low [%]"], row["collision CI high [%]"]) == (0.0, 50.0)
    assert (row["success CI low [%]"], row["success CI high [%]"]) == (50.0, 100.0)
    assert row["min clearance median [m]"] == pytest.approx(0.45)
    assert row["gap < 0.1 m [%]"] == pytest.approx(15.0)


def test_wilson_known_values():
    assert robustness.wilson(0, 1000) == pytest.approx((0.0, 0.00383), abs=1e-5)
    lo, hi = robustness.wilson(50, 100)
    assert lo == pytest.approx(0.4038, abs=1e-4) and hi == pytest.approx(0.5962, abs=1e-4)
    assert all(np.isnan(robustness.wilson(0, 0)))


def test_wilson_is_exact_at_the_ends():
    for n in (1, 7, 600, 1000):
        lo, hi = robustness.wilson(0, n)
        assert lo == 0.0 and 0 < hi < 1
        lo, hi = robustness.wilson(n, n)
        assert hi == 1.0 and 0 < lo < 1


def test_summary_intervals_are_by_world():
    """Five seeds of 100 worlds with no collision: the interval is Wilson's of 0 in 100 worlds (0-3.7 %),
    not of 0 in 500 runs (0-0.76 %)."""
    n = 500
    df = pd.DataFrame({"level": ["harsh"] * n, "planner": ["P"] * n, "knows": ["scan"] * n,
                       "world_index": np.repeat(np.arange(100), 5), "status": ["reached"] * n,
                       "reached": [True] * n, "collision": [False] * n, "min_clearance_m": [0.4] * n,
                       "gap_0.1_m": [0.0] * n, "gap_0.5_m": [0.0] * n})
    (row,) = robustness.summary(df).to_dict("records")
    assert row["collision CI low [%]"] == pytest.approx(0.0, abs=1e-9)
    assert row["collision CI high [%]"] == pytest.approx(100 * robustness.wilson(0, 100)[1], rel=1e-6)
    assert row["collision CI high [%]"] == pytest.approx(3.70, abs=0.01)
