import numpy as np
import pandas as pd
import pytest

from fahp import paths
from fahp.experiments import compare, factory, placements
from fahp.experiments.placements import CLAIMS, Claim
from fahp.planners import apf
from fahp.planners import subgoal as planner
from fahp.sim.loop import run

CLAIM = {c.claim: c for c in CLAIMS}


def _table(values: dict, reached=None) -> pd.DataFrame:
    """values: {method: [(distance, min_clearance, steep_turns) per seed]}."""
    rows = []
    for method, per_seed in values.items():
        for seed, (dist, clear, turns) in enumerate(per_seed):
            ok = True if reached is None else reached.get((seed, method), True)
            rows.append({"world": "w", "seed": seed, "method": method, "status": "reached" if ok else "max_steps",
                         "reached": ok, "distance_m": dist, "safety_score": 95.0, "min_clearance_m": clear,
                         "mean_clearance_m": clear + 1, "near_fraction": round(1.0 - clear, 6),
                         "steep_turns": turns})
    return pd.DataFrame(rows)


# Three placements. Seed 0 follows the paper (FAHP_dist shortest, FAHP_safety safest, APF most turns);
# seed 1 reverses the preferences; seed 2 ties AHP_dist and AHP_safety in distance.
HAND = {
    "AHP_dist":    [(81.0, 0.31, 8), (85.0, 0.50, 8), (80.0, 0.30, 8)],
    "AHP_safety":  [(84.0, 0.40, 6), (82.0, 0.35, 6), (80.0, 0.40, 6)],
    "FAHP_dist":   [(80.0, 0.32, 7), (84.0, 0.60, 7), (79.0, 0.33, 7)],
    "FAHP_safety": [(82.0, 0.50, 5), (81.0, 0.30, 5), (83.0, 0.45, 5)],
    "APF":         [(82.5, 0.35, 40), (83.0, 0.36, 3), (82.0, 0.34, 7)],
}


@pytest.mark.parametrize("claim, expected", [
    ("AHP_dist travels shorter than AHP_safety", [True, False, False]),  # a tie is not shorter
    ("AHP_safety is safer than AHP_dist", [True, False, True]),
    ("FAHP_dist travels shorter than FAHP_safety", [True, False, True]),
    ("FAHP_safety is safer than FAHP_dist", [True, False, True]),
    ("FAHP_dist travels shorter than AHP_dist", [True, True, True]),
    ("FAHP_safety is safer than AHP_safety", [True, False, True]),
    ("FAHP_safety travels shorter than AHP_safety", [True, True, False]),
    ("FAHP_dist travels shortest", [True, False, True]),
    ("FAHP_safety is safest", [True, False, True]),
    ("APF makes the most steep turns", [True, False, False]),  # seed 2: APF ties FAHP_dist's 7
])
def test_claim_verdicts_hand_built(claim, expected):
    v = placements.claim_verdicts(_table(HAND), CLAIM[claim])
    assert v.tolist() == expected and v.index.tolist() == [0, 1, 2]


def test_unreached_runs_count_as_not_holding_and_stay_in_n():
    t = _table(HAND, reached={(0, "AHP_safety"): False})
    v = placements.claim_verdicts(t, CLAIM["AHP_dist travels shorter than AHP_safety"])
    assert v.tolist() == [False, False, False]
    c = placements.claims(t).set_index("claim")
    assert (c["n"] == 3).all()
    assert c.loc["AHP_dist travels shorter than AHP_safety", "n_unreached"] == 1
    assert c.loc["FAHP_dist travels shorter than AHP_dist", "n_unreached"] == 0
    assert c.loc["FAHP_dist travels shortest", "n_unreached"] == 1  # AHP_safety is one of the others
    assert c.loc["FAHP_dist travels shortest", "holds_fraction"] == pytest.approx(1 / 3)


