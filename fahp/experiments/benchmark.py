"""Every planner on many generated worlds (notebook 08): success, safety, optimality.

Each (world, planner) pair is one task; tasks run in a process pool (two
workers on the reference machine) and the result table is sorted, so it is
identical whatever the number of workers. No timing goes into the table:
``data/results/benchmark.csv`` is reproducible bit for bit.

A run the judge ends at a contact has status ``"collision"`` and ``collision =
True``, with where and when it first touched (``contact_*``).
"""

from __future__ import annotations

import sys
from functools import partial

import numpy as np
import pandas as pd

from ..planners import registry
from ..sim.shapes import World
from . import metrics
from .parallel import ordered_map

__all__ = ["PLANNERS", "MAX_STEPS", "CRITERIA", "FLOAT_FORMAT", "run_planner", "run_one", "run_benchmark",
           "summary", "family_table", "failure_causes", "by_family", "causes_by_family", "ratio_groups", "check_criteria",
           "quick_worlds", "CHECK_EVERY", "sample_worlds",
           "write_csv", "check_against"]

FLOAT_FORMAT = "%.6f"  #: how :func:`write_csv` writes floats (``benchmark.csv`` and the CLI's CSVs)
MAX_STEPS = 200  #: sub-goal decisions allowed per run (about 10x what a generated world needs)

#: The benchmarked planners, label -> (registry name, options); the sub-goal planners get
#: :data:`MAX_STEPS` decisions, the baselines keep their own budgets.
PLANNERS = {
    **{f"{m.upper()}_{pref}": (m, {"preference": pref, "max_steps": MAX_STEPS})
       for m in ("ahp", "fahp") for pref in ("dist", "safety")},
    "FAHP adaptive": ("fahp", {"preference": "dist", "adaptive": True, "max_steps": MAX_STEPS, "name": "FAHP adaptive"}),
    "APF": ("apf", {}),
    "unicycle": ("unicycle", {}),
    "DWA": ("dwa", {}),
    "FAHP+route": ("fahp+route", {"max_steps": MAX_STEPS}),
    "AHP+route": ("ahp+route", {"max_steps": MAX_STEPS}),
    "DWA+route": ("dwa+route", {}),
}


def run_planner(name: str, world: World):
    """Run one of :data:`PLANNERS` on ``world`` and return its NavigationResult."""
    kind, options = PLANNERS[name]
    return registry.run(kind, world, **options)


def run_one(task, shortest: dict) -> dict:
    """One (world, planner) task -> one row of the benchmark table."""
    world, name = task
    from .generate import world_kind

    kind_, options = PLANNERS[name]
    knows = registry.build(kind_, **options).knows
    row = {"world": world.name, "kind": world_kind(world), "planner": name, "knows": knows,
           "shortest_m": shortest[world.name]}
    r = run_planner(name, world)
    m = metrics.path_metrics(world, r.path, r.subgoal_safety, r.sm_max)
    reached = r.status == "reached"
    c = r.contact
    return {
        **row, "status": r.status, "collision": c is not None, "reached": reached,
        "distance_m": round(m.distance, 6),
        "distance_ratio": round(m.distance / row["shortest_m"], 6) if reached else np.nan,
        "steep_turns": m.steep_turns,
        "safety_score": round(m.safety_score, 6) if not np.isnan(m.safety_score) else np.nan,
        "min_clearance_m": round(m.min_clearance, 6),
        "decisions": m.decisions,
        "final_gap_m": round(float(np.hypot(*(np.asarray(world.goal) - r.path[-1, :2]))), 6),
        "contact_step": c.step if c else np.nan, "contact_x": round(c.point[0], 6) if c else np.nan,
        "contact_y": round(c.point[1], 6) if c else np.nan, "contact_kind": c.kind if c else "",
    }


