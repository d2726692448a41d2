"""Every planner under noise (notebook 11): success, collisions and clearance per noise level.

:func:`run_robustness` runs :data:`PLANNERS` at every level of :data:`LEVELS`
(:mod:`fahp.sim.noise`) on :func:`study_worlds` (the 60 factory placements and
140 of the benchmark's worlds) at two noise seeds (:func:`seeds_of`; one for
``none``, which no seed changes); one row per run, in task order, the same whatever the engine and
the number of workers. :func:`summary` gives per level and planner the
success and the collision rate with intervals by world, the median and
5th-percentile minimum clearance and the shares of the path with a gap below
0.1 m and 0.5 m. The study (11,000 runs) takes about half an hour on two cores, so
``python -m fahp.experiments.robustness`` writes ``data/results/robustness.csv``
(``--extend`` runs only what the CSV lacks; a progress line every 500 runs); notebook
11 reads it and re-runs a seeded subset against it."""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np
import pandas as pd

from .. import model, paths, validate
from ..planners import registry
from ..sim.loop import run
from . import factory, generate, metrics, placements
from .parallel import ordered_map

__all__ = ["LEVELS", "SEEDS", "PLANNERS", "BENCHMARK_WORLDS", "study_worlds", "noise_seed", "run_one", "run_row",
           "indexed", "study_tasks", "long_first", "progress_log", "run_robustness", "wilson", "summary", "CSV", "seeds_of", "COLUMNS",
           "in_task_order"]

LEVELS = ("none", "typical", "harsh")
#: Noise seeds per (level, world, planner); ``none`` runs seed 0 only. Two: the intervals are by world (the
#: worlds, not a world's seeds, are the independent trials), so more seeds narrow them little, and with
#: the recoveries the study of five seeds took 75 minutes, beyond the 30 it must fit in.
SEEDS = (0, 1)
BENCHMARK_WORLDS = 140  #: benchmark worlds in the study, evenly spread over the 240 of notebook 08
CSV = paths.RESULTS / "robustness.csv"

#: label -> (registry name, options): the paper's four, FAHP_safe, the route planners, the DWA (plain and on
#: FAHP_safe's terms) and APF.
PLANNERS = {
    "AHP_dist": ("ahp", {"preference": "dist"}),
    "AHP_safety": ("ahp", {"preference": "safety"}),
    "FAHP_dist": ("fahp", {"preference": "dist"}),
    "FAHP_safety": ("fahp", {"preference": "safety"}),
    "FAHP_safe": ("fahp_safe", {}),
    "FAHP+route": ("fahp+route", {}),
    "AHP+route": ("ahp+route", {}),
    "DWA": ("dwa", {}),
    "DWA+route": ("dwa+route", {}),
    # the DWA family on FAHP_safe's terms: the model's margin, a memory that clears, a recovery; no route
    "DWA_safe": ("dwa", {"margin": model.MARGIN, "clearing": True, "recovery": True, "name": "DWA_safe"}),
    "APF": ("apf", {}),
}


def study_worlds() -> list:
    """The 30 placements of each factory (notebook 07), then :data:`BENCHMARK_WORLDS` of notebook 08's 240
    (every family, evenly spaced by index)."""
    places = [fn(seed) for fn in factory.PLACEMENT_WORLDS.values() for seed in range(30)]
    bench = generate.default_worlds(200)
    pick = np.unique(np.linspace(0, len(bench) - 1, BENCHMARK_WORLDS).round().astype(int))
    return places + [bench[i] for i in pick]


def noise_seed(world_index: int, seed: int) -> int:
    """The run's noise seed: distinct per world and seed (``1000 * world_index + seed``)."""
    return 1000 * int(world_index) + int(seed)


def run_one(task) -> dict:
    """One (level, seed, world index, world, planner) task -> one row."""
    level, seed, index, world, label = task
    name, options = PLANNERS[label]
    return run_row(level, seed, index, world, label, registry.build(name, **options))