def test_a_miss_is_not_a_lost_property():
    # Seed 0: AHP_safety misses. Among the two placements where both reached (seeds 1, 2) AHP_safety is
    # safer on seed 2 only; over all three the miss counts against it.
    t = _table(HAND, reached={(0, "AHP_safety"): False})
    c = placements.claims(t).set_index("claim")
    row = c.loc["AHP_safety is safer than AHP_dist"]
    assert row["n_both_reached"] == 2 and row["subject_reached"] == 2 and row["others_reached"] == 3
    assert row["holds_among_reached"] == pytest.approx(1 / 2)
    assert row["holds_fraction"] == pytest.approx(1 / 3)
    assert row["ci_low_reached"] <= 0.5 <= row["ci_high_reached"]
    # Where nobody's run is missing, the two fractions are one.
    full = c.loc["FAHP_dist travels shorter than AHP_dist"]
    assert full["n_both_reached"] == 3 and full["holds_among_reached"] == full["holds_fraction"] == 1.0
    assert (full["ci_low_reached"], full["ci_high_reached"]) == (full["ci_low"], full["ci_high"])
    # No placement where every named run reached: the fraction among them is undefined, not 0.
    none = placements.claims(_table(HAND, reached={(s, "APF"): False for s in range(3)})).set_index("claim")
    assert none.loc["FAHP_dist travels shortest", "n_both_reached"] == 0
    assert np.isnan(none.loc["FAHP_dist travels shortest", "holds_among_reached"])


def test_reach_rows_compare_how_often_a_pair_reaches():
    t = _table(HAND, reached={(0, "AHP_safety"): False, (1, "AHP_safety"): False, (2, "AHP_dist"): False})
    r = placements.reach_rows(t).set_index("claim")
    # one row per unordered pair of the pairwise claims, in the claims' order
    assert list(r.index) == ["AHP_dist reaches more often than AHP_safety", "FAHP_dist reaches more often than FAHP_safety",
                             "FAHP_dist reaches more often than AHP_dist", "FAHP_safety reaches more often than AHP_safety"]
    row = r.loc["AHP_dist reaches more often than AHP_safety"]
    assert (row.subject_reached, row.other_reached, row.subject_only, row.other_only) == (2, 1, 2, 1)
    assert row.difference == pytest.approx(1 / 3) and row.ci_low <= 1 / 3 <= row.ci_high
    same = r.loc["FAHP_dist reaches more often than FAHP_safety"]  # both always reach: 0, widened by Wilson
    lo, hi = placements.holds_interval(np.zeros(3))
    assert same.difference == 0 and (same.ci_low, same.ci_high) == pytest.approx((-hi, hi))
    with pytest.raises(ValueError, match="AHP_safety"):
        placements.reach_rows(t[t.method != "AHP_safety"])


def test_committed_claims_judge_where_both_reached():
    cl = pd.read_csv(paths.RESULTS / "claims.csv")
    runs = pd.read_csv(paths.RESULTS / "table8_placements.csv")
    row = cl[(cl.world == "factory") & (cl.claim == "FAHP_safety is safer than FAHP_dist")].iloc[0]
    ok = runs[runs.world == "factory"].pivot(index="seed", columns="method", values="reached")
    both = ok["FAHP_safety"] & ok["FAHP_dist"]
    assert row.n_both_reached == both.sum() == row.n - row.n_unreached
    assert row.subject_reached == ok["FAHP_safety"].sum() and row.others_reached == ok["FAHP_dist"].sum()
    reach = pd.read_csv(paths.RESULTS / "reach.csv")
    pair = reach[(reach.world == "factory") & (reach.subject == "FAHP_dist") & (reach.other == "FAHP_safety")].iloc[0]
    assert pair.difference == pytest.approx((ok["FAHP_dist"].astype(int) - ok["FAHP_safety"].astype(int)).mean(), abs=1e-6)


def test_safety_measure_can_be_switched():
    t = _table(HAND)
    t.loc[t.method == "AHP_dist", "safety_score"] = 99.0
    claim = CLAIM["AHP_safety is safer than AHP_dist"]
    assert placements.claim_verdicts(t, claim, safety="safety_score").tolist() == [False, False, False]


def test_min_difference_turns_small_margins_into_ties():
    claim = CLAIM["FAHP_safety is safer than AHP_safety"]  # margins 0.10, -0.05, 0.05 m
    t = _table(HAND)
    assert placements.claim_verdicts(t, claim).tolist() == [True, False, True]
    assert placements.claim_verdicts(t, claim, min_difference={"near_fraction": 0.07}).tolist() == [True, False, False]
    # A margin on another column leaves this claim alone.
    assert placements.claim_verdicts(t, claim, min_difference={"distance_m": 10}).tolist() == [True, False, True]
    c = placements.claims(t, min_difference={"near_fraction": 0.07}).set_index("claim")
    assert c.loc["FAHP_safety is safer than AHP_safety", "holds_fraction"] == pytest.approx(1 / 3)
    with pytest.raises(ValueError, match="min_difference for 'near_fraction' must be >= 0"):
        placements.claim_verdicts(t, claim, min_difference={"near_fraction": -1})


