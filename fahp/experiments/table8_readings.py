"""Readings of the choices the paper leaves open, scored against the pattern of its Table 8.

The paper's four sub-goal runs all reach the target, within 4 % of each other in distance, while
their safety scores rise from distance-first to safety-first. Which reading of the open choices
(how a cost enters Eq. 6, what O1 and O2 measure) gives that pattern is a search: every reading of
:data:`GRID` drives the four planners over the plain factory's placements and ranks Table 5's sweep,
and :func:`score` weighs what each table can tell, by :data:`SCORE_WEIGHTS` — declared before the
search was run (the search's CSV was committed after this module). ``python -m
fahp.experiments.table8_readings`` writes ``data/results/table8_readings.csv`` (about 3 minutes on
two cores); notebook 04 shows it, and ``fahp.model`` adopts the reading the score ranks first.
The paper's values are passed in as data: the criterion, never an input of a run.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from functools import partial

import numpy as np
import pandas as pd

from .. import model, paths
from ..decision import ahp
from ..planners import subgoal
from ..planners.subgoal import Planner, navigate
from . import factory, placements, sensitivity

__all__ = ["GRID", "METHODS", "SCORE_WEIGHTS", "DISTANCE_TOLERANCE", "SEEDS", "CSV", "readings", "reading_runs",
           "table5_agreements", "score", "search", "main"]

#: The open choices searched, each the options ``fahp`` implements: how a cost enters Eq. 6
#: (:data:`fahp.decision.ahp.COST_RULES`), what O1 measures (Eq. 14 or its excess,
#: :data:`fahp.planners.subgoal.O1_READINGS`) and what O2 measures (the turn or Eq. 16 as printed,
#: :data:`fahp.planners.subgoal.ROTATIONS`): 16 readings. Left out, and why: Eq. 17's widths (the
#: safety score is computed from Eq. 17, so a reading of it would move the criterion with the
#: reading) and how a robot that knows only its scan moves (the candidate reach, turning before it
#: drives: what it can know, not a reading of the paper's equations; docs/knowledge.md).
GRID = {"cost": ahp.COST_RULES, "o1": subgoal.O1_READINGS, "rotation": subgoal.ROTATIONS}

#: The paper's four sub-goal runs of Table 8, as (label, method, preference).
METHODS = (("AHP_dist", "ahp", "dist"), ("AHP_safety", "ahp", "safety"),
           ("FAHP_dist", "fahp", "dist"), ("FAHP_safety", "fahp", "safety"))

#: The score of a reading: four features the paper's tables assert, each scored in [0, 1] and weighed
#: equally, the paper ranking none of them above another (declared before the search ran):
#:
#: - ``reach``: the share of the four planners' runs over the factory's placements that reach (the
#:   paper's four all do);
#: - ``distance``: the share of the four whose median distance over the runs that reached lies within
#:   :data:`DISTANCE_TOLERANCE` of the paper's Table 8 (its four lie within 4 % of each other);
#: - ``safety_order``: the share of the six pairs of the four whose median safety scores are ordered
#:   as the paper's (a tie within 0.5 points counts a half);
#: - ``table5``: the share of Table 5's rows not forced by the fitted target bearing
#:   (:func:`fahp.experiments.sensitivity.forced_d`) whose rank 1 agrees.
#:
#: Table 8's steep turns are not scored: the paper does not define them, and ours
#: (:data:`fahp.model.STEEP_TURN_DEG`) were declared without reference to its counts.
SCORE_WEIGHTS = {"reach": 0.25, "distance": 0.25, "safety_order": 0.25, "table5": 0.25}

#: [-] "median distance within 10 % of the paper's" (the issue of scale: the factory's length was fitted
#: so that paths come out near the paper's 81-84 m; 10 % is more than twice the spread of its four).
DISTANCE_TOLERANCE = 0.10

#: The factory's placements of notebook 07 (``table8_placements.csv``).
SEEDS = range(30)

#: Where :func:`main` writes the search.
CSV = paths.RESULTS / "table8_readings.csv"


def readings(grid=GRID) -> list[dict]:
    """Every combination of ``grid``'s options, the model's reading first, then in ``grid``'s order."""
    combos = [dict(zip(grid, values)) for values in itertools.product(*grid.values())]
    current = {"cost": model.COST_RULE, "o1": model.O1, "rotation": model.ROTATION}
    return sorted(combos, key=lambda r: r != {k: current[k] for k in r})


def _navigate(planner, world):
    return navigate(world, planner)


def reading_runs(reading: dict, seeds=SEEDS, processes: int = 1) -> pd.DataFrame:
    """The four planners of :data:`METHODS` under ``reading`` on the factory's placements
    (:func:`fahp.experiments.placements.run_placements` rows)."""
    runners = {label: partial(_navigate, Planner(method, pref, **reading)) for label, method, pref in METHODS}
    return placements.run_placements(factory.PLACEMENT_WORLDS["factory"], seeds, runners, processes=processes)