def run_row(level: str, seed: int, index: int, world, label: str, planner, noise_base: int = 0) -> dict:
    """One run of ``planner`` (labelled ``label``) at noise ``level`` and seed ``seed`` on the study's world
    ``index`` -> one row of :data:`COLUMNS` (the noise seed is ``noise_base`` + :func:`noise_seed`)."""
    r = run(world, planner, noise=level, noise_seed=int(noise_base) + noise_seed(index, seed))
    radius = world.robot.radius
    return {
        "level": level, "seed": seed, "world_index": index, "world": world.name,
        "family": world.name if world.name.startswith("factory") else generate.world_kind(world),
        "planner": label, "knows": planner.knows, "status": r.status, "reached": r.status == "reached",
        "collision": r.contact is not None, "recoveries": r.recoveries,
        "arrival_error_m": np.nan if r.arrival_error is None else round(r.arrival_error, 6),
        "distance_m": round(metrics.path_length(r.path), 6),
        "min_clearance_m": round(metrics.min_clearance(world, r.path), 6),
        "gap_0.1_m": round(metrics.near_fraction(world, r.path, radius + 0.1), 6),
        "gap_0.5_m": round(metrics.near_fraction(world, r.path, radius + 0.5), 6),
    }


def seeds_of(planner: str, level: str, seeds=None) -> tuple:
    """The noise seeds ``planner`` runs at ``level``: ``seeds`` if given, else :data:`SEEDS`; ``none``
    runs the first only (no seed changes a noiseless run). Every planner runs the same seeds."""
    chosen = tuple(seeds) if seeds is not None else SEEDS
    return chosen[:1] if level == "none" else chosen


def indexed(worlds=None) -> list:
    """``(index, world)`` pairs: of :func:`study_worlds` by default, of a list of worlds, or the pairs given."""
    if worlds and isinstance(worlds[0], tuple):
        return list(worlds)
    return list(enumerate(study_worlds() if worlds is None else worlds))


def study_tasks(worlds=None, planners=None, levels=LEVELS, seeds=None, skip=frozenset()) -> list:
    """The ``(level, seed, world index, world, planner)`` tasks of :func:`run_robustness`, in its order."""
    worlds = indexed(worlds)
    planners = list(PLANNERS if planners is None else planners)
    unknown = [p for p in planners if p not in PLANNERS]
    if unknown:
        raise ValueError(f"unknown planner(s) {unknown}; choose from {list(PLANNERS)}")
    top = sorted({s for p in planners for level in levels for s in seeds_of(p, level, seeds)})
    return [(level, seed, i, w, p) for level in levels for seed in top for i, w in worlds for p in planners
            if seed in seeds_of(p, level, seeds) and (level, seed, i, p) not in skip]


def run_robustness(worlds=None, planners=None, levels=LEVELS, seeds=None, processes: int = 2,
                   progress=None, scheduler: str | None = None, skip=frozenset()) -> pd.DataFrame:
    """Every (level, seed, world, planner) run: one row each, ordered by level, seed, world, planner.

    ``worlds`` default :func:`study_worlds` (given as ``(index, world)`` pairs or a list); the seeds are
    :func:`seeds_of` each planner. ``skip``, a set of ``(level, seed, world index, planner)``, leaves
    those tasks out (a study extended by more seeds runs only what is new).
    """
    processes = validate.integer(processes, "processes", minimum=1)
    tasks = study_tasks(worlds, planners, levels, seeds, skip)
    return pd.DataFrame(ordered_map(run_one, tasks, processes, order=long_first(tasks), progress=progress,
                                    scheduler=scheduler), columns=COLUMNS)


def long_first(tasks) -> list:
    """The order to start ``(level, seed, index, world, label)`` tasks in: the DWAs' (the longest) first,
    so no long run starts last; the results still come in task order."""
    return sorted(range(len(tasks)), key=lambda k: 0 if tasks[k][4].startswith("DWA") else 1)


def progress_log(total: int):
    """A ``progress`` for :func:`ordered_map`: a line on stderr every 500 runs and at the last (done, of how
    many, minutes so far); nothing in the CSV."""
    began = time.monotonic()

    def log(it):
        for k, row in enumerate(it, 1):
            if k % 500 == 0 or k == total:
                print(f"{k}/{total} runs, {(time.monotonic() - began) / 60:.1f} min", file=sys.stderr, flush=True)
            yield row

    return log


