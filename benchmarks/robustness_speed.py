"""Speed of the robustness study (notebook 11): a tenth of its tasks, timed per planner and level.

Run from the repository root::

    python benchmarks/robustness_speed.py            # prints the table and the study's estimate
    python benchmarks/robustness_speed.py --csv out.csv

The sample is every tenth of the study's 200 worlds at each level (noise seed 0 for ``none``, one of the
study's seeds per noisy level, alternating with the world), every planner: 660 runs on two processes.
Each run's CPU seconds are those of its worker process; the estimate weighs them as the study does (one
seed for ``none``, :data:`fahp.experiments.robustness.SEEDS` for the others) and divides by the two cores. Every row the sample produces is
compared with ``data/results/robustness.csv``: a faster study must give the same rows, bit for bit.
Nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
import time

import pandas as pd

from fahp.experiments import robustness as R
from fahp.experiments.parallel import ordered_map


def _timed(task):
    began = time.process_time()
    row = R.run_one(task)
    return row, time.process_time() - began


def sample_tasks(worlds) -> list:
    """Every tenth world at each level (seed 0 for ``none``; the study's seeds ``k`` and ``k + 1`` in turn for
    the k-th world at ``typical`` and ``harsh``), every planner."""
    n = len(R.SEEDS)
    return [(level, seed, i, worlds[i], p) for k, i in enumerate(range(0, len(worlds), 10))
            for level, seed in (("none", 0), ("typical", R.SEEDS[k % n]), ("harsh", R.SEEDS[(k + 1) % n]))
            for p in R.PLANNERS]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--csv", help="also write the per-planner table here")
    args = ap.parse_args(argv)
    worlds = R.study_worlds()
    tasks = sample_tasks(worlds)
    order = sorted(range(len(tasks)), key=lambda k: 0 if tasks[k][4].startswith("DWA") else 1)
    t0 = time.perf_counter()
    out = ordered_map(_timed, tasks, args.processes, order=order)
    wall = time.perf_counter() - t0
    rows = pd.DataFrame([r for r, _ in out], columns=R.COLUMNS)
    rows["cpu_s"] = [c for _, c in out]
    n_worlds = rows.world_index.nunique()
    table = rows.pivot_table(index="planner", columns="level", values="cpu_s", aggfunc="mean", sort=False)
    weight = {level: len(R.seeds_of("AHP_dist", level)) for level in R.LEVELS}
    table["study CPU [min]"] = sum(table[lv] * weight[lv] for lv in R.LEVELS) * len(worlds) / 60
    table = table.reindex(list(R.PLANNERS))
    print(table.round(3).to_string())
    study = table["study CPU [min]"].sum() / args.processes
    print(f"sample: {len(tasks)} runs in {wall:.1f} s on {args.processes} processes ({n_worlds} worlds); "
          f"the study's estimate: {study:.1f} min on {args.processes} cores")
    key = ["level", "seed", "world_index", "planner"]
    committed = pd.read_csv(R.CSV).merge(rows[key], on=key)
    mine = rows[R.COLUMNS].merge(committed[key], on=key)

    def text(df):
        buf = io.StringIO()
        df.sort_values(key).to_csv(buf, index=False, float_format="%.6f")
        return buf.getvalue().splitlines()

    differ = sum(a != b for a, b in zip(text(mine), text(committed)))
    print(f"rows compared with robustness.csv: {len(committed)}, differing: {differ}")
    if args.csv:
        table.round(4).to_csv(args.csv, quoting=csv.QUOTE_MINIMAL)
    return 1 if differ or len(committed) != len(rows) else 0


if __name__ == "__main__":
    sys.exit(main())
