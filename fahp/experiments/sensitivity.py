"""The sensitivity analysis of Section 5: the three-gap situation, Tables 5–6, Figure 7.

The paper gives the three gaps only as angle ranges,
``-139.60 <= gap_1 <= -28.87``, ``-25.68 <= gap_2 <= 18.46``,
``28.87 <= gap_3 <= 40.40`` [deg], and says they hold 464 alternatives. The
three gaps span exactly the 180° field of view from -139.60° to 40.40°, so the
robot's heading is their midpoint, -49.60°, and alternative 251 points
straight ahead. No position of the target is given; :data:`TARGET_BEARING_DEG`
puts it in the direction of alternative 184, the paper's first rank under
MF_1's pure-distance weights (1, 0, 0), at a stated distance: it is the one
input of the analysis fitted to the paper's tables, so rank 1 at the pure
distance weights agrees by construction. :func:`switch_d` finds where a rank
table switches to given top alternatives, :func:`model_alternatives` runs the
model's alternatives (O2 reading x cost rule) through Table 5 and the factory.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import model
from ..decision import ahp
from ..planners.subgoal import ROTATIONS, Planner, evaluate, paper_runs
from ..sim.lrf import beam_angles
from ..sim.robot import LRF, Robot
from ..sim.shapes import World
from . import metrics

__all__ = ["GAPS_DEG", "HEADING_DEG", "TARGET_BEARING_DEG", "TARGET_DISTANCE", "SENSOR_RANGE",
           "RADIUS", "three_gap_free", "three_gap_scan", "three_gap_goal", "rank_table", "fahp_planners",
           "switch_d", "model_alternatives", "forced_d"]

GAPS_DEG = ((-139.60, -28.87), (-25.68, 18.46), (28.87, 40.40))  #: Section 5 [deg]
HEADING_DEG = -49.60  #: [deg] midpoint of the span, so alternative 251 is straight ahead
TARGET_BEARING_DEG = -73.72  #: [deg] direction of alternative 184 (Table 5, d <= 0.7)
TARGET_DISTANCE = 10.0  #: [m] our choice; the paper gives none
SENSOR_RANGE = 2.0  #: [m]
RADIUS = 0.3  #: [m]


def three_gap_free(lrf: LRF = LRF(), gaps_deg=GAPS_DEG, heading_deg: float = HEADING_DEG) -> np.ndarray:
    """Mask of the beams inside the paper's three gaps.

    A beam is inside a gap if its angle lies in the closed range, widened by
    half a beam to absorb the two-decimal rounding of the printed limits.
    """
    ang = np.rad2deg(beam_angles(np.deg2rad(heading_deg), lrf))
    half = 0.5 * np.rad2deg(lrf.resolution)
    free = np.zeros(ang.size, dtype=bool)
    for lo, hi in gaps_deg:
        free |= (ang >= lo - half + 1e-9) & (ang <= hi + half - 1e-9)
    return free


def three_gap_scan(lrf: LRF = LRF(), sensor_range: float = SENSOR_RANGE, blocked_range: float = 1.0) -> np.ndarray:
    """A synthetic scan: ``sensor_range`` inside the gaps, ``blocked_range`` [m] elsewhere."""
    return np.where(three_gap_free(lrf), sensor_range, blocked_range)


def three_gap_goal(distance: float = TARGET_DISTANCE, bearing_deg: float = TARGET_BEARING_DEG) -> np.ndarray:
    """The target position [m] for a robot at the origin."""
    b = np.deg2rad(bearing_deg)
    return np.array([distance * np.cos(b), distance * np.sin(b)])


def rank_table(planners: dict, k: int = 5, lrf: LRF = LRF(), goal=None, rotation: str | None = None) -> pd.DataFrame:
    """Top-``k`` alternatives of the three-gap situation for each planner (Tables 5–6).

    One decision cycle as the paper's tables show it: the candidates on the
    sensing boundary of the beams free to it (Eqs. 11-13), not the sensed
    navigation's nearer candidates (:func:`fahp.model.candidate_reach`).

    Parameters
    ----------
    planners : dict
        ``{d: Planner}``, e.g. one FAHP planner per fuzzification factor.
    k : int
        How many ranks to report.
    lrf : LRF
    goal : array_like (2,), optional
        Target; default :func:`three_gap_goal`.

    Returns
    -------
    DataFrame
        Columns ``d, rank, alternative, angle_deg, w1, w2, w3`` with the paper's
        1-based alternative numbering.
    """
    pose = np.array([0.0, 0.0, np.deg2rad(HEADING_DEG)])
    goal = three_gap_goal() if goal is None else np.asarray(goal, dtype=float)
    ranges = three_gap_scan(lrf)
    robot = Robot(RADIUS, LRF(lrf.beams, lrf.fov, SENSOR_RANGE))
    rows = []
    for d, planner in planners.items():
        # the paper's candidates, on the sensing boundary of beams free to it (one cycle as Table 5 shows it)
        ev = evaluate(planner, pose, ranges, goal, robot, reach=SENSOR_RANGE, free_at=SENSOR_RANGE)
        for r, beam in enumerate(ev.ranking(k), 1):
            rows.append({"d": d, "rank": r, "alternative": int(beam) + 1,
                         "angle_deg": round(float(np.rad2deg(ev.angles[beam])), 2),
                         "w1": planner.weights[0], "w2": planner.weights[1], "w3": planner.weights[2]})
    return pd.DataFrame(rows)


def fahp_planners(rm, ds, **kw) -> dict:
    """``{d: Planner("fahp", rm, d)}`` for a sweep of fuzzification factors."""
    return {round(float(d), 2): Planner(method="fahp", rm=rm, d=float(d), **kw) for d in ds}


def switch_d(table: pd.DataFrame, top) -> float:
    """The smallest ``d`` of a rank table whose first ranks are ``top``, in order; NaN if none.

    Parameters
    ----------
    table : DataFrame
        Columns ``d, rank, alternative`` (:func:`rank_table`).
    top : sequence of int
        Alternatives (1-based) expected at ranks 1, 2, ..., e.g. Table 5's
        251, 250, 252.

    Raises
    ------
    ValueError
        If ``top`` is empty or longer than the table's ranks.

    Examples
    --------
    >>> t = pd.DataFrame({"d": [0.5, 0.5, 1.0, 1.0], "rank": [1, 2, 1, 2], "alternative": [7, 8, 3, 2]})
    >>> switch_d(t, [3, 2]), switch_d(t, [2, 3])
    (1.0, nan)
    """
    top = [int(a) for a in top]
    if not top:
        raise ValueError("top must name at least one alternative")
    if len(top) > table["rank"].max():
        raise ValueError(f"top has {len(top)} alternatives but the table ranks only {table['rank'].max()}")
    for d, g in table.sort_values(["d", "rank"]).groupby("d", sort=True):
        if g["alternative"].head(len(top)).tolist() == top:
            return float(d)
    return float("nan")


def model_alternatives(world: World, switch, rotations=ROTATIONS, costs=ahp.COST_RULES, ds=model.D_GRID,
                       max_steps: int = 400, o1: str = model.O1) -> pd.DataFrame:
    """The model's alternatives through Table 5 and the factory: O2 reading x cost rule.

    For each reading of O2 (Eq. 16) and each rule by which a cost enters Eq. 6,
    the MF_1 sweep of Table 5 is ranked (:func:`rank_table`) and the paper's
    four runs (:func:`fahp.planners.subgoal.paper_runs`) navigate ``world``.

    Parameters
    ----------
    world : World
    switch : sequence of int
        The top alternatives of Table 5 after its switch (251, 250, 252),
        passed in from the paper's table.
    rotations, costs : sequence of str
        Subsets of :data:`fahp.planners.subgoal.ROTATIONS` and :data:`fahp.decision.ahp.COST_RULES`.
    ds : sequence of float
        Fuzzification factors of the sweep (default the paper's 0.5..1.5).
    max_steps : int
        Decisions per navigation run.
    o1 : str
        The reading of O1 every row uses (default :data:`fahp.model.O1`).

    Returns
    -------
    DataFrame
        One row per (rotation, cost): ``rotation, cost, model`` (True for
        :data:`fahp.model.ROTATION`, :data:`fahp.model.COST_RULE` and :data:`fahp.model.O1`),
        ``switch_d`` (:func:`switch_d`, NaN if the sweep never switches),
        ``reached`` (how many of the four runs reach the target) and, per
        run, ``<run> status`` and ``<run> distance_m`` (path length [m]).

    Raises
    ------
    ValueError
        For an unknown rotation or cost rule, or none of either.
    """
    rotations, costs = tuple(rotations), tuple(costs)
    for name, given, known in (("rotations", rotations, ROTATIONS), ("costs", costs, ahp.COST_RULES)):
        if not given:
            raise ValueError(f"{name} must name at least one of {known}")
        bad = [g for g in given if g not in known]
        if bad:
            raise ValueError(f"{name}: unknown {bad}, expected some of {known}")
    rows = []
    for rotation in rotations:
        for cost in costs:
            t5 = rank_table(fahp_planners(ahp.RM_DIST, ds, rotation=rotation, cost=cost, o1=o1), k=len(tuple(switch)))
            row = {"rotation": rotation, "cost": cost,
                   "model": rotation == model.ROTATION and cost == model.COST_RULE and o1 == model.O1,
                   "switch_d": switch_d(t5, switch)}
            runs = paper_runs(world, max_steps=max_steps, rotation=rotation, cost=cost, o1=o1)
            row["reached"] = sum(r.status == "reached" for _, r in runs.values())
            for name, (_, r) in runs.items():
                row[f"{name} status"] = r.status
                row[f"{name} distance_m"] = metrics.path_length(r.path)
            rows.append(row)
    return pd.DataFrame(rows)


def forced_d(paper5) -> list[float]:
    """The ``d`` of (the paper's) Table 5 whose rank 1 is the alternative :data:`TARGET_BEARING_DEG` points at.

    The bearing is fitted to exactly those rows (notebook 04), so agreeing with them proves nothing.
    """
    angles = np.rad2deg(beam_angles(np.deg2rad(HEADING_DEG), LRF()))
    fitted = int(np.argmin(np.abs(angles - TARGET_BEARING_DEG))) + 1  # Eq. 11's n, from 1
    first = paper5[paper5["rank"] == 1]
    return sorted(first.loc[first["alternative"] == fitted, "d"].round(2))