def test_claims_recomputed_from_a_csv(tmp_path):
    t = _table(HAND)
    t.to_csv(tmp_path / "table8_placements.csv", index=False)
    back = pd.read_csv(tmp_path / "table8_placements.csv")
    c = placements.claims(back).set_index("claim")
    # Recompute one verdict by hand from the CSV's rows: FAHP_safety's min clearance above every other method's.
    wide = back.pivot(index="seed", columns="method", values="min_clearance_m")
    others = wide.drop(columns="FAHP_safety")
    by_hand = (others.lt(wide["FAHP_safety"], axis=0).all(axis=1) & back.groupby("seed")["reached"].all()).mean()
    assert c.loc["FAHP_safety is safest", "holds_fraction"] == pytest.approx(by_hand) == pytest.approx(2 / 3)
    assert c.loc["FAHP_dist travels shorter than AHP_dist", "holds_fraction"] == 1.0
    assert list(c.columns) == [k for k in placements.CLAIM_COLUMNS if k != "claim"]


def test_wilson_interval_for_all_equal_verdicts():
    lo, hi = placements.holds_interval(np.zeros(30))
    assert lo == 0.0 and hi == pytest.approx(0.1135, abs=1e-4)
    lo, hi = placements.holds_interval(np.ones(30))
    assert lo == pytest.approx(1 - 0.1135, abs=1e-4) and hi == 1.0
    assert all(np.isnan(placements.holds_interval([])))


def test_bootstrap_interval_is_seeded_and_brackets_the_fraction():
    v = np.array([1, 0, 1, 1, 0, 1, 0, 1, 1, 1] * 3)
    a, b = placements.holds_interval(v), placements.holds_interval(v)
    assert a == b and a[0] < v.mean() < a[1]
    # Normal-approximation half-width sqrt(p (1 - p) / n) * 1.96 = 0.164: the percentile interval is near it.
    assert a[1] - a[0] == pytest.approx(2 * 1.96 * np.sqrt(0.7 * 0.3 / 30), abs=0.07)


def test_summarise_medians_over_reached_runs():
    t = _table({"A": [(1.0, 0.3, 1), (2.0, 0.4, 2), (3.0, 0.5, 3), (100.0, 0.0, 9)]},
               reached={(3, "A"): False})
    s = placements.summarise(t).loc[("w", "A")]
    assert s["n"] == 4 and s["reached"] == 3 and s["success_fraction"] == 0.75
    assert s["distance_m_median"] == 2.0 and s["distance_m_q25"] == 1.5 and s["distance_m_q75"] == 2.5
    assert s["steep_turns_median"] == 2.0


def test_errors_name_the_problem():
    t = _table(HAND)
    with pytest.raises(ValueError, match=r"needs methods \['DWA'\]"):
        placements.claim_verdicts(t, Claim("x", "DWA", ("APF",), "distance_m", False))
    with pytest.raises(ValueError, match="repeated"):
        placements.claim_verdicts(pd.concat([t, t]), CLAIMS[0])
    with pytest.raises(ValueError, match="lacks columns"):
        placements.summarise(t.drop(columns="steep_turns"))


def test_run_placements_on_the_factory():
    runners = {"AHP_dist": lambda w: planner.navigate(w, planner.Planner("ahp", "dist", rotation="printed")),
               "APF": lambda w: run(w, apf.APF())}
    t = placements.run_placements(factory.factory_world, [0, 1], runners)
    assert t[["seed", "method"]].values.tolist() == [[0, "AHP_dist"], [0, "APF"], [1, "AHP_dist"], [1, "APF"]]
    assert (t.world == "factory").all() and (t.reached == (t.status == "reached")).all()
    assert t.loc[t.method == "AHP_dist", "reached"].all()
    assert (t.min_clearance_m >= 0.3 - 1e-9).all() and (t.mean_clearance_m > t.min_clearance_m).all()
    assert (t.near_fraction.between(0, 1)).all() and np.isnan(t.loc[t.method == "APF", "safety_score"]).all()
    again = placements.run_placements(factory.factory_world, [0, 1], runners)
    pd.testing.assert_frame_equal(t, again)


def test_pool_gives_the_same_table_as_one_process():
    runners = {"FAHP_dist": lambda w: planner.navigate(w, planner.Planner("fahp", "dist")),
               "APF": lambda w: run(w, apf.APF())}
    one = placements.run_placements(factory.factory_world, [1, 0], runners)
    two = placements.run_placements(factory.factory_world, [1, 0], runners, processes=2)
    pd.testing.assert_frame_equal(one, two)
    assert two[["seed", "method"]].values.tolist() == [[1, "FAHP_dist"], [1, "APF"], [0, "FAHP_dist"], [0, "APF"]]
    with pytest.raises(ValueError, match="processes must be an integer >= 1, got 0"):
        placements.run_placements(factory.factory_world, [0], runners, processes=0)


