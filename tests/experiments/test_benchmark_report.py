"""Tests of the benchmark report: per-family tables, failure causes, boxplot groups, targets."""

from __future__ import annotations

import collections

import numpy as np
import pandas as pd
import pytest

from fahp.experiments import benchmark
from fahp.experiments.generate import generate_world


def table():
    """Two planners on two families; hand-computable statistics."""
    rows = []
    # P1 reaches all 4 aisles worlds (ratios 1.0, 1.1, 1.2, 1.3) and 1 of 2 dense ones (1.5).
    for r in (1.0, 1.1, 1.2, 1.3):
        rows.append(("P1", "aisles", "reached", r))
    rows += [("P1", "dense", "reached", 1.5), ("P1", "dense", "blocked", np.nan)]
    # P2 reaches nothing in dense, one collision.
    rows += [("P2", "aisles", "reached", 1.0)] * 4
    rows += [("P2", "dense", "max_steps", np.nan), ("P2", "dense", "collision", np.nan)]
    df = pd.DataFrame(rows, columns=["planner", "kind", "status", "distance_ratio"])
    df["reached"] = df["status"] == "reached"
    df["collision"] = df["status"] == "collision"
    return df


def test_family_table_hand_computed():
    t = benchmark.family_table(table())
    assert list(t.index) == [("P1", "aisles"), ("P1", "dense"), ("P1", "all"),
                             ("P2", "aisles"), ("P2", "dense"), ("P2", "all")]
    a = t.loc[("P1", "aisles")]
    assert (a["runs"], a["success [%]"], a["reached"]) == (4, 100.0, 4)
    assert a["distance ratio median (reached)"] == pytest.approx(1.15)
    assert a["distance ratio q25 (reached)"] == pytest.approx(1.075)
    assert a["distance ratio IQR (reached)"] == pytest.approx(0.15)
    assert t.loc[("P1", "dense"), "success [%]"] == 50.0
    assert t.loc[("P1", "all"), "distance ratio median (reached)"] == pytest.approx(1.2)  # of the 5 reached
    assert t.loc[("P2", "all"), "collisions"] == 1
    assert np.isnan(t.loc[("P2", "dense"), "distance ratio median (reached)"])  # nothing reached: no median
    assert t.loc[("P2", "dense"), "reached"] == 0


def test_failure_causes_count_every_status():
    f = benchmark.failure_causes(table())
    assert list(f.columns) == ["reached", "blocked", "collision", "max_steps"]
    assert f.loc[("P1", "dense")].tolist() == [1, 1, 0, 0]
    assert f.loc[("P2", "all")].tolist() == [4, 0, 1, 1]
    t = benchmark.family_table(table())
    assert (f.sum(axis=1) == t["runs"]).all()


def test_ratio_groups_label_n():
    g = benchmark.ratio_groups(table())
    assert list(g) == ["P1 (n=5)", "P2 (n=4)"]
    np.testing.assert_allclose(g["P1 (n=5)"], [1.0, 1.1, 1.2, 1.3, 1.5])
    df = table()
    df.loc[df.planner == "P2", "reached"] = False
    assert benchmark.ratio_groups(df)["P2 (n=0)"].size == 0
    assert list(benchmark.ratio_groups(table(), by="kind")) == ["aisles (n=8)", "dense (n=1)"]


def test_check_criteria_against_hand_made_results():
    df = table()
    df["planner"] = df["planner"].map({"P1": "FAHP+route", "P2": "FAHP adaptive"})
    t = benchmark.check_criteria(df)
    route = t[t.planner == "FAHP+route"]
    assert list(route.family) == ["aisles", "dense", "all", "all"]
    assert list(route.holds) == [True, False, True, False]  # 50 % on dense; median 1.2 > 1.10
    (adaptive,) = t[t.planner == "FAHP adaptive"].itertuples()
    assert adaptive.measured == pytest.approx(400 / 6) and not adaptive.holds
    assert benchmark.check_criteria(table()).empty  # neither planner is in the table


@pytest.mark.parametrize("name", ["FAHP adaptive", "FAHP+route", "AHP+route", "DWA+route"])
def test_new_rows_run(name):
    w = generate_world(0)
    row = benchmark.run_one((w, name), {w.name: 36.0})
    assert row["planner"] == name and row["status"] == "reached" and not row["collision"]


# --- quick mode: the subset and the check against the committed CSV ---------------------------------

def test_quick_worlds_are_the_first_of_each_kind_of_the_default_set():
    from fahp.experiments.generate import default_worlds, world_kind
    from fahp.sim.io import world_to_dict

    full = default_worlds(10, dense=2)
    first = {}
    for w in full:
        first.setdefault(world_kind(w), w)
    quick = benchmark.quick_worlds(10, dense=2)
    assert [w.name for w in quick] == [w.name for w in first.values()]
    assert [w.name for w in quick] == ["gen-0000-aisles", "gen-0001-u_trap", "gen-0003-narrow",
                                       "gen-0004-long_wall", "gen-0010-dense"]
    assert [world_to_dict(w) for w in quick] == [world_to_dict(w) for w in first.values()]


