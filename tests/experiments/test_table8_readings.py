import numpy as np
import pandas as pd
import pytest

from fahp import model, paths
from fahp.experiments import table8_readings as T

PAPER8 = pd.read_csv(paths.PAPER / "table8.csv").set_index("method")
PAPER5 = pd.read_csv(paths.PAPER / "table5.csv")
LABELS = [label for label, _, _ in T.METHODS]


def test_the_grid_is_every_combination_the_model_first():
    r = T.readings()
    assert len(r) == 4 * 2 * 2 == len({tuple(sorted(x.items())) for x in r})
    assert r[0] == {"cost": model.COST_RULE, "o1": model.O1, "rotation": model.ROTATION}


def test_the_score_weighs_four_features_equally():
    assert sum(T.SCORE_WEIGHTS.values()) == pytest.approx(1.0) and len(set(T.SCORE_WEIGHTS.values())) == 1


def _runs(distance, safety, reached):
    rows = []
    for label, d, s, ok in zip(LABELS, distance, safety, reached):
        for seed in range(2):
            rows.append({"method": label, "seed": seed, "reached": ok[seed], "distance_m": d, "safety_score": s})
    return pd.DataFrame(rows)


def test_score_hand_computed():
    # The paper's distances to the metre and its safety order: all but reach and Table 5 full.
    runs = _runs([81, 84, 81, 82], [50, 85, 66, 98], [(True, True)] * 4)
    s = T.score(runs, PAPER8, (2, 8))
    assert (s["reach"], s["distance"], s["safety_order"], s["table5"]) == (1.0, 1.0, 1.0, 0.25)
    assert s["score"] == pytest.approx(0.25 * 3.25)
    # One run of FAHP_safety misses; AHP_safety is 30 % long; FAHP_dist and FAHP_safety tie on safety
    # (within 0.5), and AHP_dist is about the safest.
    runs = _runs([81, 110, 81, 82], [99, 85, 98.2, 98.6], [(True, True)] * 3 + [(True, False)])
    s = T.score(runs, PAPER8, (0, 8))
    assert s["reach"] == pytest.approx(7 / 8) and s["distance"] == pytest.approx(3 / 4)
    # pairs: AHP_d-AHP_s wrong, AHP_d-FAHP_d wrong (0.8 apart), AHP_d-FAHP_s a tie (0.4: a half),
    # AHP_s-FAHP_d wrong, AHP_s-FAHP_s right, FAHP_d-FAHP_s a tie (0.4: a half)
    assert s["safety_order"] == pytest.approx(2 / 6)
    assert s["FAHP_safety reached"] == 1 and s["table5 agreements"] == "0/8"


def test_table5_agreements_the_turn_readings_two_at_the_switch_and_none_of_the_model():
    assert T.table5_agreements({"cost": "epsilon", "o1": "distance", "rotation": "turn"}, PAPER5) == (2, 8)
    assert T.table5_agreements({"cost": model.COST_RULE, "o1": model.O1, "rotation": model.ROTATION}, PAPER5) == (0, 8)


def test_reading_runs_are_notebook_07s_runs():
    runs = T.reading_runs({"cost": model.COST_RULE, "o1": model.O1, "rotation": model.ROTATION}, seeds=[0, 5])
    committed = pd.read_csv(paths.RESULTS / "table8_placements.csv")
    c = committed[(committed.world == "factory") & committed.seed.isin([0, 5]) & committed.method.isin(LABELS)]
    key = ["seed", "method"]
    both = runs.merge(c, on=key, suffixes=("", "_csv"))
    assert len(both) == 8
    np.testing.assert_allclose(both.distance_m, both.distance_m_csv, atol=1e-9)
    assert (both.status == both.status_csv).all()


def test_bad_processes_exit_2(capsys):
    assert T.main(["--processes", "0"]) == 2
    assert capsys.readouterr().err.strip() == "error: --processes must be >= 1"
def test_the_committed_search_ranks_by_its_score():
    t = pd.read_csv(T.CSV)
    assert len(t) == 16 and list(t["rank"]) == list(range(1, 17))
    assert (np.diff(t.score) <= 1e-12).all()
    parts = sum(T.SCORE_WEIGHTS[k] * t[k] for k in T.SCORE_WEIGHTS)
    np.testing.assert_allclose(t.score, parts, atol=1e-6)
    # the model is the first (the tie-break ranks the model first among equals, then the grid's order)
    assert t.loc[0, ["cost", "o1", "rotation"]].tolist() == [model.COST_RULE, model.O1, model.ROTATION]