def table5_agreements(reading: dict, paper5: pd.DataFrame) -> tuple[int, int]:
    """``(agreements, rows)``: Table 5's rows not forced by the fitted bearing, and how many of them our
    rank 1 under ``reading`` (MF_1, RM_dist, the paper's sweep of d) agrees with."""
    forced = set(sensitivity.forced_d(paper5))
    ds = [d for d in model.D_GRID if round(d, 2) not in forced]
    ours = sensitivity.rank_table(sensitivity.fahp_planners(ahp.RM_DIST, ds, **reading), k=1)
    top = paper5[paper5["rank"] == 1]
    first = top.set_index(top["d"].round(2))["alternative"]
    agree = sum(int(a == first[round(d, 2)]) for d, a in zip(ours["d"], ours["alternative"]))
    return agree, len(ds)


def score(runs: pd.DataFrame, paper8: pd.DataFrame, t5: tuple[int, int]) -> dict:
    """The features of :data:`SCORE_WEIGHTS` for one reading and their weighted sum ``score``.

    Parameters
    ----------
    runs : DataFrame
        :func:`reading_runs` of the reading.
    paper8 : DataFrame
        The paper's Table 8 indexed by method (``distance_m``, ``safety_score``).
    t5 : (int, int)
        :func:`table5_agreements` of the reading.
    """
    labels = [label for label, _, _ in METHODS]
    ok = runs[runs.reached.astype(bool)]
    med = ok.groupby("method")[["distance_m", "safety_score"]].median().reindex(labels)
    out = {"reach": float(runs.reached.mean())}
    within = (med.distance_m - paper8.distance_m.reindex(labels)).abs() <= DISTANCE_TOLERANCE * paper8.distance_m.reindex(labels)
    out["distance"] = float(within.mean())
    pairs = list(itertools.combinations(labels, 2))
    agree = 0.0
    for a, b in pairs:
        ours, theirs = med.safety_score[a] - med.safety_score[b], paper8.safety_score[a] - paper8.safety_score[b]
        if np.isnan(ours):
            continue
        agree += 0.5 if abs(ours) <= 0.5 else float(np.sign(ours) == np.sign(theirs))
    out["safety_order"] = agree / len(pairs)
    out["table5"] = t5[0] / t5[1]
    out["score"] = float(sum(SCORE_WEIGHTS[k] * out[k] for k in SCORE_WEIGHTS))
    for label in labels:
        out[f"{label} reached"] = int(runs.loc[runs.method == label, "reached"].sum())
        out[f"{label} distance_m"] = float(med.distance_m[label])
        out[f"{label} safety_score"] = float(med.safety_score[label])
    out["table5 agreements"] = f"{t5[0]}/{t5[1]}"
    return out


def search(paper8: pd.DataFrame, paper5: pd.DataFrame, grid=GRID, seeds=SEEDS, processes: int = 1,
           progress=None) -> pd.DataFrame:
    """Every reading of ``grid``, scored (:func:`score`), best first (ties: the model's reading, then
    the grid's order). One row per reading: its options, ``rank``, the features, ``score`` and per
    planner its reach count and medians. Which row is the model is not recorded: the table is the
    same whichever of the tied readings the model is."""
    rows = []
    todo = readings(grid)
    for k, reading in enumerate(todo):
        runs = reading_runs(reading, seeds, processes)
        rows.append({**reading, **score(runs, paper8, table5_agreements(reading, paper5))})
        if progress is not None:
            progress(k + 1, len(todo))
    t = pd.DataFrame(rows)
    t["order"] = range(len(t))
    t = t.sort_values(["score", "order"], ascending=[False, True], kind="stable").drop(columns="order")
    t.insert(len(grid), "rank", range(1, len(t) + 1))
    return t.reset_index(drop=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m fahp.experiments.table8_readings",
                                 description="Score every reading of the open choices against Table 8's pattern.")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--out", default=str(CSV), help="the CSV to write (default data/results/table8_readings.csv)")
    args = ap.parse_args(argv)
    if args.processes < 1:
        print("error: --processes must be >= 1", file=sys.stderr)
        return 2
    paper8 = pd.read_csv(paths.PAPER / "table8.csv").set_index("method")
    paper5 = pd.read_csv(paths.PAPER / "table5.csv")
    t = search(paper8, paper5, processes=args.processes,
               progress=lambda k, n: print(f"{k}/{n} readings", file=sys.stderr, flush=True))
    t.to_csv(args.out, index=False, float_format="%.6f")
    print(t[["cost", "o1", "rotation", "rank", "score", "reach", "distance", "safety_order", "table5"]]
          .to_string(index=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