def test_length_tie_is_one_centimetre_on_both_length_measures_and_a_point_of_the_near_fraction():
    assert placements.LENGTH_TIE == {"distance_m": 0.01, "min_clearance_m": 0.01, "near_fraction": 0.01}
    claim = CLAIM["AHP_safety is safer than AHP_dist"]  # margins 0.09, -0.15, 0.10 m: all beyond 1 cm or below 0
    assert placements.claim_verdicts(_table(HAND), claim, min_difference=placements.LENGTH_TIE).tolist() == [True, False, True]
    claim = CLAIM["FAHP_dist travels shorter than AHP_dist"]  # 1 m shorter on every seed
    t = _table(HAND)
    t.loc[(t.method == "FAHP_dist") & (t.seed == 0), "distance_m"] = 81.0 - 0.005  # half a centimetre: a tie
    assert placements.claim_verdicts(t, claim, min_difference=placements.LENGTH_TIE).tolist() == [False, True, True]


def test_committed_claims_are_recomputed_from_the_committed_placements():
    """data/results/claims.csv (notebook 07) follows from table8_placements.csv by placements.claims and LENGTH_TIE."""
    table = pd.read_csv(paths.RESULTS / "table8_placements.csv")
    committed = pd.read_csv(paths.RESULTS / "claims.csv")
    assert set(table.world) == set(factory.PLACEMENT_WORLDS) and (table.groupby("world").seed.nunique() >= 30).all()
    assert (table.groupby(["world", "seed"]).size() == len(compare.ROWS)).all()
    again = placements.claims(table, min_difference=placements.LENGTH_TIE)
    assert committed[["world", "claim"]].values.tolist() == again[["world", "claim"]].values.tolist()
    assert (committed["n"] == again["n"]).all() and (committed["n_unreached"] == again["n_unreached"]).all()
    np.testing.assert_allclose(committed[["holds_fraction", "ci_low", "ci_high"]], again[["holds_fraction", "ci_low", "ci_high"]],
                               atol=1e-6)
    # One verdict by hand, without placements.claims: FAHP_safety safer than AHP_safety, i.e. a near fraction
    # smaller by more than one percentage point.
    assert placements.SAFETY_MEASURE == "near_fraction" and placements.LENGTH_TIE["near_fraction"] == 0.01
    for world, g in table.groupby("world"):
        wide = g.pivot(index="seed", columns="method", values="near_fraction")
        ok = g.pivot(index="seed", columns="method", values="reached")[["FAHP_safety", "AHP_safety"]].all(axis=1)
        by_hand = ((wide["FAHP_safety"] < wide["AHP_safety"] - 0.01) & ok).mean()
        row = committed[(committed.world == world) & (committed.claim == "FAHP_safety is safer than AHP_safety")]
        assert row["holds_fraction"].item() == pytest.approx(by_hand, abs=1e-6)


def test_placements_that_gave_the_same_runs_count_once_in_the_interval():
    t = _table(HAND)
    three = placements.claims(t).set_index("claim")
    # the same three placements five times over: the fraction is the same, the trials are still three
    many = pd.concat([t.assign(seed=t.seed + 3 * k) for k in range(5)], ignore_index=True)
    c = placements.claims(many).set_index("claim")
    claim = "AHP_safety is safer than AHP_dist"
    assert c.loc[claim, "holds_fraction"] == three.loc[claim, "holds_fraction"]
    assert c.loc[claim, "n"] == 15 and c.loc[claim, "n_distinct"] == 3
    lo, hi = c.loc[claim, ["ci_low", "ci_high"]]
    assert hi - lo > 0.3  # as wide as three trials allow, not fifteen
    assert bool(c.loc[claim, "judgeable"]) and c.loc[claim, "measure"] == "near_fraction"


def test_a_claim_whose_runs_mostly_did_not_reach_cannot_be_judged():
    unreached = {(s, "APF"): False for s in range(3)}
    c = placements.claims(_table(HAND, reached=unreached)).set_index("claim")
    assert not c.loc["FAHP_dist travels shortest", "judgeable"]
    assert c.loc["AHP_dist travels shorter than AHP_safety", "judgeable"]