def test_quick_worlds_small_sets_and_errors():
    assert [w.name for w in benchmark.quick_worlds(2, dense=0)] == ["gen-0000-aisles", "gen-0001-u_trap"]
    assert [w.name for w in benchmark.quick_worlds(0, base_seed=3, dense=1)] == ["gen-0003-dense"]
    # base_seed shifts the seeds, not the kinds: kinds follow the seed (KIND_CYCLE[seed % 5])
    assert [w.name for w in benchmark.quick_worlds(5, base_seed=5, dense=0)] == [
        "gen-0005-aisles", "gen-0006-u_trap", "gen-0008-narrow", "gen-0009-long_wall"]
    assert [w.name for w in benchmark.quick_worlds(5, base_seed=1, dense=0)] == [
        "gen-0001-u_trap", "gen-0002-aisles", "gen-0003-narrow", "gen-0004-long_wall"]
    with pytest.raises(ValueError, match="n"):
        benchmark.quick_worlds(-1)
    with pytest.raises(ValueError, match="dense"):
        benchmark.quick_worlds(5, dense=1.5)


def test_sample_worlds_are_every_kth_world_of_the_default_set():
    from fahp.experiments.generate import default_worlds
    from fahp.sim.io import world_to_dict

    full = default_worlds(10, dense=3)  # positions 0..9 cycled, 10..12 dense
    got = benchmark.sample_worlds(4, 10, dense=3)
    assert [w.name for w in got] == ["gen-0000-aisles", "gen-0004-long_wall", "gen-0008-narrow", "gen-0012-dense"]
    assert [world_to_dict(w) for w in got] == [world_to_dict(full[p]) for p in (0, 4, 8, 12)]
    assert [w.name for w in benchmark.sample_worlds(1, 2, base_seed=7, dense=1)] == [
        "gen-0007-aisles", "gen-0008-narrow", "gen-0009-dense"]
    assert benchmark.sample_worlds(3, 0, dense=0) == []


def test_the_notebooks_sample_covers_every_family_of_the_default_set():
    from fahp.experiments.generate import world_kind

    names = [w.name for w in benchmark.sample_worlds(benchmark.CHECK_EVERY)]
    assert len(names) == 40 and names[0] == "gen-0000-aisles" and names[-1] == "gen-0234-dense"
    kinds = collections.Counter(n.split("-", 2)[2] for n in names)
    assert kinds == {"aisles": 14, "u_trap": 7, "narrow": 7, "long_wall": 6, "dense": 6}
    assert world_kind(benchmark.sample_worlds(benchmark.CHECK_EVERY, 0, dense=1)[0]) == "dense"


@pytest.mark.parametrize("every, kwargs, match", [(0, {}, "every"), (1.5, {}, "every"), (2, {"n": -1}, "n"),
                                                  (2, {"base_seed": -3}, "base_seed"), (2, {"dense": -1}, "dense")])
def test_sample_worlds_errors(every, kwargs, match):
    with pytest.raises(ValueError, match=match):
        benchmark.sample_worlds(every, **kwargs)


def rows():
    """Three benchmark-like rows of two worlds, with floats beyond the CSV's six decimals."""
    return pd.DataFrame({"world": ["w1", "w1", "w2"], "planner": ["A", "B", "A"],
                         "distance_ratio": [1.23456789, np.nan, 1.0], "reached": [True, False, True],
                         "note": ["", "hit", ""]})


def test_check_against_compares_the_csv_rows_of_the_same_worlds(tmp_path):
    path = tmp_path / "b.csv"
    benchmark.write_csv(rows(), path)
    assert "1.234568" in path.read_text()  # FLOAT_FORMAT
    assert benchmark.check_against(rows(), path) == 3
    assert benchmark.check_against(rows()[rows().world == "w2"], path) == 1  # a subset of the worlds
    changed = rows()
    changed.loc[2, "distance_ratio"] = 1.000001
    with pytest.raises(AssertionError, match="distance_ratio"):
        benchmark.check_against(changed, path)
    assert benchmark.check_against(rows().assign(distance_ratio=[1.2345681, np.nan, 1.0]), path) == 3  # same CSV text


def test_check_against_names_missing_worlds(tmp_path):
    path = tmp_path / "b.csv"
    benchmark.write_csv(rows()[rows().world == "w1"], path)
    with pytest.raises(ValueError, match=r"1 world\(s\) missing from .*: \['w2'\]"):
        benchmark.check_against(rows(), path)


def test_by_family_keeps_table_order():
    t = benchmark.family_table(table())
    wide = benchmark.by_family(t, "success [%]")
    assert list(wide.index) == ["P1", "P2"] and list(wide.columns) == ["aisles", "dense", "all"]
    assert wide.loc["P1"].tolist() == [100.0, 50.0, pytest.approx(500 / 6)]
    assert benchmark.by_family(benchmark.failure_causes(table()), "max_steps").loc["P2", "dense"] == 1
    with pytest.raises(ValueError, match="no column 'nope'"):
        benchmark.by_family(t, "nope")


def test_causes_by_family_text():
    c = benchmark.causes_by_family(table())
    assert c.loc["P1", "aisles"] == "-"
    assert c.loc["P1", "dense"] == "blocked 1"
    assert c.loc["P2", "all"] == "collision 1, max_steps 1"  # ties in column (alphabetical) order