def run_benchmark(worlds, planners=None, processes: int = 2, progress: bool | None = None,
                  scheduler: str | None = None) -> pd.DataFrame:
    """Every planner on every world.

    Parameters
    ----------
    worlds : list of World
    planners : iterable of str, optional
        Names from :data:`PLANNERS`; default all.
    processes : int
        Worker processes (1 runs in this process).
    progress : bool, optional
        Show a tqdm progress bar on stderr. The default ``None`` shows it only
        when stderr is a terminal, so executed notebooks keep no bar in their
        outputs and re-runs leave them unchanged.
    scheduler : None or str
        Where the tasks run (:func:`fahp.experiments.parallel.ordered_map`): ``None`` a local
        process pool, ``"local"`` a Dask LocalCluster of ``processes`` workers,
        ``"tcp://HOST:PORT"`` a running Dask scheduler. The table is the same on each.

    Returns
    -------
    DataFrame
        One row per (world, planner), sorted by world then planner order.
    """
    from tqdm import tqdm

    from ..planners.shortest import shortest_path

    planners = list(PLANNERS if planners is None else planners)
    unknown = [p for p in planners if p not in PLANNERS]
    if unknown:
        raise ValueError(f"unknown planner(s) {unknown}; choose from {list(PLANNERS)}")
    shortest = {w.name: shortest_path(w).length for w in worlds}
    tasks = [(w, p) for w in worlds for p in planners]
    if progress is None:
        progress = sys.stderr.isatty()
    bar = dict(total=len(tasks), disable=not progress, bar_format="{l_bar}{bar:30}| {n_fmt}/{total_fmt}",
               desc="benchmark", mininterval=30.0)
    # Longest tasks first (a DWA run costs about ten sub-goal runs, the unicycle baseline two), one at
    # a time, in whatever order they finish: the workers end together; the rows come back in task order.
    cost = {"dwa": 0, "unicycle": 1}
    longest = sorted(range(len(tasks)), key=lambda i: cost.get(PLANNERS[tasks[i][1]][0], 2))
    rows = ordered_map(partial(run_one, shortest=shortest), tasks, processes, scheduler=scheduler, order=longest,
                       progress=lambda it: tqdm(it, **bar))
    order = {p: i for i, p in enumerate(planners)}
    df = pd.DataFrame(rows)
    df["_o"] = df["planner"].map(order)
    return df.sort_values(["world", "_o"], kind="stable").drop(columns="_o").reset_index(drop=True)


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per planner: success rate, collisions, median distance ratio, steep turns, safety, clearance."""
    g = df.groupby("planner", sort=False)
    out = pd.DataFrame({
        "worlds": g.size(),
        "success rate [%]": 100 * g["reached"].mean(),
        "collisions": g["collision"].sum().astype(int),
        "distance ratio (median, reached)": g["distance_ratio"].median(),
        "distance ratio (90th pct)": g["distance_ratio"].quantile(0.9),
        "steep turns (median)": g["steep_turns"].median(),
        "safety score (median)": g["safety_score"].median(),
        "min clearance [m] (min)": g["min_clearance_m"].min(),
    })
    by_kind = df.pivot_table(index="planner", columns="kind", values="reached", aggfunc="mean", sort=False) * 100
    return out.join(by_kind.add_prefix("success % "))


def _families(df: pd.DataFrame) -> list:
    """The kinds present, in :data:`fahp.experiments.generate.KINDS` order, then ``"all"``."""
    from .generate import KINDS

    present = list(dict.fromkeys(df["kind"]))
    return [k for k in KINDS if k in present] + [k for k in present if k not in KINDS] + ["all"]


def _by_family(df: pd.DataFrame):
    """``(planner, family, rows)`` for every planner (table order) and family (with ``"all"``)."""
    for name in dict.fromkeys(df["planner"]):
        runs = df[df["planner"] == name]
        for fam in _families(df):
            yield name, fam, runs if fam == "all" else runs[runs["kind"] == fam]


def family_table(df: pd.DataFrame) -> pd.DataFrame:
    """Per planner and family: success, collisions and the distance ratio over the *reached* runs only.

    Parameters
    ----------
    df : DataFrame
        A :func:`run_benchmark` table.

    Returns
    -------
    DataFrame
        Index ``(planner, family)``, family ``"all"`` last; columns ``runs``,
        ``success [%]``, ``collisions``, ``reached`` (the n of the next three),
        ``distance ratio median (reached)``, ``... q25 (reached)``,
        ``... IQR (reached)`` (NaN where nothing was reached). Every statistic
        of the distance ratio is over reached runs; no column mixes them with
        all runs (see :func:`failure_causes` for the others).
    """
    rows = []
    for name, fam, g in _by_family(df):
        ratio = g.loc[g["reached"], "distance_ratio"].dropna().to_numpy()
        q25, med, q75 = np.quantile(ratio, [0.25, 0.5, 0.75]) if ratio.size else (np.nan,) * 3
        rows.append({"planner": name, "family": fam, "runs": len(g),
                     "success [%]": 100.0 * g["reached"].mean() if len(g) else np.nan,
                     "collisions": int(g["collision"].sum()), "reached": int(ratio.size),
                     "distance ratio median (reached)": med, "distance ratio q25 (reached)": q25,
                     "distance ratio IQR (reached)": q75 - q25})
    return pd.DataFrame(rows).set_index(["planner", "family"])


def failure_causes(df: pd.DataFrame) -> pd.DataFrame:
    """Per planner and family: how many runs ended with each status (``reached`` first, then the failures).

    Returns
    -------
    DataFrame
        Index ``(planner, family)`` as in :func:`family_table`; one integer
        column per status seen (``reached``, ``blocked``, ``max_steps``,
        ``stalled``, ``collision``, ...); each row sums to the runs.
    """
    statuses = ["reached"] + sorted(set(df["status"]) - {"reached"})
    rows = []
    for name, fam, g in _by_family(df):
        counts = g["status"].value_counts()
        rows.append({"planner": name, "family": fam, **{st: int(counts.get(st, 0)) for st in statuses}})
    return pd.DataFrame(rows).set_index(["planner", "family"])


def by_family(table: pd.DataFrame, column: str) -> pd.DataFrame:
    """One column of a ``(planner, family)`` table as planners x families, both in table order.

    ``table`` is a :func:`family_table` or :func:`failure_causes` result.

    Raises
    ------
    ValueError
        If ``column`` is not one of the table's columns.
    """
    if column not in table.columns:
        raise ValueError(f"no column {column!r}; the table has {list(table.columns)}")
    planners = list(dict.fromkeys(table.index.get_level_values(0)))
    families = list(dict.fromkeys(table.index.get_level_values(1)))
    wide = table[column].unstack(1)
    return wide.reindex(index=planners, columns=families).rename_axis(index="planner", columns="family")


def causes_by_family(df: pd.DataFrame) -> pd.DataFrame:
    """Planners x families: the failures of each cell as text, most frequent first.

    E.g. ``"blocked 12, max_steps 3"``; ``"-"`` where every run reached.
    The counts are those of :func:`failure_causes`.
    """
    causes = failure_causes(df).drop(columns="reached")

    def text(row) -> str:
        seen = row[row > 0].sort_values(ascending=False, kind="stable")
        return ", ".join(f"{st} {n}" for st, n in seen.items()) or "-"

    return by_family(causes.apply(text, axis=1).rename("causes").to_frame(), "causes")


def ratio_groups(df: pd.DataFrame, column: str = "distance_ratio", by: str = "planner") -> dict:
    """The values of ``column`` over the reached runs, grouped for a boxplot whose labels show n.

    Returns
    -------
    dict
        ``{"<group> (n=<reached>)": ndarray}`` in table order; a group that
        reached nothing is kept with an empty array (``n=0``).
    """
    out = {}
    for key in dict.fromkeys(df[by]):
        vals = df.loc[(df[by] == key) & df["reached"], column].dropna().to_numpy()
        out[f"{key} (n={vals.size})"] = vals
    return out


#: What the navigators were required to achieve, declared before the benchmark was run:
#: (planner, family or "all", measure, bound).
CRITERIA = (
    ("FAHP+route", "every family", "success [%]", ">= 97"),
    ("FAHP+route", "all", "collisions", "== 0"),
    ("FAHP+route", "all", "distance ratio median (reached)", "<= 1.10"),
    ("FAHP adaptive", "all", "success [%]", ">= 85"),
)


def check_criteria(df: pd.DataFrame) -> pd.DataFrame:
    """Each of :data:`CRITERIA` against the measured value (per family where the criterion says "every family").

    Returns
    -------
    DataFrame
        Columns ``planner, family, measure, criterion, measured, holds``; planners
        missing from ``df`` are left out.
    """
    table = family_table(df)
    ops = {">=": np.greater_equal, "<=": np.less_equal, "==": np.equal}
    rows = []
    for name, fam, measure, bound in CRITERIA:
        if name not in table.index.get_level_values(0):
            continue
        op, value = bound.split()
        fams = [f for f in table.loc[name].index if f != "all"] if fam == "every family" else [fam]
        for f in fams:
            got = table.loc[(name, f), measure]
            rows.append({"planner": name, "family": f, "measure": measure, "criterion": bound,
                         "measured": got, "holds": bool(ops[op](got, float(value)))})
    return pd.DataFrame(rows)


def quick_worlds(n: int = 200, base_seed: int = 0, dense: int | None = None) -> list:
    """The quick-mode subset of ``default_worlds(n, base_seed, dense)``: the first world of each kind.

    The kinds follow :data:`fahp.experiments.generate.KIND_CYCLE` by seed and the dense
    worlds come after the ``n`` cycled ones, so the subset is found from the
    seeds and only its worlds are generated (the whole default set takes
    seconds to draw). Returned in ``default_worlds`` order.

    Raises
    ------
    ValueError
        On a negative or non-integer ``n``, ``base_seed`` or ``dense``.
    """
    from .. import validate
    from .generate import KIND_CYCLE, generate_world

    n = validate.integer(n, "n", minimum=0)
    base_seed = validate.integer(base_seed, "base_seed", minimum=0)
    dense = n // 5 if dense is None else validate.integer(dense, "dense", minimum=0)
    first = {}
    for i in range(min(n, len(KIND_CYCLE))):
        first.setdefault(KIND_CYCLE[(base_seed + i) % len(KIND_CYCLE)], i)
    seeds = sorted(first.values())
    worlds = [generate_world(base_seed + i) for i in seeds]
    return worlds + ([generate_world(base_seed + n, kind="dense")] if dense else [])


#: Notebook 08 runs every ``CHECK_EVERY``-th world of the default set again (40 of the 240) and checks its
#: rows against ``benchmark.csv``; the whole sweep is
#: ``python -m fahp benchmark --worlds 200 --out data/results/benchmark.csv``.
CHECK_EVERY = 6


def sample_worlds(every: int, n: int = 200, base_seed: int = 0, dense: int | None = None) -> list:
    """Every ``every``-th world of ``default_worlds(n, base_seed, dense)``: positions 0, ``every``, 2 ``every``, ...

    Only those worlds are generated (a dense world at position ``p >= n`` is
    ``generate_world(base_seed + p, kind="dense")``, as in ``default_worlds``); returned in its order.

    Raises
    ------
    ValueError
        On a non-positive ``every`` or a negative or non-integer ``n``, ``base_seed`` or ``dense``.
    """
    from .. import validate
    from .generate import generate_world

    every = validate.integer(every, "every", minimum=1)
    n = validate.integer(n, "n", minimum=0)
    base_seed = validate.integer(base_seed, "base_seed", minimum=0)
    dense = n // 5 if dense is None else validate.integer(dense, "dense", minimum=0)
    return [generate_world(base_seed + p, None if p < n else "dense") for p in range(0, n + dense, every)]


def write_csv(df: pd.DataFrame, path=None) -> str | None:
    """``df`` as CSV text (``path=None``) or written to ``path``, floats as :data:`FLOAT_FORMAT`."""
    return df.to_csv(path, index=False, float_format=FLOAT_FORMAT)


def check_against(df: pd.DataFrame, path) -> int:
    """Assert that the rows of ``df`` equal those of the same worlds in the CSV at ``path``.

    ``df`` goes through :func:`write_csv` and both sides are read as text, so
    it is compared with exactly what the full run writes, cell by cell (notebook
    08's re-run sample).

    Returns
    -------
    int
        The number of rows compared.

    Raises
    ------
    ValueError
        If the CSV lacks a world of ``df``.
    AssertionError
        If any row differs (:func:`pandas.testing.assert_frame_equal`'s message).
    """
    import io

    text = dict(dtype=str, keep_default_na=False)  # compare the CSV's text: no dtype guessed per subset
    committed = pd.read_csv(path, **text)
    worlds = list(dict.fromkeys(df["world"]))
    missing = [w for w in worlds if w not in set(committed["world"])]
    if missing:
        raise ValueError(f"{len(missing)} world(s) missing from {path}: {missing[:5]}")
    ours = pd.read_csv(io.StringIO(write_csv(df)), **text)
    theirs = committed[committed["world"].isin(worlds)].reset_index(drop=True)
    pd.testing.assert_frame_equal(ours, theirs)
    return len(ours)
