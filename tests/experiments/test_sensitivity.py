import numpy as np
import pandas as pd
import pytest

import fahp
from fahp import model
from fahp.decision.safety import SafetyMargin
from fahp.experiments import metrics, sensitivity
from fahp.experiments.factory import load_factory
from fahp.planners.subgoal import paper_runs
from fahp.present import report

PAPER5 = report.paper_table("table5")
#: Table 5's top three after its switch (d >= 0.8 in the paper), read from the paper's table.
SWITCH = PAPER5[(PAPER5.d == PAPER5.d.max()) & (PAPER5["rank"] <= 3)].sort_values("rank").alternative.tolist()


@pytest.fixture(scope="module")
def factory():
    return load_factory()


@pytest.fixture(scope="module")
def alternatives(factory):
    return sensitivity.model_alternatives(factory, SWITCH, costs=("epsilon", "exp"))


def _table(rows):
    return pd.DataFrame(rows, columns=["d", "rank", "alternative"])


def test_switch_is_the_straight_ahead_beam_and_its_neighbours():
    assert SWITCH == [251, 250, 252]


def test_switch_d_hand_made_tables():
    t = _table([(1.0, 1, 3), (1.0, 2, 2), (0.5, 2, 8), (0.5, 1, 7), (1.5, 1, 3), (1.5, 2, 2)])
    assert sensitivity.switch_d(t, [3, 2]) == 1.0  # rows out of order: sorted by d, then rank
    assert sensitivity.switch_d(t, [7]) == 0.5
    assert sensitivity.switch_d(t, [3]) == 1.0
    assert np.isnan(sensitivity.switch_d(t, [2, 3]))  # the order matters


@pytest.mark.parametrize("top, message", [([], "at least one alternative"), ([3, 2, 1], "ranks only 2")])
def test_switch_d_errors(top, message):
    with pytest.raises(ValueError, match=message):
        sensitivity.switch_d(_table([(1.0, 1, 3), (1.0, 2, 2)]), top)


TURN = {"rotation": "turn", "o1": "distance"}  # the reading of O2 and O1 before version 0.2.0


def test_the_turn_reading_switches_table5_at_d_1_4():
    # MF_1 keeps pure distance weights up to d = 1.3 (extent analysis, notebook 02) and gives rotation
    # weight from d = 1.4 = model.D on, where the top three switch under the turn reading of O2.
    t5 = sensitivity.rank_table(sensitivity.fahp_planners(fahp.RM_DIST, model.D_GRID, **TURN))
    assert sensitivity.switch_d(t5, SWITCH) == 1.4 == model.D
    top = t5[t5["rank"] == 1].set_index("d")["alternative"]
    assert (top[top.index <= 1.3] == 184).all()  # 184: the alternative the target bearing is fitted to


def test_the_model_reading_loses_table5s_switch():
    # Fitted to Table 8 (model.ROTATION, model.O1): rank 1 stays 184 where the weights are pure distance
    # (the forced rows), and the top three never become 251, 250, 252.
    t5 = sensitivity.rank_table(sensitivity.fahp_planners(fahp.RM_DIST, model.D_GRID))
    assert np.isnan(sensitivity.switch_d(t5, SWITCH))
    top = t5[t5["rank"] == 1].set_index("d")["alternative"]
    assert (top[top.index <= 1.3] == 184).all()


def test_the_turn_reading_switches_table6_one_step_earlier():
    # Symmetric judgements give MF_2 distance and rotation weights from d = 1.3 (0.005 each).
    t6 = sensitivity.rank_table(sensitivity.fahp_planners(fahp.RM_SAFETY, model.D_GRID, **TURN))
    assert sensitivity.switch_d(t6, SWITCH) == 1.3
    assert t6.query("d == 0.5 and rank == 1").alternative.item() == 49


def test_printed_dead_band_ties_every_alternative_of_the_three_gaps():
    # A dead band of r = 2 m (159 beams at 2 m) is wider than half of the widest gap (309 beams):
    # every alternative sits at SM_min, so pure safety weights pick beam 1.
    sm = SafetyMargin.printed(sensitivity.SENSOR_RANGE)
    t6 = sensitivity.rank_table(sensitivity.fahp_planners(fahp.RM_SAFETY, [0.5], safety=sm))
    assert t6.alternative.tolist() == [1, 2, 3, 4, 5]


def test_model_alternatives_rows_and_model_marked(alternatives, factory):
    a = alternatives
    assert list(a[["rotation", "cost"]].itertuples(index=False, name=None)) == [
        ("turn", "epsilon"), ("turn", "exp"), ("printed", "epsilon"), ("printed", "exp")]
    assert a["model"].tolist() == [False, False, True, False]
    # With the model's O1 (the excess) no reading of O2 and the cost switches to 251, 250, 252.
    assert a["switch_d"].isna().all()
    turn = sensitivity.model_alternatives(factory, SWITCH, rotations=("turn",), costs=("epsilon",), o1="distance")
    assert turn["switch_d"].item() == 1.4 and not turn["model"].item()


def test_model_alternatives_navigation_equals_paper_runs(alternatives, factory):
    a = alternatives.set_index(["rotation", "cost"])
    for rotation, cost in (("turn", "epsilon"), ("printed", "exp")):
        runs = paper_runs(factory, rotation=rotation, cost=cost)
        row = a.loc[(rotation, cost)]
        assert row["reached"] == sum(r.status == "reached" for _, r in runs.values())
        for name, (_, r) in runs.items():
            assert row[f"{name} status"] == r.status
            assert row[f"{name} distance_m"] == metrics.path_length(r.path)
    assert a.loc[("turn", "epsilon"), "reached"] == 3  # three of the model's paper runs reach (not FAHP_safety)


@pytest.mark.parametrize("kw, message", [({"rotations": ()}, "rotations must name"),
                                         ({"rotations": ("turn", "bearing")}, r"rotations: unknown \['bearing'\]"),
                                         ({"costs": ()}, "costs must name"),
                                         ({"costs": ("log",)}, r"costs: unknown \['log'\]")])
def test_model_alternatives_errors(factory, kw, message):
    with pytest.raises(ValueError, match=message):
        sensitivity.model_alternatives(factory, SWITCH, **kw)
