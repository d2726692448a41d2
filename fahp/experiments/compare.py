"""The paper's comparison (Table 8) for every planner on one world (its claims: :mod:`fahp.experiments.placements`).

Rows: the four AHP/FAHP runs, APF (the full map, as the paper gives it), APF-LRF
(what its LRF has seen), the unicycle go-to-goal baseline and DWA (:data:`ROWS`).
Every row says what its planner knows and is judged twice:

* **ideal** — the planner's own path (sub-goal polyline, APF steps, or the
  baseline's trajectory);
* **unicycle** — that path executed by the unicycle with speed and
  acceleration limits (:func:`fahp.planners.tracker.execute`); its clearance is
  checked along the whole dense trajectory.

Steep turns are counted over equal arc lengths of one sensing range (2 m in
the factory, the sub-goal planners' step) for every path, so dense and
sparse paths are comparable (:func:`fahp.experiments.metrics.resample`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..planners import registry
from ..planners.tracker import execute
from . import metrics
from .parallel import ordered_map

__all__ = ["ROWS", "run_all", "table8"]

#: The rows of Table 8, label -> (registry name, options): the paper's four runs on the model, and the baselines.
ROWS = {
    **{f"{m.upper()}_{pref}": (m, {"preference": pref}) for m in ("ahp", "fahp") for pref in ("dist", "safety")},
    "APF": ("apf", {}),
    "APF-LRF": ("apf-lrf", {}),
    "unicycle": ("unicycle", {}),
    "DWA": ("dwa", {}),
}


def run_all(world, processes: int = 1) -> dict:
    """Every row's result on ``world``: ``{row: NavigationResult}`` in the order of :data:`ROWS`.

    ``processes`` > 1 runs the rows in forked workers (:func:`fahp.experiments.parallel.ordered_map`); the
    results are the same.
    """
    entries = list(ROWS.values())
    return dict(zip(ROWS, ordered_map(lambda e: registry.run(e[0], world, **e[1]), entries, processes)))


def _execute(world, name: str, r):
    spacing = world.robot.sensor_range
    if name == "unicycle" or r.path.shape[0] < 2:
        return r.status, r.path  # the baseline *is* a unicycle trajectory
    path = r.path
    if name.startswith("APF") or path.shape[0] > 200:
        # Dense paths are followed through points 2 m apart: one python-control leg per waypoint.
        pts = metrics.resample(path, spacing)
        path = np.column_stack((pts, np.full(len(pts), r.path[0, 2])))  # only the start heading is used
    ex = execute(world, path, label=name)
    # the executor follows the path to its end; a path that did not reach keeps its own status first
    return (ex.status if r.status == "reached" else f"{r.status}/{ex.status}"), ex.path


def table8(world, results: dict, processes: int = 1) -> pd.DataFrame:
    """Table 8 for our runs: ideal and unicycle-executed metrics of every row.

    ``processes`` > 1 executes the rows in forked workers (:func:`fahp.experiments.parallel.ordered_map`); the table is the same.

    Returns
    -------
    DataFrame
        Index: method; columns ``(kind, metric)`` with kind in
        ``ideal``/``unicycle`` and metric in ``distance_m, safety_score,
        steep_turns, min_clearance_m, mean_clearance_m, near_fraction,
        status`` (the clearance measures of :func:`fahp.experiments.metrics.path_metrics`),
        and ``("ideal", "knows")``, what the planner knows (:data:`fahp.sim.loop.KNOWLEDGE`); an
        executed path that did not reach in the ideal run keeps that status first (``local_minimum/reached``).
    """
    rows = ordered_map(lambda item: _row(world, *item), list(results.items()), processes)
    t = pd.DataFrame.from_dict(dict(zip(results, rows)), orient="index")
    t.columns = pd.MultiIndex.from_tuples(t.columns)
    t.index.name = "method"
    return t


def _row(world, name: str, r) -> dict:
    """One row of :func:`table8`: the ideal and the unicycle-executed metrics of result ``r``."""
    ideal = metrics.path_metrics(world, r.path, r.subgoal_safety, r.sm_max)
    status_u, path_u = _execute(world, name, r)
    done = status_u == "reached"
    exe = metrics.path_metrics(world, path_u, r.subgoal_safety, r.sm_max)
    return {
        ("ideal", "distance_m"): ideal.distance, ("ideal", "safety_score"): ideal.safety_score,
        ("ideal", "steep_turns"): ideal.steep_turns, ("ideal", "min_clearance_m"): ideal.min_clearance,
        ("ideal", "mean_clearance_m"): ideal.mean_clearance, ("ideal", "near_fraction"): ideal.near_fraction,
        ("ideal", "status"): r.status, ("ideal", "knows"): registry.build(ROWS[name][0], **ROWS[name][1]).knows
        if name in ROWS else "",
        ("unicycle", "distance_m"): exe.distance, ("unicycle", "safety_score"): ideal.safety_score if done else np.nan,
        ("unicycle", "steep_turns"): exe.steep_turns, ("unicycle", "min_clearance_m"): exe.min_clearance,
        ("unicycle", "mean_clearance_m"): exe.mean_clearance, ("unicycle", "near_fraction"): exe.near_fraction,
        ("unicycle", "status"): status_u,
    }
