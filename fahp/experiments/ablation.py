"""Which part of FAHP_safe buys what, and the other families on its terms (notebook 11).

:data:`VARIANTS` is FAHP_safe; FAHP_safe without each of its components in turn
(:data:`COMPONENTS`); crisp AHP with every component (``AHP_safe``, the AHP family's
row on equal terms, which asks whether the fuzzy part matters); and FAHP_dist, the
paper's planner with none of them. :func:`run_ablation` runs each on the robustness
study's 200 worlds at ``typical`` and ``harsh``, one noise seed per world (the study's
seeds in turn, :func:`seed_of`), so every variant meets the same worlds, seeds and noise
draws: 4000 runs, about 11 minutes on two cores, written by
``python -m fahp.experiments.ablation`` to ``data/results/ablation.csv``.
:func:`fahp.experiments.robustness.summary` gives the table, intervals by world. These
are in-sample: FAHP_safe's components were chosen on these worlds (docs/noise.md).
"""

from __future__ import annotations

import argparse
import sys

import pandas as pd

from .. import paths
from ..planners import registry
from ..planners.subgoal import PREFERENCES, Planner
from . import robustness
from .parallel import ordered_map

__all__ = ["COMPONENTS", "VARIANTS", "LEVELS", "CSV", "seed_of", "build", "tasks", "run_ablation"]

CSV = paths.RESULTS / "ablation.csv"
LEVELS = ("typical", "harsh")

#: FAHP_safe's components, each as the options that take it away (the margin takes :data:`fahp.model.STRETCH`
#: with it: only a planner with a margin allows for the stretch).
COMPONENTS = {
    "clearing": {"clearing": False},
    "recovery": {"recovery": False},
    "margin": {"margin": 0.0},
    "clearance O3": {"o3": "margin"},
    "SAFE_RM": {"rm": PREFERENCES["dist"]},
    "adaptive radius": {"adaptive": False},
    "excess O1": {"o1": "distance"},
}

_SAFE = {k: v for k, v in registry.PLANNERS["fahp_safe"].preset.items() if k != "name"}

#: label -> the options of its :class:`fahp.planners.subgoal.Planner`.
VARIANTS = {
    "FAHP_safe": dict(_SAFE),
    **{f"FAHP_safe - {c}": {**_SAFE, **off} for c, off in COMPONENTS.items()},
    "AHP_safe": {**_SAFE, "method": "ahp"},
    "FAHP_dist": {"method": "fahp", "preference": "dist"},
}


def build(label: str) -> Planner:
    """The planner of variant ``label``, named ``label``."""
    return Planner(name=label, **VARIANTS[label])


def seed_of(index: int) -> int:
    """The noise seed of world ``index``: the study's seeds in turn."""
    return robustness.SEEDS[index % len(robustness.SEEDS)]


def tasks(worlds=None, variants=None, levels=LEVELS) -> list:
    """``(level, seed, world index, world, label)`` for every level, world and variant, in that order;
    ``worlds`` default the study's (a list, or ``(index, world)`` pairs of it)."""
    worlds = robustness.indexed(worlds)
    variants = list(VARIANTS if variants is None else variants)
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        raise ValueError(f"unknown variant(s) {unknown}; choose from {list(VARIANTS)}")
    return [(level, seed_of(i), i, w, v) for level in levels for i, w in worlds for v in variants]


def _run(task) -> dict:
    level, seed, index, world, label = task
    return robustness.run_row(level, seed, index, world, label, build(label))


def run_ablation(worlds=None, variants=None, levels=LEVELS, processes: int = 2, progress=None) -> pd.DataFrame:
    """Every (level, world, variant) run: one row each (:data:`fahp.experiments.robustness.COLUMNS`), in
    :func:`tasks` order, whatever the number of processes."""
    return pd.DataFrame(ordered_map(_run, tasks(worlds, variants, levels), processes, progress=progress),
                        columns=robustness.COLUMNS)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="FAHP_safe's ablation and the equal-terms rows -> data/results/ablation.csv")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--out", default=str(CSV))
    args = ap.parse_args(argv)
    df = run_ablation(processes=args.processes)
    df.to_csv(args.out, index=False, float_format="%.6f")
    print(robustness.summary(df).round(3).to_string())
    return 0


if __name__ == "__main__":
    sys.exit(main())