#: The columns of ``robustness.csv``, in order.
COLUMNS = ["level", "seed", "world_index", "world", "family", "planner", "knows", "status", "reached", "collision",
           "recoveries", "arrival_error_m", "distance_m", "min_clearance_m", "gap_0.1_m", "gap_0.5_m"]


def in_task_order(df: pd.DataFrame) -> pd.DataFrame:
    """``df``'s rows in the order :func:`run_robustness` gives them (level, seed, world index, planner)."""
    key = pd.DataFrame({"level": df["level"].map({v: k for k, v in enumerate(LEVELS)}), "seed": df["seed"],
                        "world_index": df["world_index"],
                        "planner": df["planner"].map({v: k for k, v in enumerate(PLANNERS)})})
    return df.loc[key.sort_values(list(key.columns), kind="stable").index].reset_index(drop=True)


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval of ``k`` successes in ``n`` trials (95 % by default).

    >>> [round(v, 4) for v in wilson(0, 1000)]
    [0.0, 0.0038]
    """
    if n <= 0:
        return (float("nan"), float("nan"))
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    lo = 0.0 if k == 0 else max(0.0, float(centre - half))  # exact at the ends, not a rounding off them
    hi = 1.0 if k == n else min(1.0, float(centre + half))
    return (lo, hi)


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per (level, planner): runs and worlds, success [%], the runs missed (arrival declared from the
    estimate, the truth farther than :data:`fahp.model.ARRIVAL_TOLERANCE`), collisions and their rate [%],
    the 95 % intervals of success and collision rate **by world** (a cluster bootstrap that resamples the
    worlds with all their seeds, :func:`fahp.experiments.placements.holds_interval`; the Wilson interval of
    the number of worlds when every run ended alike), the median and 5th-percentile minimum clearance [m]
    (of the centre line) and the mean shares of the path where the body's gap to an obstacle is below
    0.1 and 0.5 m. The five seeds of a world share its obstacles, so they are not five independent runs."""
    rows = []
    for (level, planner), g in df.groupby(["level", "planner"], sort=False):
        k, n, worlds = int(g.collision.sum()), len(g), g.world_index.to_numpy()
        lo, hi = placements.holds_interval(g.collision.to_numpy(dtype=float), groups=worlds)
        s_lo, s_hi = placements.holds_interval(g.reached.to_numpy(dtype=float), groups=worlds)
        rows.append({"level": level, "planner": planner, "knows": g.knows.iloc[0], "runs": n,
                     "worlds": int(np.unique(worlds).size), "success [%]": 100 * g.reached.mean(),
                     "success CI low [%]": 100 * s_lo, "success CI high [%]": 100 * s_hi,
                     "missed": int((g.status == "missed").sum()), "collisions": k, "collision rate [%]": 100 * k / n,
                     "collision CI low [%]": 100 * lo, "collision CI high [%]": 100 * hi,
                     "min clearance median [m]": g.min_clearance_m.median(),
                     "min clearance p5 [m]": g.min_clearance_m.quantile(0.05),
                     "gap < 0.1 m [%]": 100 * g["gap_0.1_m"].mean(), "gap < 0.5 m [%]": 100 * g["gap_0.5_m"].mean()})
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="the robustness study of notebook 11 -> data/results/robustness.csv")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--scheduler", default=None, metavar="local|tcp://HOST:PORT",
                    help="run on Dask: a LocalCluster of --processes workers, or a running scheduler (docs/cluster.md)")
    ap.add_argument("--out", default=str(CSV))
    ap.add_argument("--extend", action="store_true",
                    help="keep the runs already in --out and run only the missing ones (e.g. after more seeds)")
    args = ap.parse_args(argv)
    old = pd.read_csv(args.out) if args.extend and os.path.exists(args.out) else pd.DataFrame(columns=COLUMNS)
    skip = set(zip(old["level"], old["seed"], old["world_index"], old["planner"]))
    log = progress_log(len(study_tasks(skip=skip)))
    new = run_robustness(processes=args.processes, progress=log, scheduler=args.scheduler, skip=skip)
    df = in_task_order(pd.concat([old, new], ignore_index=True)) if len(old) and len(new) else (new if len(new) else old)
    df.to_csv(args.out, index=False, float_format="%.6f")
    print(summary(df).round(3).to_string())
    return 0


if __name__ == "__main__":
    sys.exit(main())
